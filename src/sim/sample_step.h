// Private (sim/): one sample of the closed loop, the same arithmetic for a
// standalone run (ClosedLoopRun) and for each member of a batch
// (BatchedClosedLoop): measure, step the controller, saturate, accumulate
// the metrics, add the disturbances; then the checks that end a run and the
// zero-order hold over the interval. The loops keep only their own
// bookkeeping (logs, the batch's shared integrator and retries).
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/task/reference.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

// Why a run ends at this sample.
struct RunStop {
  RunStatus status = RunStatus::kDiverged;
  std::string why;
};

// What one sample produced.
struct SampleOutcome {
  TaskVector h;          // end effector at t_k
  TaskVector e;          // true tracking error hd(t_k) - h
  TaskVector e_measured; // the error the controller was given: e minus the noise
  ControlOutput output;  // output.U: the controller's U within the input limits
  Input U_applied;       // output.U plus the disturbances active at t_k
};

// The disturbances acting at t: on [start, end), a window edge within 1e-9
// Ts of t counting as that sample. `active` is overwritten.
void ActiveDisturbances(const Scenario& scenario, double t, std::vector<const Disturbance*>* active);

// Sample k's measurement noise on the position, position_std N(0, 1) per
// axis in axis order (zero, and nothing drawn, without noise). Every run of
// a scenario draws the same sequence.
TaskVector DrawNoise(const NoiseOptions& noise, std::mt19937_64& rng, std::normal_distribution<double>& normal);

// A non-finite plant state at the start of a sample ends the run.
inline std::optional<RunStop> CheckState(const State& q) {
  if (q.allFinite()) [[likely]] return std::nullopt;
  return RunStop{RunStatus::kNonFinite, "non-finite plant state"};
}

// One sample at q: e = hd - h(q), the controller's step on the measured e -
// noise, U limited, the metrics, the disturbances added.
SampleOutcome TakeSample(const Scenario& scenario, const Controller& controller, ControllerState& state,
                         const State& q, const ReferenceSample& ref, const TaskVector& noise,
                         const std::vector<const Disturbance*>& disturbances, MetricsAccumulator* metrics);

// Why the run ends after sample t (the messages of CheckSample).
RunStop SampleStop(double error_norm, double t, double divergence_error);

// The end of a run after sample t: the tracking error beyond
// divergence_error, or a non-finite U. Inline: called once per sample.
inline std::optional<RunStop> CheckSample(const Scenario& scenario, const SampleOutcome& sample, double t) {
  const double err = sample.e.norm();
  const double limit = scenario.simulation.divergence_error;
  if ((err <= limit) && sample.output.U.allFinite()) [[likely]] return std::nullopt;
  return SampleStop(err, t, limit);
}

// The zero-order hold's start on [t_k, t_{k+1}): the kinematic platform's
// velocities are the applied command (platform: its 5 states).
inline void HoldPlatformVelocities(const Scenario& scenario, const Input& U_applied, double* platform) {
  if (scenario.plant.platform == PlatformMode::kKinematic) {
    platform[kU] = U_applied[0];
    platform[kOmega] = U_applied[1];
  }
}

// The arm joints over the interval, exactly: theta' = dtheta is constant.
inline void AdvanceArm(const Input& U_applied, double dt, State* q) {
  for (int i = 0; i < 3; ++i) (*q)[kTheta1 + i] += U_applied[2 + i] * dt;
}

}  // namespace cleggtune
