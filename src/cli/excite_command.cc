// cleggtune excite STUDY.yaml [--out FILE.csv] [--json]
//
// Drives the platform model (eq. 9) open loop with the study's excitation and
// writes the synthetic identification log (the CSV columns of
// docs/identification.md) atomically.
#include <chrono>
#include <cstddef>
#include <iostream>
#include <memory>
#include <string>

#include "cleggtune/ident/excitation.h"
#include "cleggtune/ident/ident_study.h"
#include "cli/command.h"

namespace {

struct ExciteArgs {
  std::string study;
  std::string out;
  bool json = false;
};

int RunExciteCommand(const ExciteArgs& args) {
  using namespace cleggtune;
  const auto start = std::chrono::steady_clock::now();
  const ExciteStudy study = LoadExciteStudy(args.study);
  const ExciteResult excite = RunExcite(study);
  const std::string output = args.out.empty() ? study.output : args.out;
  const std::size_t bytes = WriteExcite(excite, output);
  const ExcitationResult& result = excite.excitation;
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "excite " << study.name << ": wrote " << output << " (" << result.log.size()
            << " samples, " << bytes / 1024 << " KiB; noise std u " << result.u_noise_std
            << " m/s, omega " << result.omega_noise_std << " rad/s)\n";
  if (args.json) std::cout << ExciteJson(study, result, output, wall_ms);
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(excite, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<ExciteArgs>();
  CLI::App* sub = app.add_subcommand(
      "excite", "Write a synthetic platform identification log (known B, designed excitation, noise)");
  sub->add_option("study", args->study, "Excite study (YAML)")->required();
  sub->add_option("--out", args->out, "CSV to write (default: the study's `output`)")->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--json", args->json, "Print a JSON summary on stdout");
  return [args] { return RunExciteCommand(*args); };
});
