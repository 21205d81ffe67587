// The Clegg (reset) integral of the sliding surface (paper §3.2, SPEC §2):
// the integral of the error restarted, per Cartesian axis, whenever the
// moving-average-filtered error derivative changes sign. It is the reset
// element with pole = 0 and gamma = 0 (reset_element.h), bundled here with
// its own run state for the callers that hold one integral per run.
#pragma once

#include "cleggtune/control/reset_element.h"
#include "cleggtune/model/parameters.h"

namespace cleggtune {

class ResetIntegral {
 public:
  // window W >= 1 samples of the moving average; sample_time Ts > 0.
  // Throws std::invalid_argument otherwise.
  ResetIntegral(int window, double sample_time)
      : law_(CleggParams(window), sample_time),
        state_(law_.MakeState()) {}

  // Sample k with error e_k. Afterwards value() is I_reset_k, the integral of
  // e_0..e_{k-1} restarted at each axis' last reset, and the return value has
  // bit i set when axis i was reset at this sample:
  //   d_k = (e_k - e_{k-1}) / Ts (k >= 1), dbar_k = mean of the last min(k, W) d,
  //   for k >= 2: (dbar_{k-1,i} > 0) != (dbar_{k,i} > 0)  =>  I_reset_{k,i} = 0.
  unsigned Step(const TaskVector& e) { return law_.Step(state_, e); }

  const TaskVector& value() const { return state_.value; }
  const TaskVector& filtered_derivative() const { return state_.dbar; }
  long samples() const { return state_.k; }
  long resets() const { return state_.resets; }

 private:
  // pole = 0, gamma = 0 (no designated initializers: C++17 header).
  static ResetElementParams CleggParams(int window) {
    ResetElementParams p;
    p.pole = 0.0;
    p.gamma = 0.0;
    p.window = window;
    return p;
  }

  ResetElement law_;
  ResetElementState state_;
};

}  // namespace cleggtune
