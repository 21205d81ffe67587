// The files of a tuning study (results/<study>/) from its TuningStudyResult:
//
//   front_<controller>.csv  the feasible non-dominated points, by objective 1
//   summary.json            TuningJson: the --json object
//   report.md               front tables, knee gains as YAML, comparison
//   report.html             the fronts as inline SVG (hover a point: its gains), every front point
//   knee.yaml               a study `cleggtune simulate` runs: the knee gains
//   pareto.svg, pareto.png  the fronts, the configured gains and the knees
//
// (evaluations.csv, study.yaml and recipe.yaml are the tuner's own:
// tuning_study.cc writes them.)
#pragma once

#include <string>
#include <vector>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {

// The --json object (with extra keys); the content of summary.json.
std::string TuningJson(const TuningStudyResult& result, int indent = 2);
// The summary table printed by `cleggtune tune`.
std::string TuningTable(const TuningStudyResult& result);

// Every file name a study writes (for OutputDirectory::CheckTargets).
std::vector<std::string> TuningResultFiles(const TuningStudy& study);

// front_*.csv, knee.yaml, the figure (when draw_figure and gnuplot is on
// PATH; result.figure says what happened), report.md and report.html into
// `files`.
void WriteTuningResults(TuningStudyResult& result, bool draw_figure, OutputDirectory::Transaction& files);

// Front points (objective columns `objective1`, `objective2`) read back from
// a front_<controller>.csv (with the CSV caps of common/csv.h). Throws
// ConfigError naming the file, line and column.
std::vector<ObjectivePoint> ReadFrontCsv(const std::string& path, const std::string& objective1,
                                         const std::string& objective2);

}  // namespace cleggtune::tuning
