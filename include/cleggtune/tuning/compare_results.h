// `cleggtune compare`: the fronts of finished tuning studies (results
// directories written by `cleggtune tune`) compared with front_comparison.h,
// in the workflow shape of the other commands:
//
//   LoadTunedResults(dir)  ->  CompareResults(results, options)  ->  WriteComparison(result, options)
//
// Directories whose studies share one scenario (the same plant, simulation,
// reference, disturbances, noise and limits; only names and controllers may
// differ) are compared together, as one set of fronts on one normalisation;
// other directories form groups of their own (e.g. the dynamic and the
// compensated platform), each with its own section and panel. Files of
// out_dir: report.md, report.html (CompareOptions::html), comparison.json,
// fronts.svg and fronts.png.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/tuning/front_comparison.h"

namespace cleggtune::tuning {

// One finished results directory.
struct TunedResults {
  std::string dir;
  std::string study;  // the study's name (summary.json "study")
  std::string status;  // summary.json "status": completed | time_limit | interrupted ("" without it)
  std::array<std::string, 2> objectives{"IAE", "TVu"};
  std::string scenario_key;  // study.yaml without name and controllers: the grouping key
  std::string platform;      // plant.platform of the scenario
  std::vector<ComparedFront> fronts;
  std::vector<std::string> notes;  // e.g. front rows skipped for values that are not finite
};

// Reads DIR/summary.json (the controllers, their types, the objectives, the
// status), DIR/study.yaml (the scenario) and DIR/front_<controller>.csv
// (points and gains). Without a summary.json (results committed without
// it), the objectives come from DIR/recipe.yaml and the controllers are
// those of study.yaml that have a front file. Throws ConfigError naming the
// file (and line, key) for a missing or malformed file: a value of the wrong
// type in summary.json, objectives that are not two distinct metric names,
// a controller type that is not registered. Every file is read inside DIR
// (a link out of it is refused) with the CSV caps. Front rows whose
// objectives or gains (of the controller's type) are not finite are
// skipped and counted in `notes`.
TunedResults LoadTunedResults(const std::string& dir);

struct ComparisonResult;

struct CompareOptions {
  std::string out_dir;
  // Pairs "variant:base" by controller name; empty: DefaultPairs of each
  // group. A pair is judged in every group that has both controllers.
  std::vector<std::pair<std::string, std::string>> pairs;
  bool draw_figure = true;
  // Accept an out_dir whose set another command wrote (OutputDirectory).
  bool overwrite = false;
  FrontComparisonOptions front;
  // report.html of the comparison (the command sets report/comparison_html.h's
  // ComparisonHtml: the page lives in a higher layer); null: none.
  std::function<std::string(const ComparisonResult&)> html;
};

struct ComparisonGroup {
  std::string title;              // "reset_family (dynamic platform)"
  std::vector<std::string> dirs;  // the directories merged into it
  std::vector<std::string> notes;  // e.g. a study that did not complete
  FrontComparison comparison;
};

struct ComparisonResult {
  std::vector<ComparisonGroup> groups;
  std::string figure;  // "fronts.svg, fronts.png" or why not drawn
};

// Groups the directories by scenario and compares each group. Throws
// ConfigError when two directories of one group hold the same controller
// name, their objectives differ, or a named pair matches no group.
ComparisonResult CompareResults(const std::vector<TunedResults>& results, const CompareOptions& options);

// The report (Markdown) and the JSON object of a comparison.
std::string ComparisonReport(const ComparisonResult& result);
std::string ComparisonJson(const ComparisonResult& result, int indent = 2);

// Writes out_dir/{report.md, comparison.json, fronts.svg, fronts.png} as one
// set (common/output_directory.h). Sets result.figure.
void WriteComparison(ComparisonResult& result, const CompareOptions& options);

}  // namespace cleggtune::tuning
