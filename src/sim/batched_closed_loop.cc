#include "cleggtune/sim/batched_closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "cleggtune/common/clock.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/sim/input_delay.h"
#include "sim/delayed_hold.h"
#include "sim/plant_integrator.h"
#include "sim/sample_step.h"

namespace cleggtune {
namespace {

constexpr int kMember = BatchedPlantIntegrator::kMemberSize;

std::vector<PlatformB> Validated(const Scenario& scenario, std::vector<PlatformB> members) {
  if (members.empty()) throw std::invalid_argument("a batched run needs at least one plant sample");
  for (std::size_t i = 0; i < members.size(); ++i) {
    ManipulatorParameters p = scenario.plant;
    p.B = members[i];
    std::string why;
    if (!p.IsValid(&why)) {
      throw std::invalid_argument("plant sample " + std::to_string(i) + ": " + why);
    }
  }
  return members;
}

// One delay per member: the scenario's when none are given.
std::vector<double> ValidatedDelays(const Scenario& scenario, std::size_t members, std::vector<double> delays) {
  if (delays.empty()) return std::vector<double>(members, scenario.plant.input_delay);
  if (delays.size() != members) {
    throw std::invalid_argument("a batched run needs one input delay per plant sample (" +
                                std::to_string(members) + "), got " + std::to_string(delays.size()));
  }
  for (std::size_t i = 0; i < delays.size(); ++i) {
    if (!(delays[i] >= 0.0) || !std::isfinite(delays[i])) {
      throw std::invalid_argument("plant sample " + std::to_string(i) + ": input_delay must be finite and >= 0, got " +
                                  std::to_string(delays[i]));
    }
  }
  return delays;
}

// Per-member run state: what ClosedLoopRun holds for one run, minus the
// integrator (shared by the batch) and the noise generator (one sequence,
// the same for every member).
struct Member {
  Member(const Controller& controller, double sample_time, const State& q0)
      : controller_state(controller.MakeState()), metrics(sample_time), q(q0) {}
  ControllerState controller_state;
  long damped_samples = 0;
  MetricsAccumulator metrics;
  State q;
  Input U_applied = Input::Zero();    // over the interval (no latency)
  std::unique_ptr<InputDelayLine> delay;  // only with input_delay > 0
  DelayedInputs delayed;              // with a latency: the two parts' inputs
  long k = 0;  // samples taken
  bool running = true;
  RunResult result;
  // Stopped by stop_member_after_sample: its result as of then. The member
  // runs on to the end, so that the batch's steps, and hence the other
  // members, do not depend on whether it was stopped.
  std::optional<RunResult> stopped;
};

}  // namespace

BatchedClosedLoop::BatchedClosedLoop(const Scenario& scenario, std::vector<PlatformB> members,
                                     std::vector<double> input_delays, std::vector<std::uint64_t> noise_seeds)
    : loop_(scenario),
      members_(Validated(loop_.scenario(), std::move(members))),
      input_delays_(ValidatedDelays(loop_.scenario(), members_.size(), std::move(input_delays))),
      noise_seeds_(std::move(noise_seeds)) {
  if (!noise_seeds_.empty() && noise_seeds_.size() != members_.size())
    throw std::invalid_argument("a batched run needs one noise seed per plant sample (" +
                                std::to_string(members_.size()) + "), got " + std::to_string(noise_seeds_.size()));
}

Scenario BatchedClosedLoop::MemberScenario(int member) const {
  Scenario s = scenario();
  s.plant.B = members_.at(static_cast<std::size_t>(member));
  s.plant.input_delay = input_delays_.at(static_cast<std::size_t>(member));
  if (!noise_seeds_.empty()) s.noise.seed = noise_seeds_.at(static_cast<std::size_t>(member));
  return s;
}

BatchRunResult BatchedClosedLoop::Run(const ControllerConfig& config, const BatchRunOptions& options) const {
  return Run(std::vector<const ControllerConfig*>(members_.size(), &config), options);
}

BatchRunResult BatchedClosedLoop::Run(const std::vector<ControllerConfig>& one_per_member,
                                      const BatchRunOptions& options) const {
  if (one_per_member.size() != members_.size())
    throw std::invalid_argument("a batched run needs one controller per member (" + std::to_string(members_.size()) +
                                "), got " + std::to_string(one_per_member.size()));
  std::vector<const ControllerConfig*> configs;
  for (const ControllerConfig& c : one_per_member) configs.push_back(&c);
  return Run(configs, options);
}

BatchRunResult BatchedClosedLoop::Run(const std::vector<const ControllerConfig*>& configs,
                                      const BatchRunOptions& options) const {
  const double wall_start = NowMs();
  const Scenario& sc = scenario();
  const double Ts = sc.simulation.sample_time;
  const long n = sc.simulation.NumSamples();
  const int S = size();
  const auto Su = static_cast<std::size_t>(S);
  // One controller law per distinct config (members running the same config
  // share it: it is const, the state is the member's).
  std::vector<std::unique_ptr<Controller>> laws;
  std::vector<const Controller*> law_of(Su);
  for (std::size_t m = 0; m < Su; ++m) {
    if (m > 0 && configs[m] == configs[m - 1]) {
      law_of[m] = law_of[m - 1];
      continue;
    }
    laws.push_back(MakeController(*configs[m], Ts));  // throws for an invalid config
    law_of[m] = laws.back().get();
  }

  std::vector<Member> members;
  members.reserve(Su);
  for (int m = 0; m < S; ++m) {
    members.emplace_back(*law_of[static_cast<std::size_t>(m)], Ts, sc.initial_state);
    members.back().result.controller = configs[static_cast<std::size_t>(m)]->name;
    const double d = input_delays_[static_cast<std::size_t>(m)];
    if (d > 0) members.back().delay = std::make_unique<InputDelayLine>(d, Ts, n);
  }
  // The arrival instants t_k + f of the members' commands inside an
  // interval, as fractions f (s): the shared integrator stops at each of
  // them (the union over the running members).
  std::vector<double> splits;
  splits.reserve(Su + 1);
  BatchRunResult out;
  int running = S;
  int stopped_early = 0;  // members whose status is not kOk
  std::vector<Metrics> running_metrics(Su);  // for options.stop_after_sample
  std::unique_ptr<BatchedPlantIntegrator> integrator;

  // Ends member m's run (status, reason, the batch's counters and time so
  // far) and freezes its platform in the batch.
  auto stop = [&](int m, RunStatus status, std::string why) {
    Member& mb = members[static_cast<std::size_t>(m)];
    mb.running = false;
    mb.result.status = status;
    mb.result.message = std::move(why);
    if (integrator) {
      integrator->SetActive(m, false);
      mb.result.integrator = integrator->stats();
    }
    mb.result.wall_ms = NowMs() - wall_start;
    --running;
    if (status != RunStatus::kOk) ++stopped_early;
  };

  {
    std::vector<double> z0(kMember * Su);
    for (std::size_t m = 0; m < Su; ++m) {
      for (int i = 0; i < kMember; ++i) z0[kMember * m + i] = sc.initial_state[i];
    }
    try {
      integrator = std::make_unique<BatchedPlantIntegrator>(
          sc.plant, members_, sc.simulation.integrator, 0.0, z0.data());
    } catch (const std::exception& e) {
      for (int m = 0; m < S; ++m) {
        stop(m, RunStatus::kIntegratorFailure, std::string("integrator set-up: ") + e.what());
      }
    }
  }

  std::mt19937_64 rng(sc.noise.seed);  // the standalone runs' noise sequence
  std::normal_distribution<double> normal(0.0, 1.0);
  // Per-member noise seeds: each member its own generator (and its own
  // normal_distribution, which keeps the second value of each pair).
  std::vector<std::mt19937_64> member_rng;
  std::vector<std::normal_distribution<double>> member_normal;
  for (std::uint64_t seed : noise_seeds_) {
    member_rng.emplace_back(seed);
    member_normal.emplace_back(0.0, 1.0);
  }
  std::vector<const Disturbance*> disturbances;
  disturbances.reserve(sc.disturbances.size());
  std::vector<double> z_start(kMember * Su);  // states at t_k, for retries

  // Integrates every running member over [t0, t1) under the inputs set.
  // On a failure: which member failed the batch? Re-integrate the part for
  // each running member alone (the others inactive): a member whose own
  // integration fails stops as its standalone run would; the others keep
  // their solo result and the batch goes on. Costs S parts, once per
  // failure. False when no member is left running.
  auto AdvanceOrRetry = [&](double t0, double t1) -> bool {
    double* z = integrator->state();
    std::copy(z, z + kMember * Su, z_start.begin());
    std::string error;
    bool ok = false;
    try {
      ok = integrator->Advance(t0, t1, &error);
    } catch (const std::exception& ex) {
      error = std::string("exception during the run: ") + ex.what();
    }
    if (!ok) {
      if (running == 1) {
        for (int m = 0; m < S; ++m) {
          if (members[static_cast<std::size_t>(m)].running) stop(m, RunStatus::kIntegratorFailure, error);
        }
      } else {
        ++out.retries;
        std::vector<double> z_end(z_start);
        std::vector<std::pair<int, std::string>> failed;
        std::vector<int> alive;
        for (int m = 0; m < S; ++m) {
          if (members[static_cast<std::size_t>(m)].running) alive.push_back(m);
        }
        for (int m : alive) {
          for (int j : alive) integrator->SetActive(j, j == m);
          std::copy(z_start.begin(), z_start.end(), integrator->state());
          std::string solo_error;
          bool solo_ok = false;
          try {
            solo_ok = integrator->Advance(t0, t1, &solo_error);
          } catch (const std::exception& ex) {
            solo_error = std::string("exception during the run: ") + ex.what();
          }
          if (solo_ok) {
            const double* zs = integrator->state() + kMember * m;
            std::copy(zs, zs + kMember, z_end.begin() + kMember * m);
          } else {
            failed.emplace_back(m, solo_error);
          }
        }
        std::copy(z_end.begin(), z_end.end(), integrator->state());
        for (int j : alive) integrator->SetActive(j, true);
        for (auto& [m, why] : failed) stop(m, RunStatus::kIntegratorFailure, std::move(why));
      }
    }
    return running > 0;
  };

  for (long k = 0; running > 0; ++k) {
    // t_k = k Ts, never accumulated (as in the single run).
    const double t = static_cast<double>(k) * Ts;
    if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
      for (int m = 0; m < S; ++m) {
        if (members[static_cast<std::size_t>(m)].running) {
          stop(m, RunStatus::kCancelled, "cancelled at t = " + std::to_string(t) + " s");
        }
      }
      break;
    }
    const ReferenceSample ref = loop_.reference().At(t);
    // Noise on the measured position: every member's standalone run draws
    // the same three normals at sample k, so they are drawn once here.
    const TaskVector noise = noise_seeds_.empty() ? DrawNoise(sc.noise, rng, normal) : TaskVector::Zero();
    ActiveDisturbances(sc, t, &disturbances);

    double* z = integrator->state();
    for (int m = 0; m < S; ++m) {
      Member& mb = members[static_cast<std::size_t>(m)];
      if (!mb.running) continue;
      try {
        for (int i = 0; i < kMember; ++i) mb.q[i] = z[kMember * m + i];
        if (const std::optional<RunStop> halt = CheckState(mb.q)) {
          stop(m, halt->status, halt->why);
          continue;
        }
        const std::size_t mi = static_cast<std::size_t>(m);
        const TaskVector member_noise =
            noise_seeds_.empty() ? noise : DrawNoise(sc.noise, member_rng[mi], member_normal[mi]);
        const SampleOutcome sample = TakeSample(sc, *law_of[mi], mb.controller_state, mb.q, ref, member_noise,
                                                disturbances, &mb.metrics);
        if (sample.output.damped) ++mb.damped_samples;
        if (options.stop_after_sample) running_metrics[static_cast<std::size_t>(m)] = mb.metrics.metrics();
        ++mb.k;
        if (options.stop_member_after_sample && !mb.stopped) {
          // Where the standalone run checks RunOptions::stop_after_sample.
          if (std::string why = options.stop_member_after_sample(m, mb.metrics.metrics()); !why.empty()) {
            RunResult r = mb.result;
            r.status = RunStatus::kConstraint;
            r.message = why + " at t = " + std::to_string(t) + " s";
            if (integrator) r.integrator = integrator->stats();
            r.wall_ms = NowMs() - wall_start;
            r.metrics = mb.metrics.metrics();
            r.samples = mb.k;
            r.stop_time = static_cast<double>(mb.k - 1) * Ts;
            r.damped_samples = mb.damped_samples;
            mb.stopped = std::move(r);
          }
        }

        if (std::optional<RunStop> halt = CheckSample(sc, sample, t)) {
          stop(m, halt->status, std::move(halt->why));
          continue;
        }
        if (mb.k >= n) {
          stop(m, RunStatus::kOk, "");
          continue;
        }
        mb.U_applied = sample.U_applied;
        if (mb.delay) mb.delayed = DelayedInputsAfterPush(*mb.delay, sample.output.U, disturbances);
      } catch (const std::exception& ex) {
        stop(m, RunStatus::kIntegratorFailure, std::string("exception during the run: ") + ex.what());
      }
    }
    if (options.stop_after_sample) {
      std::string why = options.stop_after_sample(running_metrics, stopped_early);
      if (!why.empty()) {
        why += " at t = " + std::to_string(t) + " s";
        for (int m = 0; m < S; ++m) {
          if (members[static_cast<std::size_t>(m)].running) stop(m, RunStatus::kConstraint, why);
        }
      }
    }
    if (running == 0) break;

    // Zero-order hold on [t_k, t_{k+1}): all platforms by SUNDIALS at once,
    // in parts split at the members' arrival instants (one part without a
    // latency), each member under the input it holds on that part.
    const double t_next = static_cast<double>(k + 1) * Ts;
    splits.clear();
    for (const Member& mb : members) {
      if (mb.running && mb.delay && mb.delay->splits_interval()) splits.push_back(mb.delay->split().fraction);
    }
    std::sort(splits.begin(), splits.end());
    // Arrivals within 1e-9 Ts of each other are one instant.
    splits.erase(std::unique(splits.begin(), splits.end(),
                             [Ts](double a, double b) { return b - a <= 1e-9 * Ts; }),
                 splits.end());
    const std::size_t parts = splits.size() + 1;
    for (std::size_t part = 0; part < parts && running > 0; ++part) {
      const double a = part == 0 ? t : t + splits[part - 1];
      const double b = part + 1 == parts ? t_next : t + splits[part];
      // The held input of member mb on [a, b).
      auto held = [&](const Member& mb) -> const Input& {
        if (!mb.delay) return mb.U_applied;
        if (!mb.delay->splits_interval()) return mb.delayed.late;
        return a < t + mb.delay->split().fraction - 1e-9 * Ts ? mb.delayed.early : mb.delayed.late;
      };
      for (int m = 0; m < S; ++m) {
        const Member& mb = members[static_cast<std::size_t>(m)];
        if (!mb.running) continue;
        HoldPlatformVelocities(sc, held(mb), z + kMember * m);
        integrator->SetInput(m, held(mb));
      }
      if (!AdvanceOrRetry(a, b)) break;
      // The arm joints exactly.
      for (Member& mb : members) {
        if (mb.running) AdvanceArm(held(mb), b - a, &mb.q);
      }
    }
  }

  out.members.reserve(Su);
  for (Member& mb : members) {
    if (mb.stopped) {
      out.members.push_back(std::move(*mb.stopped));
      continue;
    }
    RunResult r = std::move(mb.result);
    r.metrics = mb.metrics.metrics();
    r.samples = mb.k;
    r.stop_time = mb.k > 0 ? static_cast<double>(mb.k - 1) * Ts : 0.0;
    r.damped_samples = mb.damped_samples;
    out.members.push_back(std::move(r));
  }
  if (integrator) out.integrator = integrator->stats();
  out.wall_ms = NowMs() - wall_start;
  return out;
}

}  // namespace cleggtune
