#include "cleggtune/sim/simulated_delay_margin.h"

#include <cmath>
#include <stdexcept>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

// Whether a run at this total delay tracks; `why` says why not.
bool Tracks(const Scenario& scenario, const ControllerConfig& controller, double delay,
            const SimulatedDelayMarginOptions& o, std::string* why) {
  Scenario s = scenario;
  s.plant.input_delay = delay;
  const double bound = o.max_error_bound;
  RunOptions options;  // Ctrl-C ends the run (cancelled: not tracking; the caller checks the flag)
  if (!o.cancellable) options.cancel = nullptr;
  // max_error only grows: a run past the bound cannot track, stop it there.
  options.stop_after_sample = [bound](const Metrics& m) -> std::string {
    return m[Metric::kMaxError] > bound ? "max_error above the bound" : "";
  };
  const RunResult r = ClosedLoop(s).Run(controller, options);
  if (r.status == RunStatus::kOk && r.metrics[Metric::kMaxError] <= bound) return true;
  if (r.status == RunStatus::kConstraint || r.status == RunStatus::kOk) {
    *why = "max_error " + std::to_string(r.metrics[Metric::kMaxError]) + " m > " + std::to_string(bound) + " m";
  } else {
    *why = std::string(ToString(r.status)) + ": " + r.message;
  }
  return false;
}

}  // namespace

bool SimulatedDelayMarginOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(max_delay > 0 && std::isfinite(max_delay))) why += "delay margin: max_delay must be > 0; ";
  if (!(tolerance > 0 && tolerance < max_delay)) why += "delay margin: tolerance must be in (0, max_delay); ";
  if (!(max_error_bound > 0)) why += "delay margin: max_error_bound must be > 0; ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

SimulatedDelayMargin ComputeSimulatedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                 const SimulatedDelayMarginOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!controller.IsValid(&error)) throw std::invalid_argument(error);
  SimulatedDelayMargin r;
  r.max_error_bound = options.max_error_bound;
  const double d0 = scenario.plant.input_delay;
  std::string why;
  ++r.runs;
  if (!Tracks(scenario, controller, d0, options, &why)) {
    r.tracks_without = false;
    r.lost = why;
    return r;
  }
  ++r.runs;
  if (Tracks(scenario, controller, d0 + options.max_delay, options, &why)) {
    r.beyond_bracket = true;
    r.margin = options.max_delay;
    return r;
  }
  r.lost = why;
  double lo = 0.0, hi = options.max_delay;
  while (hi - lo > options.tolerance) {
    const double mid = 0.5 * (lo + hi);
    ++r.runs;
    if (Tracks(scenario, controller, d0 + mid, options, &why)) {
      lo = mid;
    } else {
      hi = mid;
      r.lost = why;
    }
  }
  r.margin = lo;
  return r;
}

}  // namespace cleggtune
