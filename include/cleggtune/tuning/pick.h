// Picking one point of a tuned front and handing it on (docs/robust_tuning.md):
//
//   cleggtune pick RESULTS_DIR --controller NAME --out STUDY.yaml
//                  (--knee | --rank N | --where 'IAE<=0.02' --minimise TVu)
//                  [--ros2-params NODE] [--sensitivity]
//
// reads a tuning results directory (its study.yaml, front_<controller>.csv
// and summary.json), picks a front row, and writes a study that `cleggtune
// simulate` runs (the picked gains on the study's scenario) and, with a
// node name, a ROS 2 parameter file for a controller node.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/input_file.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/front_file.h"

namespace cleggtune::tuning {

// A condition on a front metric: "IAE<=0.02" (metric, <= | < | >= | >, number).
struct PickCondition {
  std::string metric;
  std::string op;  // "<=", "<", ">=", ">"
  double value = 0.0;
  bool Holds(double x) const;
  std::string Text() const;  // "IAE <= 0.02"
};

// Parses `text` strictly (whitespace allowed around the parts; the metric
// one of the front's: IAE, ISE, TVu, TVu_D, max_error, resets). Throws
// ConfigError naming `option` (e.g. "--where") and what was expected.
PickCondition ParsePickCondition(const std::string& text, const std::string& option = "--where");

struct PickRule {
  enum class Kind { kKnee, kRank, kWhere };
  Kind kind = Kind::kKnee;
  int rank = 0;                            // kRank: 1 = the front's first row
  std::optional<PickCondition> where;      // kWhere: rows satisfying it (all rows when unset)
  std::string minimise;                    // kWhere: the metric minimised among them
  std::string Text() const;                // "the knee", "rank 3", "min TVu where IAE <= 0.02"
};

// FrontRow, FrontTable and ReadFrontTable: tuning/front_file.h.

// The row of `table` that `rule` picks among its usable rows (an unusable
// row named by --rank, or an unusable knee, is refused with the reason).
// Throws ConfigError (key = the option) when nothing qualifies: a rank
// outside 1..rows, no row satisfying the condition, no knee.
const FrontRow& PickRow(const FrontTable& table, const PickRule& rule);

struct RobustSummary {
  int samples = 0;
  std::string statistic;  // mean | max | cvar
  double alpha = 0.0;
};

struct Pick {
  std::string results_dir;
  std::string controller_name;
  PickRule rule;
  StudyConfig study;             // the results directory's study.yaml
  FrontTable front;              // front_<controller>.csv
  FrontRow row;                  // the picked row
  std::vector<int> skipped_lines;  // lines of the front's unusable rows (not considered)
  ControllerConfig controller;   // the study's controller with the row's gains
  std::optional<RobustSummary> robust;   // summary.json's, when the study was robust
  std::vector<std::string> objectives;   // summary.json's
  // summary.json's `max_error` max constraint, if any (the tracking bound of
  // pick --delay-margin).
  std::optional<double> max_error_bound;
  // Robust studies with a nominal front: the same rule on it, and its gains.
  std::optional<FrontTable> nominal_front;  // front_<controller>_nominal.csv
  std::optional<FrontRow> nominal_row;
  std::optional<ControllerConfig> nominal_controller;
};

// Throws ConfigError for a missing or foreign directory (no study.yaml, no
// front CSV for the controller, an unknown controller name), for rules
// that pick nothing, and for a picked row whose gains the controller type
// does not accept (its key ranges and rules, as `simulate` checks them):
// the message names the front file, the row's line and the key. Rows with
// a gain or metric that is not finite are skipped (Pick::skipped_lines).
// Every file is read inside the directory (results_inputs.h).
Pick PickFromResults(const std::string& results_dir, const std::string& controller, const PickRule& rule);

// A study for `cleggtune simulate`: the study's scenario with the picked
// controller (its name kept), a header saying what was picked and how.
std::string PickStudyYaml(const Pick& pick, const std::string& command_line);

// Checks a ROS 2 node name (a name, a /namespaced/name, or "/**"); throws
// ConfigError for --ros2-params otherwise.
void CheckRos2NodeName(const std::string& node);
// NODE: {ros__parameters: {controller_name, controller_type, <every key of
// the type>, sample_time, the plant geometry and initial state,
// the reference, the limits}}: everything the law and its task need
// (cleggtune/study/ros2_parameters.h reads it back into the study it
// describes). Doubles always carry a '.' or an exponent (ROS 2 types a
// parameter from its YAML literal), integers none; values read back to the
// same bits.
std::string Ros2ParamsYaml(const Pick& pick, const std::string& node);

// The simpler controller the picked gains make in practice over the study's
// run (control/effective_type.h: "effectively smc: K_Cl 3.5e-19 acts as 0
// (...)"), or "" when the pick is what its type says. Said by
// PickSummaryText and in PickStudyYaml's header.
std::string EffectiveText(const Pick& pick);

// What `cleggtune pick` prints: the pick, its gains, whether it is
// effectively a simpler controller, which gains sit on a search bound, and
// its robust statistics (if any).
std::string PickSummaryText(const Pick& pick);

}  // namespace cleggtune::tuning
