// One control sample from a measurement: the step the simulator's closed
// loops (sim/sample_step) and the C API (cleggtune/runtime.h) both run, so
// that what a robot runs is what was simulated and tuned, bit for bit.
// Real-time safe: no allocation, no exception, no lock, no I/O.
#pragma once

#include <Eigen/Core>

#include "cleggtune/control/controller.h"
#include "cleggtune/model/parameters.h"
#include "cleggtune/runtime/actuator_limits.h"

namespace cleggtune {

struct MeasuredSample {
  TaskVector h;          // h_ee(q)
  TaskVector e;          // hd - h, the true tracking error at q
  TaskVector e_measured; // what the law was given: e minus the error offset
  ControlOutput output;  // output.U within the limits
};

// At q (x, y, psi and the joints are read): h and J from the kinematics,
// e = hd - h, the law on e minus `error_offset` (the measurement noise on
// e; nullptr: none), then U clamped to [-limits, limits] (nullptr: none)
// and within `actuator`'s wheel and joint limits (nullptr or unset: none).
MeasuredSample StepAtMeasurement(const Controller& law, ControllerState& state, const ManipulatorParameters& plant,
                                 const State& q, const TaskVector& hd, const TaskVector& hd_dot,
                                 const TaskVector* error_offset, const Input* limits,
                                 const ActuatorLimits* actuator = nullptr);

// The same on a measured error e (J from q; U clamped as above).
ControlOutput StepOnMeasuredError(const Controller& law, ControllerState& state, const ManipulatorParameters& plant,
                                  const State& q, const TaskVector& e, const TaskVector& hd_dot, const Input* limits,
                                  const ActuatorLimits* actuator = nullptr);

}  // namespace cleggtune
