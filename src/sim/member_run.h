// Private (sim/): the one closed-loop implementation. A run is a member of a
// lockstep batch: a standalone run (ClosedLoopRun) is a batch of one, a
// BatchedClosedLoop run a batch of S. Both take every sample with
// TakeMemberSample and integrate every interval with HoldInterval on a
// BatchedPlantIntegrator, so the per-sample arithmetic, the N_Vector
// operations, the plant's right-hand side and its Jacobian are the same code
// for both; the loops keep only what differs (the batch's retries of a
// failed interval member by member, its batch-wide stop hook; the
// standalone's step-by-step interface).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/input_delay.h"
#include "cleggtune/sim/scenario.h"
#include "sim/delayed_hold.h"
#include "sim/plant_integrator.h"
#include "sim/sample_step.h"

namespace cleggtune {

// One run's state: the controller's memory, the metrics, the plant state at
// t_k (authoritative between samples: the platform part is handed to the
// batch's integrator for each interval and read back), the commands in
// flight, the noise generator and what the result collects (log, tail).
struct MemberRun {
  // `input_delay` (s) and `noise_seed` are this member's; `options` only for
  // the log and the tail (record_log, tail_seconds).
  MemberRun(const Controller& controller, const Scenario& scenario, double input_delay,
            std::uint64_t noise_seed, const RunOptions& options);

  const Controller* controller;
  ControllerState controller_state;
  MetricsAccumulator metrics;
  State q;
  ControlOutput last_output;
  Input U_applied = Input::Zero();         // over the interval (no latency)
  std::unique_ptr<InputDelayLine> delay;  // only with input_delay > 0
  DelayedInputs delayed;                  // with a latency: the two parts' inputs
  std::mt19937_64 rng;                    // measurement noise, seeded per member
  std::normal_distribution<double> normal{0.0, 1.0};
  long damped_samples = 0;
  long k = 0;   // samples taken
  long n = 0;   // samples scheduled
  double tail_start = 0.0;  // s, first sample time kept in result.tail
  bool running = true;
  RunResult result;  // controller name, status, message, log, tail
};

// Takes member mb's sample at t: checks the state, measures (with mb's
// noise), steps the controller, accumulates the metrics, pushes the command
// into the delay line, appends the log and tail rows, then (with k + 1
// samples taken) `stop_after_sample` (may be null or empty), the divergence
// check and the end of the schedule. Returns why the run ends here (the
// schedule's end is {kOk, ""}), or nothing when it goes on.
std::optional<RunStop> TakeMemberSample(const Scenario& scenario, double t, const ReferenceSample& ref,
                                        const std::vector<const Disturbance*>& disturbances,
                                        const std::function<std::string(const Metrics&)>* stop_after_sample,
                                        MemberRun* mb);

// Ends mb's run with that status and reason.
inline void StopMember(MemberRun* mb, RunStatus status, std::string why) {
  mb->running = false;
  mb->result.status = status;
  mb->result.message = std::move(why);
}

// Integrates members[m] (the running ones) over [t, t + Ts) under the
// zero-order hold: the platforms by `integrator` (member m is its member m),
// each member under the input it holds on each part, the arm joints
// exactly. With per-member steps (`erk`) each member's interval is split at
// its own arrival instant only (one part without a latency); with shared
// steps (CVODE) at the union of the members' arrival instants. `advance()`
// integrates the integrator's members over the spans set (SetSpan) and
// returns false when no member is left running (it stops the members that
// failed). `splits` is scratch space.
bool HoldInterval(const Scenario& scenario, double t, double t_next, std::vector<MemberRun>& members,
                  BatchedPlantIntegrator& integrator, const std::function<bool()>& advance,
                  std::vector<double>* splits);

// The member's RunResult: its status, message, log and tail with the
// metrics, sample count, stop time and damped samples (integrator counters
// and wall time are the caller's).
RunResult MemberResult(const MemberRun& mb, double sample_time);

}  // namespace cleggtune
