// cleggtune bag-info BAG [--json]
//
// What a ROS 2 bag (MCAP file, rosbag2 .db3, or bag directory) holds, the
// way `ros2 bag info` prints it: files, size, storage, duration, start and
// end, and per topic its type, message count, rate and serialization format.
// Use it to pick the `topics:` of an identification study.
#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "cleggtune/common/printable.h"
#include "cleggtune/ident/bag.h"
#include "cli/command.h"

namespace {

struct BagInfoArgs {
  std::string bag;
  bool json = false;
};

int RunBagInfo(const BagInfoArgs& args) {
  using namespace cleggtune;
  const auto start = std::chrono::steady_clock::now();
  bool progressed = false;
  const BagInfo info = ReadBagInfo(args.bag, "", [&](const BagReadProgress& p) {
    if (p.bytes_total < (64u << 20)) return;  // only long reads
    std::ostringstream line;
    line << "reading " << Printable(args.bag) << ": " << p.bytes_done * 100 / p.bytes_total << " %";
    cli::PrintProgress(line.str());
    progressed = true;
  });
  if (progressed) cli::EndProgress();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (args.json) {
    std::cout << BagInfoJson(info);
  } else {
    std::cout << FormatBagInfo(info);
  }
  // (already escaped: every string in a warning went through Printable)
  for (const std::string& w : info.warnings) std::cerr << "bag-info: warning: " << w << "\n";
  std::cerr << "bag-info: read in " << ms << " ms\n";
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(bag_info, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<BagInfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "bag-info", "List a ROS 2 bag's topics (types, counts, rates) and time span, like `ros2 bag info`");
  sub->add_option("bag", args->bag, "MCAP file, rosbag2 .db3 file, or bag directory")->required();
  sub->add_flag("--json", args->json, "Print one JSON object on stdout");
  return [args] { return RunBagInfo(*args); };
});
