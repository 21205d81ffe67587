// The two pieces the sliding-mode laws share (paper eqs. 13, 22, 27; SPEC
// §2, §2b), written as the exact expressions SlidingModeController uses, so
// that routing a law through them leaves its arithmetic unchanged bit for bit.
#pragma once

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

// s = e + lambda1 ((1 - K_Cl) I_all + K_Cl R): the surface of SMC (K_Cl = 0,
// eq. 13), of SMC+Clegg (R = I_reset, eq. 27 with the text's weights) and of
// the other reset elements (R their state). lambda1 in 1/s, e in m, I_all and
// R in m s (for a pure integrator).
inline TaskVector SlidingSurface(const TaskVector& e, const TaskVector& integral_all,
                                 const TaskVector& reset_state, double lambda1, double k_cl) {
  return e + lambda1 * ((1.0 - k_cl) * integral_all + k_cl * reset_state);
}

// kD s / (||s|| + delta): SMC's smoothed unit vector (eq. 22), in m/s for kD
// in m/s; delta (m) > 0 keeps it continuous at s = 0.
inline TaskVector BoundaryLayer(const TaskVector& s, double k_d, double delta) {
  return k_d * s / (s.norm() + delta);
}

}  // namespace cleggtune
