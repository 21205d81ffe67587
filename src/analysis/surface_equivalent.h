// Private (analysis/): the law the linearisations of the sampled loop step,
// shared by the stability map (stability.cc) and the linearised delay
// margin (delay_margin.cc).
#pragma once

#include "cleggtune/control/controller.h"

namespace cleggtune {

// The law with the memory folded into one integral: U depends on the
// integrals only through w = (1 - K_Cl) I_all + K_Cl I_reset (eq. 27), so an
// SMC-law run whose I_all holds w computes exactly the U of the Clegg law,
// with no reset decision involved. (For the super-twisting types this drops
// the super-twisting term: a known simplification of the maps.)
inline ControllerConfig SurfaceEquivalent(const ControllerConfig& controller) {
  ControllerConfig c = controller;
  c.type = "smc";
  c.name = controller.name + " (linearised)";
  return c;
}

}  // namespace cleggtune
