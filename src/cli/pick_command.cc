// cleggtune pick RESULTS_DIR --controller NAME --out STUDY.yaml
//                (--knee | --rank N | --where 'IAE<=0.02' --minimise TVu | --minimise TVu)
//                [--ros2-params NODE] [--sensitivity [--sensitivity-out DIR]] [--delay-margin]
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cleggtune/analysis/delay_margin.h"
#include "cleggtune/report/delay_margin_report.h"
#include "cleggtune/report/sensitivity_report.h"
#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/tuning/pick.h"
#include "cleggtune/tuning/robust.h"
#include "cli/command.h"
#include "cli/overwrite_flag.h"

namespace {

namespace fs = std::filesystem;

struct PickArgs {
  std::string results;
  std::string controller;
  std::string out;
  bool knee = false;
  int rank = 0;
  std::string where;
  std::string minimise;
  std::string ros2_node;
  bool sensitivity = false;
  bool overwrite = false;
  std::string sensitivity_out;
  int threads = 0;
  bool delay_margin = false;
  std::string command_line;
};

// STUDY.yaml -> STUDY_ros2_params.yaml beside it.
// The node of a parameter file written without --ros2-params.
constexpr const char* kEveryNode = "/**";

std::string Ros2Path(const std::string& out) {
  fs::path p(out);
  return (p.parent_path() / (p.stem().string() + "_ros2_params.yaml")).string();
}

int RunPick(const PickArgs& args) {
  using namespace cleggtune;
  using namespace cleggtune::tuning;
  const int rules = (args.knee ? 1 : 0) + (args.rank != 0 ? 1 : 0) + (!args.where.empty() || !args.minimise.empty() ? 1 : 0);
  if (rules != 1)
    throw ConfigError("", 0, "pick",
                      "give exactly one of --knee, --rank N and --where COND --minimise METRIC (or --minimise alone)");
  PickRule rule;
  if (args.knee) {
    rule.kind = PickRule::Kind::kKnee;
  } else if (args.rank != 0) {
    rule.kind = PickRule::Kind::kRank;
    rule.rank = args.rank;
  } else {
    rule.kind = PickRule::Kind::kWhere;
    if (args.minimise.empty()) throw ConfigError("", 0, "--where", "needs --minimise METRIC (the metric to minimise among the rows)");
    if (!args.where.empty()) rule.where = ParsePickCondition(args.where, "--where");
    rule.minimise = args.minimise;
  }
  // The study and its parameter file are one pair: both are written by every
  // pick, so a parameter file is never left beside a study it does not
  // describe. Without --ros2-params the file's node is "/**" (every node:
  // ROS 2 applies it to whichever node loads it).
  const std::string ros2_node = args.ros2_node.empty() ? std::string(kEveryNode) : args.ros2_node;
  CheckRos2NodeName(ros2_node);
  const Pick pick = PickFromResults(args.results, args.controller, rule);

  // Both targets are checked before either is written (a device or link
  // planted under a name is refused, exit 2), and so is the directory they
  // go to: a missing one is the user's mistake (exit 2), not a machine's.
  const std::string ros2_path = Ros2Path(args.out);
  {
    const fs::path parent = fs::path(args.out).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw ConfigError(args.out, 0, "--out",
                        "cannot write it: the directory " + parent.string() +
                            (fs::exists(fs::symlink_status(parent, ec)) ? " is not a directory" : " does not exist"));
  }
  CheckReplaceable(args.out);
  CheckReplaceable(ros2_path);
  std::optional<OutputDirectory> sens_dir;
  std::string sens_out = args.sensitivity_out;
  if (args.sensitivity) {
    if (sens_out.empty()) {
      fs::path p(args.out);
      sens_out = (p.parent_path() / (p.stem().string() + "_sensitivity")).string();
    }
    cli::NoteOverwrite(args.overwrite, sens_out, "pick --sensitivity");
    sens_dir.emplace(OutputDirectory::Open(sens_out, "pick --sensitivity", {.overwrite = args.overwrite}));
    sens_dir->CheckTargets(SensitivityResultFiles());
  }
  // The sensitivity study (long) runs before anything is written: a Ctrl-C
  // during it, or during its figures, leaves every target as it was.
  std::optional<SensitivityResult> sensitivity;
  std::optional<OutputDirectory::Transaction> files;

  if (sens_dir) {
    SensitivityOptions options;
    options.threads = args.threads;
    if (!pick.objectives.empty()) options.metrics = pick.objectives;
    const std::string samples_path = args.results + "/plant_samples.csv";
    if (pick.robust && ExistsInside(args.results, "plant_samples.csv")) {
      InputFile::OpenInside(args.results, "plant_samples.csv", "plant samples");  // a link out of it is refused
      options.plant_samples = ReadPlantSamplesCsv(samples_path);
      ControllerConfig robust = pick.controller;
      robust.name = pick.controller_name + " robust pick";
      options.box_controllers.push_back(robust);
      if (pick.nominal_controller) {
        ControllerConfig nominal = *pick.nominal_controller;
        nominal.name = pick.controller_name + " nominal pick";
        options.box_controllers.insert(options.box_controllers.begin(), nominal);
      }
    }
    StudyConfig study = pick.study;
    study.scenario.name = pick.study.scenario.name + "_pick";
    study.controllers = {pick.controller};
    sensitivity = RunSensitivity(study, options);
    if (const std::string w = SensitivityCentreWarning(*sensitivity); !w.empty())
      std::cerr << "warning: " << w << " (the elasticities describe the gains around that run)\n";
    files.emplace(sens_dir->Begin());
    WriteSensitivity(*sensitivity, *files);
  }
  // The picked gains' delay margin on the study's plant: said on stdout and
  // as a comment at the end of STUDY.yaml (no key of the study changes).
  std::string margin_line;
  if (args.delay_margin) {
    DelayMarginOptions options;  // tracks: the recipe's max_error bound, else 0.2 m
    if (pick.max_error_bound && *pick.max_error_bound > 0) options.max_error_bound = *pick.max_error_bound;
    margin_line = DelayMarginLine(ComputeDelayMargin(pick.study.scenario, pick.controller, options));
  }
  ThrowIfCancelled();
  std::string study_yaml = PickStudyYaml(pick, args.command_line);
  if (!margin_line.empty()) study_yaml += "# " + margin_line + "\n";
  // Both contents are made before either is written; the parameter file (what
  // a robot loads) is replaced first, then the study, each atomically.
  const std::string ros2_yaml = Ros2ParamsYaml(pick, ros2_node);
  WriteFileAtomic(ros2_path, ros2_yaml);
  WriteFileAtomic(args.out, study_yaml);

  std::cout << PickSummaryText(pick);
  if (!margin_line.empty()) std::cout << margin_line << "\n";
  std::cout << "wrote " << args.out << " and " << ros2_path << " (node " << ros2_node
            << (args.ros2_node.empty() ? ": every node; --ros2-params NODE names one" : "") << ")\n";
  if (files) {
    files->Commit();
    std::cout << SensitivityTable(*sensitivity) << "wrote " << sens_out << "/ (" << sensitivity->figures << ")\n";
  }
  return 0;
}

}  // namespace

CLEGGTUNE_REGISTER_COMMAND(pick, [](CLI::App& app) -> cleggtune::cli::Action {
  auto args = std::make_shared<PickArgs>();
  CLI::App* sub = app.add_subcommand(
      "pick",
      "Pick a point of a tuned front and write it as a study and a ROS 2 parameter file (always both). Rows with values that "
      "are not finite are skipped (and counted); the picked gains must satisfy the controller type's ranges");
  sub->add_option("results", args->results, "Results directory of `cleggtune tune`")->required();
  sub->add_option("--controller", args->controller, "The tuned controller to pick from")->required();
  sub->add_option("--out", args->out, "The study to write (a `cleggtune simulate` study with the picked gains)")
      ->required()
      ->check(cleggtune::cli::NonEmptyPath());
  sub->add_flag("--knee", args->knee, "Pick the front's knee");
  sub->add_option("--rank", args->rank, "Pick the front's row N (1 = the first row of front_<controller>.csv)")
      ->check(CLI::Range(1, 1000000000));
  sub->add_option("--where", args->where, "Keep the rows satisfying METRIC OP NUMBER, e.g. 'IAE<=0.02' (with --minimise)");
  sub->add_option("--minimise", args->minimise, "Pick the row with the least value of this metric (among --where's)");
  sub->add_option("--ros2-params", args->ros2_node,
                  "The node of STUDY_ros2_params.yaml, written beside --out by every pick (NODE's ros__parameters with "
                  "the picked gains; default /**, every node)");
  sub->add_flag("--sensitivity", args->sensitivity,
                "Also run `cleggtune sensitivity` on the pick (and box plots over the plant samples of a robust study)");
  sub->add_option("--sensitivity-out", args->sensitivity_out, "Its results directory (default: STUDY_sensitivity/ beside --out)")
      ->check(cleggtune::cli::NonEmptyPath());
  sub->add_option("--threads", args->threads, "Threads of the sensitivity runs (0 = all cores)")->check(CLI::Range(0, 1024));
  cleggtune::cli::AddOverwriteFlag(sub, &args->overwrite, " (here: the --sensitivity directory)");
  sub->add_flag("--delay-margin", args->delay_margin,
                "Also report the picked gains' delay margin beyond plant.input_delay (simulated: tracks with "
                "max_error within the recipe's max_error bound, else 0.2 m; linearised), on stdout and as a "
                "comment at the end of --out");
  return [args] {
    args->command_line = "cleggtune pick " + args->results + " --controller '" + args->controller + "' --out " + args->out;
    if (args->knee) args->command_line += " --knee";
    if (args->rank) args->command_line += " --rank " + std::to_string(args->rank);
    if (!args->where.empty()) args->command_line += " --where '" + args->where + "'";
    if (!args->minimise.empty()) args->command_line += " --minimise " + args->minimise;
    if (!args->ros2_node.empty()) args->command_line += " --ros2-params " + args->ros2_node;
    return RunPick(*args);
  };
});
