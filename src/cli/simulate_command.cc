// cleggtune simulate STUDY.yaml [--json] [--out DIR [--plot]]
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/study/simulation_study.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"

namespace {

struct SimulateArgs {
  std::string study;
  bool json = false;
  std::string out;
  bool plot = false;
  bool overwrite = false;
};

int RunSimulate(const SimulateArgs& args) {
  using namespace cleggtune;
  // Everything that can be wrong with the input is found before anything is
  // written, and DIR is locked before the runs (a second writer fails now,
  // not after the work).
  const StudyConfig study = LoadStudyConfig(args.study);
  if (args.plot && !GnuplotAvailable())
    throw std::invalid_argument("--plot draws its figures with gnuplot, which is not on PATH (install gnuplot)");
  SimulationWriteOptions write;
  write.figures = args.plot;
  std::optional<OutputDirectory> dir;
  if (!args.out.empty()) {
    cli::NoteOverwrite(args.overwrite, args.out, "simulate");
    dir.emplace(OutputDirectory::Open(args.out, "simulate", {.overwrite = args.overwrite}));
    dir->CheckTargets(SimulationFileNames(study, write));
  }
  SimulateOptions options;
  options.record_log = dir.has_value();
  const SimulationResult result = RunSimulation(study, options);
  if (dir) WriteSimulation(result, *dir, write);

  // A run that ends `ok` but keeps oscillating is not a good result: say so.
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    const std::string warning = SettleWarning(result.runs[i], result.evidence[i], result.settle);
    if (!warning.empty()) std::cerr << "warning: " << warning << "\n";
  }
  if (args.json) {
    std::cout << SimulationJson(result);
  } else {
    std::cout << "study " << study.scenario.name << " (" << args.study << ")\n" << SimulationTable(result);
    if (dir) std::cout << "wrote " << (std::filesystem::path(args.out) / "").string() << (args.plot ? " (with figures/)" : "") << "\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(simulate, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand("simulate", "Run the closed loop of a study for each controller");
  sub->add_option("study", args->study, "Study config (YAML)")->required();
  sub->add_flag("--json", args->json, "Print the metrics as one JSON object on stdout");
  CLI::Option* out = sub->add_option("--out", args->out,
                                     "Write per-controller CSV logs, metrics.json and the resolved config here (one "
                                     "consistent set, replacing the previous run's)")
                         ->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--plot", args->plot,
                "Also draw DIR/figures/{errors,control_norms,resets,inputs}.{svg,png}: the time responses of every "
                "controller, each input in its own unit against its limit (needs --out and gnuplot)")
      ->needs(out);
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite)->needs(out);
  return [args] { return RunSimulate(*args); };
});
