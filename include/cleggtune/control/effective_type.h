// The simpler law a controller's gains make it in practice. A tuner that
// drives a gain towards the value where a term of the law vanishes stops at
// a tiny but nonzero number (a picked K_Cl of 3.5e-19): the config still
// says smc_clegg, but the run is SMC's to the last bit the solver resolves.
// EffectiveController says so, with the bound that decides it.
//
// Over a run of length T (s), with the integrator's relative tolerance rtol
// as the resolution (a change below rtol of a term's size is below what the
// solver resolves):
//  - K_Cl: s = e + lambda1 (I_all + K_Cl (R - I_all)); |R - I_all| <= 2 T max|e|
//    (R and I_all both integrate or filter e, from 0, over at most T), so the
//    reset part moves s by at most 2 lambda1 K_Cl T max|e|. When
//    2 lambda1 K_Cl T <= rtol the law is its type without the reset element
//    (smc_clegg, smc_reset -> smc; sta_reset -> sta).
//  - gamma: a reset multiplies R by gamma. |1 - gamma| <= rtol never resets
//    (with pole 0, R = I_all sample for sample: again the type without the
//    reset element); |gamma| <= rtol is the full reset, gamma = 0.
//  - pole: 1/(s + pole) differs from the integrator 1/s over T by at most a
//    factor 1 - exp(-pole T) <= pole T of R; pole T <= rtol is pole = 0 (the
//    Clegg integrator: smc_reset with gamma 0 -> smc_clegg).
//  - k2 (super-twisting): v moves by at most k2 T over the run, against the
//    sqrt term's k1 sqrt(delta) at the edge of the linear zone of sat(s /
//    delta); k2 T <= rtol k1 sqrt(delta) is k2 = 0 (the sqrt law alone).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/control/controller.h"

namespace cleggtune {

struct EffectiveGain {
  std::string key;    // "K_Cl"
  double value = 0;   // the config's value, e.g. 3.5e-19
  double acts_as = 0; // the value the law behaves as (0, or 1 for gamma)
  std::string why;    // "2 lambda1 K_Cl T = 5.6e-16 <= rtol 1e-08"
};

struct EffectiveController {
  std::string type;                  // the simpler type, or the config's own
  std::vector<EffectiveGain> gains;  // the gains that act as a limit value (empty: the config is what it says)
  bool Simpler(const ControllerConfig& c) const { return !gains.empty() || type != c.type; }
  // "effectively smc: K_Cl 3.5e-19 (2 lambda1 K_Cl T = 5.6e-16 <= rtol 1e-08)"; "" when nothing is simpler.
  std::string Text(const ControllerConfig& c) const;
};

// `c` over a run of `duration` s resolved to `rtol` (both > 0).
EffectiveController EffectiveControllerOf(const ControllerConfig& c, double duration, double rtol);

}  // namespace cleggtune
