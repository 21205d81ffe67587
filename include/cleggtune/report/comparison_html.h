// report.html of `cleggtune compare`: one explorable figure per group of
// directories (report/front_explorer.h: zoom, pan, hide a front, click a
// point for its gains and the `cleggtune pick` command of its results
// directory and rank), the verdicts in a table. No time responses: compare
// runs no simulation (each tuning study's own report.html has them).
#pragma once

#include <string>

#include "cleggtune/tuning/compare_results.h"

namespace cleggtune {

std::string ComparisonHtml(const tuning::ComparisonResult& result);

}  // namespace cleggtune
