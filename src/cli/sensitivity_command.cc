// cleggtune sensitivity STUDY.yaml [--controller NAME] [--out DIR] [--metrics IAE,TVu]
//                                  [--plant-samples plant_samples.csv] [--threads N] [--no-figure]
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/report/sensitivity_report.h"
#include "cleggtune/tuning/robust.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"

namespace {

struct SensitivityArgs {
  std::string study;
  std::string controller;
  std::string out;
  std::string metrics = "IAE,TVu";
  std::string plant_samples;
  int threads = 0;
  bool no_figure = false;
  bool overwrite = false;
};

int RunSensitivityCommand(const SensitivityArgs& args) {
  using namespace cleggtune;
  const StudyConfig study = LoadStudyConfig(args.study);
  SensitivityOptions options;
  options.controller = args.controller;
  options.threads = args.threads;
  options.metrics.clear();
  std::stringstream ms(args.metrics);
  for (std::string m; std::getline(ms, m, ',');) {
    double v = 0;
    if (!MetricByName(Metrics{}, m, &v)) {
      std::string names;
      for (const std::string& n : MetricNames()) names += (names.empty() ? "" : ", ") + n;
      throw ConfigError("", 0, "--metrics", "unknown metric '" + m + "' (one of " + names + ")");
    }
    options.metrics.push_back(m);
  }
  if (!args.plant_samples.empty()) {
    try {
      options.plant_samples = tuning::ReadPlantSamplesCsv(args.plant_samples);
    } catch (const ConfigError&) {
      throw;  // names the file, line and column itself
    } catch (const std::runtime_error& e) {
      throw ConfigError(args.plant_samples, 0, "--plant-samples", e.what());
    }
    options.box_controllers = study.controllers;  // each of the study's controllers over the samples
  }
  // Which controller is perturbed is the user's choice, never a silent
  // "the first": a study of several (a tune's knee.yaml) needs --controller.
  std::string names;
  for (const ControllerConfig& c : study.controllers) names += (names.empty() ? "" : ", ") + c.name;
  if (!args.controller.empty()) {
    bool found = false;
    for (const ControllerConfig& c : study.controllers) found = found || c.name == args.controller;
    if (!found)
      throw ConfigError(args.study, 0, "--controller",
                        "no controller named '" + args.controller + "' (the study's: " + names + ")");
  } else if (study.controllers.size() > 1) {
    throw ConfigError(args.study, 0, "--controller",
                      "the study has " + std::to_string(study.controllers.size()) +
                          " controllers: say which to perturb with --controller NAME (one of " + names + ")");
  }
  const std::string out_dir = args.out.empty() ? "results/" + study.scenario.name + "_sensitivity" : args.out;
  cli::NoteOverwrite(args.overwrite, out_dir, "sensitivity");
  OutputDirectory dir = OutputDirectory::Open(out_dir, "sensitivity", {.overwrite = args.overwrite});
  dir.CheckTargets(SensitivityResultFiles());
  SensitivityResult result = RunSensitivity(study, options);
  if (const std::string w = SensitivityCentreWarning(result); !w.empty())
    std::cerr << "warning: " << w << " (the elasticities describe the gains around that run)\n";
  OutputDirectory::Transaction files = dir.Begin();
  WriteSensitivity(result, files, !args.no_figure);
  ThrowIfCancelled();  // Ctrl-C: nothing is committed
  files.Commit();
  std::cout << "study " << study.scenario.name << " (" << args.study << ")\n"
            << SensitivityTable(result) << "wrote " << out_dir << "/ (report.md, sensitivity.csv, sensitivity.json; "
            << result.figures << ")\n";
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(sensitivity, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<SensitivityArgs>();
  CLI::App* sub = app.add_subcommand(
      "sensitivity", "Each gain of a controller at -10, -5, +5, +10 %: metrics, elasticities, a tornado figure");
  sub->add_option("study", args->study, "Study config (YAML), e.g. one written by `cleggtune pick`")->required();
  sub->add_option("--controller", args->controller, "The controller to perturb (needed when the study has several)");
  sub->add_option("--out", args->out, "Results directory (default results/<study name>_sensitivity)")
      ->check(cleggtune::cli::NonEmptyPath());
  sub->add_option("--metrics", args->metrics, "Metrics of the tornado figure, comma-separated (default IAE,TVu)");
  sub->add_option("--plant-samples", args->plant_samples,
                  "Box plots of the study's controllers over these plant samples (a plant_samples.csv of a robust tune)");
  sub->add_option("--threads", args->threads, "Threads (0 = all cores)")->check(CLI::Range(0, 1024));
  sub->add_flag("--no-figure", args->no_figure, "Do not draw the figures");
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite);
  return [args] { return RunSensitivityCommand(*args); };
});
