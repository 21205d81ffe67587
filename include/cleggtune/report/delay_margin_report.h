// The delay margin (analysis/delay_margin.h) as `simulate --delay-margin`
// and `pick --delay-margin` report it: JSON (docs/json.md) and one line of
// text per controller.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/analysis/delay_margin.h"
#include "cleggtune/study/simulation_study.h"

namespace cleggtune {

// SimulationJson (report/run_output.h) with a "delay_margin" object in
// each run (margins: one per run, in order) and the criterion at the top
// level ("delay_margin_criterion").
std::string SimulationJsonWithDelayMargins(const SimulationResult& result, const std::vector<DelayMargin>& margins,
                                           const DelayMarginOptions& options, int indent = 2);

// The "delay_margin" object alone.
std::string DelayMarginJsonText(const DelayMargin& margin, int indent = 2);

// "delay margin beyond plant.input_delay 0 ms: simulated 42 ms (max_error <=
// 0.2 m), linearised 40 ms (flow) and 37 ms (reset_every_sample)".
std::string DelayMarginLine(const DelayMargin& margin);

}  // namespace cleggtune
