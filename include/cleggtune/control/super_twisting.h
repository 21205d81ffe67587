// The super-twisting algorithm (a second-order sliding mode) as the
// discontinuous part of the control, in place of SMC's boundary layer
// kD s / (||s|| + delta) (SPEC §2b). Per Cartesian axis i, with
// sat(x) = min(1, max(-1, x)) and v_0 = 0:
//   w_{k,i}   = k1 sqrt(|s_{k,i}|) sat(s_{k,i} / delta) + v_{k,i}
//   v_{k+1,i} = v_{k,i} + Ts k2 sat(s_{k,i} / delta)
// and U_D = J+ w. v is the explicit-Euler integral of k2 sat(s / delta); it
// is never reset. With delta -> 0, sat(s / delta) -> sign(s) and this is
// Levant's algorithm: on s' = -w + rho with |rho'| <= L it reaches s = s' = 0
// in finite time (in the sampled loop, |s| = O(Ts^2), |s'| = O(Ts)); delta > 0
// trades that exactness for a continuous w near s = 0.
//
// Const law + per-run state (DESIGN.md, practice 1).
#pragma once

#include <string>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

struct SuperTwistingParams {
  // Defaults: SPEC §2b's check gains for super-twisting on the reset surface.
  double k1 = 1.0;     // m^1/2/s, > 0: gain of the sqrt(|s|) term
  double k2 = 0.5;     // m/s^2, >= 0: rate of the integral term v
  double delta = 0.5;  // m, > 0: width of the linear zone of sat(s / delta)

  // False (and a message naming each bad key with its value) when out of range.
  bool IsValid(std::string* error) const;
};

struct SuperTwistingState {
  TaskVector v = TaskVector::Zero();  // v_k (m/s), the integral term
};

class SuperTwisting {
 public:
  // Throws std::invalid_argument (naming the key and value) when the params
  // are invalid or the sample time Ts is not a positive finite number.
  SuperTwisting(const SuperTwistingParams& params, double sample_time);

  SuperTwistingState MakeState() const { return SuperTwistingState{}; }

  // Sample k with surface s_k: returns w_k (m/s) and advances state.v to v_{k+1}.
  // A NaN in s propagates to w (sat keeps NaN), so a broken run is detected
  // downstream instead of being driven by a made-up sign.
  TaskVector Step(SuperTwistingState& state, const TaskVector& s) const;

  const SuperTwistingParams& params() const { return params_; }
  double sample_time() const { return sample_time_; }

 private:
  SuperTwistingParams params_;
  double sample_time_;
  double ts_k2_;  // Ts k2, the largest change of v per sample (m/s)
};

}  // namespace cleggtune
