// A short closed loop shared by the tests of the analyses and of the
// reproduction: the inclined square with 1 s edges and a disturbance at
// [1.5, 1.7) s, and the check-value gains (lambda1 10, kD 1, delta 0.2,
// K_Cl 0.5), which settle on every platform variant.
#pragma once

#include <gtest/gtest.h>

#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune::testing_util {

inline Scenario ShortScenario(PlatformMode mode, double duration = 4.0) {
  Scenario s;
  s.plant.platform = mode;
  s.simulation.duration = duration;
  s.simulation.integrator = {IntegratorMethod::kErk, 1e-8, 1e-10, 100000};
  s.reference.edge_time = 1.0;
  s.reference.side = 0.2;
  s.disturbances = {Disturbance{1.5, 1.7, Disturbance{}.input}};
  return s;
}

inline ControllerConfig ShortController(const std::string& type) {
  ControllerConfig c;
  c.type = type;
  c.name = type == "smc" ? "SMC" : "SMC+Clegg";
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = 0.5;
  return c;
}

// The same trajectory: every metric of the error and the input equal to the
// bit (not the reset count: SMC+Clegg at K_Cl = 0 still counts its resets).
inline void ExpectSameMetrics(const Metrics& a, const Metrics& b) {
  for (const MetricInfo& m : MetricCatalogue()) {
    if (!m.whole) {
      EXPECT_EQ(a[m.id], b[m.id]) << m.name;
    }
  }
}

}  // namespace cleggtune::testing_util
