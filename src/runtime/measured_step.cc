#include "cleggtune/runtime/measured_step.h"

#include "cleggtune/model/kinematics.h"

namespace cleggtune {
namespace {

void Limit(const Input* limits, const ActuatorLimits* actuator, Input* U) {
  if (limits) *U = U->cwiseMax(-*limits).cwiseMin(*limits);
  if (actuator && actuator->IsSet()) actuator->Apply(U);
}

}  // namespace

MeasuredSample StepAtMeasurement(const Controller& law, ControllerState& state, const ManipulatorParameters& plant,
                                 const State& q, const TaskVector& hd, const TaskVector& hd_dot,
                                 const TaskVector* error_offset, const Input* limits,
                                 const ActuatorLimits* actuator) {
  MeasuredSample out;
  TaskJacobian J;
  EndEffectorKinematics<double>(plant, q, &out.h, &J);
  out.e = hd - out.h;
  out.e_measured = out.e;
  if (error_offset) {
    for (int i = 0; i < kTaskSize; ++i) out.e_measured[i] -= (*error_offset)[i];
  }
  out.output = law.Step(state, out.e_measured, hd_dot, J);
  Limit(limits, actuator, &out.output.U);
  return out;
}

ControlOutput StepOnMeasuredError(const Controller& law, ControllerState& state, const ManipulatorParameters& plant,
                                  const State& q, const TaskVector& e, const TaskVector& hd_dot, const Input* limits,
                                  const ActuatorLimits* actuator) {
  TaskJacobian J;
  EndEffectorKinematics<double>(plant, q, nullptr, &J);
  ControlOutput out = law.Step(state, e, hd_dot, J);
  Limit(limits, actuator, &out.U);
  return out;
}

}  // namespace cleggtune
