// SPEC §4's check gains (lambda1 10, kD 1, delta 0.2), which settle on the
// default dynamic platform; shared by the sim tests.
#pragma once

#include "cleggtune/control/controller.h"

namespace cleggtune::testing_util {

inline ControllerConfig CheckGains(const std::string& type, double k_cl = 0.5) {
  ControllerConfig c;
  c.name = type == "smc" ? "SMC" : "SMC+Clegg";
  c.type = type;
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = k_cl;
  return c;
}

}  // namespace cleggtune::testing_util
