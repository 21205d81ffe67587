// cleggtune simulate STUDY.yaml [--json] [--out DIR]
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/config/study_config.h"
#include "cleggtune/sim/closed_loop.h"
#include "cli/command.h"

namespace {

struct SimulateArgs {
  std::string study;
  bool json = false;
  std::string out;
};

int RunSimulate(const SimulateArgs& args) {
  using namespace cleggtune;
  // Everything that can be wrong with the input is found before anything is
  // written, so a bad study never leaves a half-written DIR.
  const StudyConfig study = LoadStudyConfig(args.study);
  const ClosedLoop loop(study.scenario);
  RunOptions options;
  options.record_log = !args.out.empty();

  // One thread per controller: the loop is const and each run owns its state.
  std::vector<RunResult> results(study.controllers.size());
  std::vector<std::thread> workers;
  for (std::size_t i = 0; i < study.controllers.size(); ++i) {
    workers.emplace_back([&, i] { results[i] = loop.Run(study.controllers[i], options); });
  }
  for (auto& w : workers) w.join();

  if (!args.out.empty()) {
    EnsureDirectory(args.out);
    for (const auto& r : results) {
      WriteFileAtomic(args.out + "/" + SafeFileName(r.controller) + ".csv", RunLogCsv(r));
    }
    WriteFileAtomic(args.out + "/config.yaml", ToYaml(study));
    WriteFileAtomic(args.out + "/metrics.json", SimulationJson(study.scenario.name, results));
  }
  if (args.json) {
    std::cout << SimulationJson(study.scenario.name, results);
  } else {
    std::cout << "study " << study.scenario.name << " (" << args.study << ")\n"
              << SimulationTable(results);
    if (!args.out.empty()) std::cout << "wrote " << args.out << "/\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(simulate, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Run the closed loop of a study for each controller");
  sub->add_option("study", args->study, "Study config (YAML)")->required();
  sub->add_flag("--json", args->json, "Print the metrics as one JSON object on stdout");
  sub->add_option("--out", args->out, "Write per-controller CSV logs, metrics.json and the resolved config here");
  return [args] { return RunSimulate(*args); };
});
