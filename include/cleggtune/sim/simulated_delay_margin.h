// The simulated delay margin of a controller on a plant (docs/failure.md,
// "Delay margin"): how much input latency, beyond the plant's own
// plant.input_delay, the loop tolerates, found by a bisection on full
// closed-loop runs of the scenario over the extra delay x in
// [0, max_delay]: the largest x at which the run still tracks, i.e. ends
// `ok` (no divergence, no non-finite state, no integrator failure) with
// max_error <= max_error_bound (the recipe's max_error bound when it has
// one, else 0.2 m, the recipes' default). It assumes that tracking is lost
// once and for all as x grows (the bisection finds one loss point of a
// non-monotone response); `tolerance` bounds the width of the final bracket.
//
// It only runs simulations, so it lives here, below tuning (a recipe may
// constrain it, tuning/closed_loop_problem.h) and analysis (which adds the
// linearised reading, analysis/delay_margin.h).
#pragma once

#include <string>

#include "cleggtune/control/controller.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct SimulatedDelayMarginOptions {
  double max_delay = 0.25;       // s: the bracket [0, max_delay] of extra delay
  double tolerance = 1e-3;       // s: the final bracket's width
  double max_error_bound = 0.2;  // m: the runs' tracking criterion
  // false: the runs do not poll the Ctrl-C flag (a tuning evaluation must
  // never be a run cut off halfway; the search stops between evaluations).
  bool cancellable = true;
  bool IsValid(std::string* error) const;
};

struct SimulatedDelayMargin {
  double margin = 0.0;           // s of extra delay (the last tracking one)
  bool tracks_without = true;    // at the plant's own delay; false: margin 0
  bool beyond_bracket = false;   // still tracks at max_delay: margin >= max_delay
  double max_error_bound = 0.0;  // m
  std::string lost;              // why the first non-tracking delay fails
  int runs = 0;
};

// The bisection costs 2 + ceil(log2(max_delay / tolerance)) runs (10 with
// the defaults) unless the loop fails at once or tracks at max_delay.
// Throws std::invalid_argument for invalid options or an invalid controller.
SimulatedDelayMargin ComputeSimulatedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                 const SimulatedDelayMarginOptions& options);

}  // namespace cleggtune
