// A run's time response thinned for a report page: the tracking error per
// axis and each input in its unit beside its limit, every signal cut into
// equal intervals of time and kept as each interval's minimum and maximum
// (an envelope: a peak or a limit hit survives the thinning, which a plain
// subsample would drop). report/front_explorer.h draws it; a few hundred
// intervals keep a 40-s run at 100 Hz readable in a few kilobytes.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct ThinnedSignal {
  std::string name;  // "e_x", "u", "wheel_R"
  std::string unit;  // "m", "m/s", "rad/s"
  // |signal| <= limit (the scenario's); NaN: none.
  double limit = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> lo, hi;  // per interval: min and max of the samples in it
};

struct ThinnedResponse {
  double t0 = 0.0, t1 = 0.0;  // s: interval k spans t0 + [k, k + 1] (t1 - t0) / n
  std::vector<ThinnedSignal> errors;  // e_x, e_y, e_z: hd - h (m), the true error
  // u (m/s), omega, dth1, dth2, dth3 (rad/s): U after the limits; with
  // limits.wheel_speed also wheel_R, wheel_L (rad/s).
  std::vector<ThinnedSignal> inputs;
};

// `log` (RunOptions::record_log) in at most `intervals` intervals (>= 1;
// fewer when the log has fewer samples). An empty log gives no samples.
ThinnedResponse ThinResponse(const Scenario& scenario, const RunLog& log, int intervals);

}  // namespace cleggtune
