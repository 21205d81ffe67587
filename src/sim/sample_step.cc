#include "sim/sample_step.h"

#include "cleggtune/runtime/measured_step.h"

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
  // The runtime's step (runtime/measured_step.h): what a robot runs.
  MeasuredSample m = StepAtMeasurement(controller, state, sc.plant, q, ref.position, ref.velocity,
                                       sc.noise.position_std > 0 ? &noise : nullptr,
                                       sc.limits ? &*sc.limits : nullptr, &sc.actuator_limits);
  out.h = m.h;
  out.e = m.e;
  out.e_measured = m.e_measured;
  out.output = m.output;
  const Input& U = out.output.U;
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
