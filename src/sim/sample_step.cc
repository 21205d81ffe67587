#include "sim/sample_step.h"

#include "cleggtune/model/kinematics.h"

namespace cleggtune {

void ActiveDisturbances(const Scenario& scenario, double t, std::vector<const Disturbance*>* active) {
  active->clear();
  const double tol = 1e-9 * scenario.simulation.sample_time;
  for (const Disturbance& d : scenario.disturbances) {
    if (t >= d.start - tol && t < d.end - tol) active->push_back(&d);
  }
}

TaskVector DrawNoise(const NoiseOptions& noise, std::mt19937_64& rng, std::normal_distribution<double>& normal) {
  TaskVector n = TaskVector::Zero();
  if (noise.position_std > 0) {
    for (int i = 0; i < kTaskSize; ++i) n[i] = noise.position_std * normal(rng);
  }
  return n;
}

SampleOutcome TakeSample(const Scenario& sc, const Controller& controller, ControllerState& state,
                         const State& q, const ReferenceSample& ref, const TaskVector& noise,
                         const std::vector<const Disturbance*>& disturbances, MetricsAccumulator* metrics) {
  SampleOutcome out;
  TaskJacobian J;
  EndEffectorKinematics<double>(sc.plant, q, &out.h, &J);
  out.e = ref.position - out.h;
  TaskVector e_measured = out.e;
  if (sc.noise.position_std > 0) {
    for (int i = 0; i < kTaskSize; ++i) e_measured[i] -= noise[i];
  }
  out.output = controller.Step(state, e_measured, ref.velocity, J);
  Input& U = out.output.U;
  if (sc.limits) U = U.cwiseMax(-*sc.limits).cwiseMin(*sc.limits);
  if (sc.actuator_limits.IsSet()) [[unlikely]] sc.actuator_limits.Apply(&U);
  metrics->Add(out.e, U, out.output.U_D, out.output.resets);
  out.U_applied = U;
  for (const Disturbance* d : disturbances) out.U_applied += d->input;
  return out;
}

RunStop SampleStop(double err, double t, double divergence_error) {
  if (!(err <= divergence_error)) {
    return RunStop{RunStatus::kDiverged, "tracking error " + std::to_string(err) +
                                             " m exceeds divergence_error at t = " + std::to_string(t) + " s"};
  }
  // Otherwise U was not finite: the only other way here.
  return RunStop{RunStatus::kNonFinite, "non-finite control output at t = " + std::to_string(t) + " s"};
}

}  // namespace cleggtune
