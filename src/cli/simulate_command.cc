// cleggtune simulate STUDY.yaml [--json] [--out DIR]
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/config/study_config.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/sim/simulation_study.h"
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
  // written, and DIR is locked before the runs (a second writer fails now,
  // not after the work).
  const StudyConfig study = LoadStudyConfig(args.study);
  std::optional<OutputDirectory> dir;
  if (!args.out.empty()) {
    dir.emplace(OutputDirectory::Open(args.out, "simulate"));
    std::vector<std::string> names = {"config.yaml", "metrics.json"};
    for (const ControllerConfig& c : study.controllers) names.push_back(SafeFileName(c.name) + ".csv");
    dir->CheckTargets(names);
  }
  SimulateOptions options;
  options.record_log = dir.has_value();
  const SimulationResult result = RunSimulation(study, options);
  if (dir) WriteSimulation(result, *dir);

  if (args.json) {
    std::cout << SimulationJson(study.scenario.name, result.runs);
  } else {
    std::cout << "study " << study.scenario.name << " (" << args.study << ")\n"
              << SimulationTable(result.runs);
    if (dir) std::cout << "wrote " << args.out << "/\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(simulate, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Run the closed loop of a study for each controller");
  sub->add_option("study", args->study, "Study config (YAML)")->required();
  sub->add_flag("--json", args->json, "Print the metrics as one JSON object on stdout");
  sub->add_option("--out", args->out,
                  "Write per-controller CSV logs, metrics.json and the resolved config here (one "
                  "consistent set, replacing the previous run's)")
      ->check(cleggtune::cli::NonEmptyPath());
  return [args] { return RunSimulate(*args); };
});
