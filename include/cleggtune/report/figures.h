// The figures of a reproduction as gnuplot scripts with their data (drawn by
// io/gnuplot.h to SVG and PNG): the paper's Figs. 3-5 redrawn per platform
// variant, the stability maps, the sweeps and the Monte-Carlo.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/report/reproduce.h"

namespace cleggtune {

struct ReportFigure {
  std::string id;       // "fig3_dynamic", "stability_map", ...
  std::string section;  // which report section shows it: "figures", "stability", "k_cl", ...
  std::string caption;
  Figure figure;        // figure.stem = <dir>/figures/<id>
};

// One figure per (paper figure, platform) plus one per study. `dir` is the
// output directory (figures go to dir/figures/).
std::vector<ReportFigure> ReproductionFigures(const Reproduction& rep, const std::string& dir);

}  // namespace cleggtune
