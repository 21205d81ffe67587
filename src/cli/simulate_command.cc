// cleggtune simulate STUDY.yaml [--json] [--out DIR [--plot]] [--delay-margin]
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/analysis/delay_margin.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/report/delay_margin_report.h"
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
  bool delay_margin = false;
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
  // The delay margin of each controller: about ten full runs and a few
  // dozen linearisations each, so only when asked.
  std::vector<DelayMargin> margins;
  const DelayMarginOptions margin_options;
  if (args.delay_margin) {
    for (const ControllerConfig& c : study.controllers) {
      margins.push_back(ComputeDelayMargin(study.scenario, c, margin_options));
      ThrowIfCancelled();
    }
  }
  if (args.json) {
    std::cout << (args.delay_margin ? SimulationJsonWithDelayMargins(result, margins, margin_options)
                                    : SimulationJson(result));
  } else {
    std::cout << "study " << study.scenario.name << " (" << args.study << ")\n" << SimulationTable(result);
    for (std::size_t i = 0; i < margins.size(); ++i)
      std::cout << study.controllers[i].name << ": " << DelayMarginLine(margins[i]) << "\n";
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
  sub->add_flag("--delay-margin", args->delay_margin,
                "Also report each controller's delay margin beyond plant.input_delay: bisection on full runs "
                "(tracks: ok and max_error <= 0.2 m) and the linearised sampled loop (docs/failure.md)");
  return [args] { return RunSimulate(*args); };
});
