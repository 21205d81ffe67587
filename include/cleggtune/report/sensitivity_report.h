// The files of a sensitivity analysis (analysis/sensitivity.h):
//
//   report.md         the table: each gain at -10 %, -5 %, +5 %, +10 %, and its elasticities
//   sensitivity.csv   one row per gain and step: the gain's value and every metric
//   sensitivity.json  the same, with the centre run and the elasticities
//   tornado.svg/png   the change of each metric at -10 % and +10 % of each gain
//   boxplot.svg/png   (with plant samples) each metric over the samples, per controller
//   study.yaml        the study it ran (resolved)
#pragma once

#include <string>
#include <vector>

#include "cleggtune/analysis/sensitivity.h"
#include "cleggtune/common/output_directory.h"

namespace cleggtune {

void WriteSensitivity(SensitivityResult& result, OutputDirectory::Transaction& files, bool draw_figures = true);
std::vector<std::string> SensitivityResultFiles();
// The short table `cleggtune sensitivity` prints.
std::string SensitivityTable(const SensitivityResult& result);
// `simulate`'s warning (report/run_output.h SettleWarning) when the centre
// run does not settle, else "".
std::string SensitivityCentreWarning(const SensitivityResult& result);

}  // namespace cleggtune
