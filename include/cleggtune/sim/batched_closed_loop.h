// Batched lockstep evaluation: one controller config on S plant variants that
// differ only in the platform parameters B (eq. 9), as a robust tuner needs.
//
// All members share every sample instant t_k = k Ts and every controller
// step: the controllers (one const Controller, one ControllerState
// per member) are stepped in one loop over the members, and the S platforms
// (5 states each) are integrated between samples as ONE SUNDIALS system of
// 5 S states with the scenario's method, rtol, atol and max_steps. The arm
// joints are integrated exactly, as in the single run. Reference,
// disturbances, limits, the platform mode and the measurement noise (each
// member sees the seeded sequence its standalone run would see) are the
// scenario's. The input latency (plant.input_delay, sim/input_delay.h) is
// the scenario's for every member unless the batch is given one per member:
// members with DIFFERENT delays share the integrator, which then stops at
// the union of their arrival instants inside each interval (a member whose
// input does not change there is merely restarted, within the tolerance).
//
// Each member's RunResult is what ClosedLoop::Run on the scenario with that
// member's B returns, up to the integrator tolerance (the step sizes are the
// batch's, not the member's own): same status, stop time and sample count,
// metrics within the tolerance. A member that diverges (||e|| >
// divergence_error, a non-finite state or control, or an integrator failure
// that a retry of that member alone reproduces) is frozen: its derivative is
// zero from then on, so it neither moves nor shrinks the steps of the others.
//
// There is no per-sample log (RunOptions::record_log) nor held reference in
// a batched run: a member's log comes from a standalone run of
// MemberScenario(m).
//
// BatchedClosedLoop is const after construction and holds no per-run state:
// many candidates may be evaluated from several threads at once.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

using PlatformB = std::array<double, 6>;  // B1..B6 of eq. 9, SI units

struct BatchRunResult {
  // One per member, in the order of the B list. `integrator` holds the
  // batch's counters up to the sample where the member stopped and
  // `wall_ms` the batch's elapsed time at that point.
  std::vector<RunResult> members;
  IntegratorStats integrator;  // the batch's counters over the whole run
  long retries = 0;            // intervals re-integrated member by member after a failure
  double wall_ms = 0.0;
};

struct BatchRunOptions {
  // Called once per sample instant, after every running member took sample
  // k, with each member's running metrics (a member that stopped keeps its
  // last ones) and the number of members that stopped early so far (status
  // not kOk). A non-empty reason stops the members still running with
  // RunStatus::kConstraint at this sample (e.g. a robust statistic of a
  // `max`-constrained metric already exceeds its bound). Unset: never.
  std::function<std::string(const std::vector<Metrics>& running, int stopped_early)> stop_after_sample;
  // Called for each running member right after it took a sample (before
  // the divergence checks, where ClosedLoop::Run calls
  // RunOptions::stop_after_sample), with its running metrics: a non-empty
  // reason stops THAT member alone with RunStatus::kConstraint, as its
  // standalone run with the same RunOptions::stop_after_sample would stop
  // (its RunResult is the one of then). With shared steps (CVODE) its plant
  // runs on to the end, unseen, so that the batch's steps and the other
  // members are the same whether or not it was stopped (a search's archive
  // must not depend on early_stop); with per-member steps (erk) nobody
  // depends on it and it stops, unless stop_after_sample is set too. Unset:
  // never.
  std::function<std::string(int member, const Metrics& running)> stop_member_after_sample;
  // Polled once per sample: when set, the members still running stop with
  // RunStatus::kCancelled. The process-wide flag by default; null for
  // callers that stop between runs themselves (the tuner).
  const std::atomic<bool>* cancel = &CancellationFlag();
  // Record every member's RunLog (as RunOptions::record_log): N rows per
  // member. Off by default (a search needs the metrics only).
  bool record_log = false;
};

class BatchedClosedLoop {
 public:
  // Throws std::invalid_argument when the scenario is invalid, the list is
  // empty, or a member's B is invalid (B1 <= 0, B2 <= 0, non-finite).
  // input_delays: one plant.input_delay (s, finite, >= 0) per member, or
  // empty for the scenario's own for all (std::invalid_argument otherwise).
  // `noise_seeds`: empty, every member draws the scenario's noise sequence
  // (noise.seed); else one seed per member, whose sequence is the one its
  // standalone run with that noise.seed draws (robust tuning's noise
  // samples); throws std::invalid_argument when the sizes differ.
  BatchedClosedLoop(const Scenario& scenario, std::vector<PlatformB> members,
                    std::vector<double> input_delays = {}, std::vector<std::uint64_t> noise_seeds = {});

  const Scenario& scenario() const { return loop_.scenario(); }
  int size() const { return static_cast<int>(members_.size()); }
  const std::vector<PlatformB>& members() const { return members_; }
  const std::vector<double>& input_delays() const { return input_delays_; }
  const std::vector<std::uint64_t>& noise_seeds() const { return noise_seeds_; }
  // The scenario of member m alone: the scenario with plant.B = members()[m],
  // plant.input_delay = input_delays()[m] (and noise.seed = noise_seeds()[m]
  // when given).
  Scenario MemberScenario(int member) const;

  // One lockstep run of all members. Never throws for numerical outcomes;
  // throws std::invalid_argument only for an invalid controller config.
  // options.cancel (the process-wide cancellation flag of
  // common/cancellation.h by default) is polled once per sample: the members
  // still running then stop with RunStatus::kCancelled.
  BatchRunResult Run(const ControllerConfig& controller, const BatchRunOptions& options = {}) const;
  // One lockstep run where member m runs controller one_per_member[m] (the
  // members may share a B: a search round's candidates on one plant). Each
  // member's RunResult is ClosedLoop::Run of MemberScenario(m) with its
  // controller, up to the integrator tolerance, as above. Throws
  // std::invalid_argument when the list's size is not size() or a config is
  // invalid.
  BatchRunResult Run(const std::vector<ControllerConfig>& one_per_member, const BatchRunOptions& options = {}) const;

 private:
  // configs[m]: member m's controller (equal pointers share one law).
  BatchRunResult Run(const std::vector<const ControllerConfig*>& configs, const BatchRunOptions& options) const;

  ClosedLoop loop_;  // the nominal loop: scenario, geometry, reference
  std::vector<PlatformB> members_;
  std::vector<double> input_delays_;  // one per member
  std::vector<std::uint64_t> noise_seeds_;  // empty: the scenario's for all
};

}  // namespace cleggtune
