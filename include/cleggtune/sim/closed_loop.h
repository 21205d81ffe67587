// The sampled-data closed loop (SPEC §3): the controller samples at t_k = k Ts,
// its output is held (zero-order hold), and the plant is integrated between
// samples by the in-house Dormand-Prince 5(4) (erk) or SUNDIALS (CVODE Adams/BDF).
//
// ClosedLoop is const after construction and holds no per-run state: a tuner
// may call Run() for many gain sets from several threads at once.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/enum_table.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/task/reference.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

// How a run ended. Everything but kOk stopped early: its metrics cover the
// samples taken (partial), so such a run is never a feasible tuning point.
enum class RunStatus {
  kOk,                 // all N samples taken
  kDiverged,           // ||e|| > simulation.divergence_error
  kNonFinite,          // a non-finite plant state or control output
  kIntegratorFailure,  // SUNDIALS failed on an interval (or could not be set up)
  kCancelled,          // the cancellation flag (Ctrl-C): not a result
  kConstraint,         // a `max` constraint was already exceeded: cannot be feasible
};
}  // namespace cleggtune

namespace cleggtune {
template <>
struct EnumTable<RunStatus> {
  static constexpr EnumEntry<RunStatus> kEntries[] = {
      {RunStatus::kOk, "ok", "all N samples taken"},
      {RunStatus::kDiverged, "diverged", "the tracking error exceeded simulation.divergence_error"},
      {RunStatus::kNonFinite, "non_finite", "a plant state or control output was not finite"},
      {RunStatus::kIntegratorFailure, "integrator_failure", "the ODE solver failed on a sample interval"},
      {RunStatus::kCancelled, "cancelled", "stopped by Ctrl-C (not a result)"},
      {RunStatus::kConstraint, "constraint", "stopped once a max constraint was exceeded (cannot be feasible)"},
  };
};

// One row per controller sample k (only when RunOptions::record_log).
struct RunLog {
  std::vector<double> t;           // s
  std::vector<TaskVector> hd;      // reference position (m)
  std::vector<TaskVector> hd_dot;  // reference velocity (m/s)
  std::vector<TaskVector> h;       // true end-effector position (m)
  std::vector<TaskVector> e;       // true tracking error hd - h (m)
  std::vector<TaskVector> e_measured;  // what the controller was given: e minus the noise (m)
  std::vector<TaskVector> s;       // sliding surface (m)
  std::vector<TaskVector> dbar;    // filtered error derivative (m/s)
  std::vector<Input> U;            // controller output U = U_C + U_D (after limits)
  std::vector<Input> U_D;          // discontinuous component
  std::vector<Input> U_applied;    // U + disturbance, what the plant receives
  std::vector<State> q;            // plant state at t_k
  std::vector<int> resets;         // axis resets fired at k (0..3)
  std::vector<unsigned char> damped;  // 1 when the damped pseudoinverse was used
};

// The true error over the end of a run, without the full log: what
// sim/settling.h examines (RunOptions::tail_seconds).
struct RunTail {
  std::vector<double> t;       // s
  std::vector<TaskVector> e;   // m, hd - h
};

struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;
  long error_test_failures = 0;
};

struct RunResult {
  std::string controller;
  RunStatus status = RunStatus::kOk;
  std::string message;     // why a run diverged; empty when ok
  double stop_time = 0.0;  // time of the last sample taken (s)
  long samples = 0;        // samples taken (N when ok)
  Metrics metrics;         // over the samples taken (partial when diverged)
  long damped_samples = 0;
  IntegratorStats integrator;
  double wall_ms = 0.0;
  std::optional<RunLog> log;
  std::optional<RunTail> tail;  // with RunOptions::tail_seconds > 0
};

struct RunOptions {
  bool record_log = false;
  // Keep t and e of the samples in the last tail_seconds of the scheduled
  // run (t >= (N - 1) Ts - tail_seconds) in RunResult::tail: the evidence of
  // settling at a cost of tail_seconds / Ts samples, not N.
  double tail_seconds = 0.0;
  // Hold the reference still at its start point (hd_dot = 0): the set-up of
  // the local stability analysis around the initial configuration.
  bool hold_reference = false;
  // Polled once per sample: when set, the run ends with status kCancelled.
  // The process-wide flag by default; null for callers that stop between
  // runs themselves (the tuner never archives a cut-off run).
  const std::atomic<bool>* cancel = &CancellationFlag();
  // Called after each sample's metrics are accumulated (metrics.samples = k + 1
  // taken), before the divergence check, with the running metrics (each of
  // them only grows with k). A non-empty reason ends the run there with
  // RunStatus::kConstraint (e.g. a `max` constraint already exceeded: the run
  // cannot be feasible whatever follows). Unset: never.
  std::function<std::string(const Metrics& running)> stop_after_sample;
};

class ClosedLoop;
class InputDelayLine;

class ClosedLoop {
 public:
  // Throws std::invalid_argument when the scenario is invalid.
  explicit ClosedLoop(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  const MobileManipulator& model() const { return model_; }
  const Reference& reference() const { return reference_; }

  // One closed-loop run. Never throws for numerical outcomes: divergence,
  // non-finite states and integrator failures come back as a status.
  // Throws std::invalid_argument only for an invalid controller config.
  RunResult Run(const ControllerConfig& controller, const RunOptions& options = {}) const;

 private:
  Scenario scenario_;
  MobileManipulator model_;
  Reference reference_;
};

// One run, sample by sample: what ClosedLoop::Run does, opened up for
// analyses that need the loop's state between samples (e.g. the one-step map
// linearised by finite differences). Per-run state only; the loop is shared.
// It is a lockstep batch of one member (sim/member_run.h): the same code as
// every member of a BatchedClosedLoop run.
class ClosedLoopRun {
 public:
  ClosedLoopRun(const ClosedLoop& loop, const ControllerConfig& controller,
                const RunOptions& options = {});
  ~ClosedLoopRun();
  ClosedLoopRun(const ClosedLoopRun&) = delete;
  ClosedLoopRun& operator=(const ClosedLoopRun&) = delete;

  // Takes sample k = samples_taken(): measures e_k, computes U_k, adds it to
  // the metrics (and log), then integrates the plant to t_{k+1}. Returns false
  // once the run has ended (all N samples taken, or diverged).
  bool Step();
  bool finished() const;
  long samples_taken() const;
  double time() const;  // t_k of the next sample

  // The plant state at t_k and the controller's memory, open for perturbation.
  State& state();
  ControllerState& controller_state();
  const ControlOutput& last_output() const;
  const Controller& controller() const;
  // The commands in flight when plant.input_delay > 0 (sim/input_delay.h),
  // open for perturbation like state(); null without a latency.
  InputDelayLine* input_delay();

  // The result so far (final once finished()).
  RunResult Result() const;

 private:
  struct Impl;
  const ClosedLoop& loop_;
  RunOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cleggtune
