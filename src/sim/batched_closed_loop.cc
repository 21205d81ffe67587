#include "cleggtune/sim/batched_closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "cleggtune/common/clock.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/sim/input_delay.h"
#include "sim/member_run.h"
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

  // The members (sim/member_run.h: the standalone run's code), each with
  // its controller, input delay and noise seed.
  std::vector<MemberRun> members;
  members.reserve(Su);
  RunOptions member_options;  // no tail; a log only when asked
  member_options.record_log = options.record_log;
  for (std::size_t m = 0; m < Su; ++m) {
    members.emplace_back(*law_of[m], sc, input_delays_[m], noise_seeds_.empty() ? sc.noise.seed : noise_seeds_[m],
                         member_options);
    members.back().result.controller = configs[m]->name;
  }
  // Members stopped by stop_member_after_sample: their result as of then.
  // With shared steps (CVODE) they run on to the end, so that the batch's
  // steps, and hence the other members, do not depend on whether one was
  // stopped; with per-member steps (erk) they stop.
  std::vector<std::optional<RunResult>> stopped(Su);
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
    MemberRun& mb = members[static_cast<std::size_t>(m)];
    StopMember(&mb, status, std::move(why));
    if (integrator) {
      integrator->SetActive(m, false);
      mb.result.integrator = integrator->stats(m);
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

  std::vector<const Disturbance*> disturbances;
  disturbances.reserve(sc.disturbances.size());
  std::vector<double> z_start(kMember * Su);  // states at t_k, for retries

  // Integrates every running member over its span under the inputs set.
  // With per-member steps (`erk`) a failure is the failed members' own:
  // they stop with their own message, the others finished their spans.
  // With shared steps (CVODE), which member failed the batch? Re-integrate
  // the part for each running member alone (the others inactive): a member
  // whose own integration fails stops as its standalone run would; the
  // others keep their solo result and the batch goes on. Costs S parts, once
  // per failure. False when no member is left running.
  const std::function<bool()> AdvanceOrRetry = [&]() -> bool {
    double* z = integrator->state();
    std::copy(z, z + kMember * Su, z_start.begin());
    std::string error;
    bool ok = false;
    bool threw = false;
    try {
      ok = integrator->AdvanceSpans(&error);
    } catch (const std::exception& ex) {
      error = std::string("exception during the run: ") + ex.what();
      threw = true;
    }
    if (!ok && integrator->per_member_steps() && !threw) {
      for (int m = 0; m < S; ++m) {
        if (members[static_cast<std::size_t>(m)].running && integrator->failed(m)) {
          stop(m, RunStatus::kIntegratorFailure, integrator->failure(m));
        }
      }
      return running > 0;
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
            solo_ok = integrator->AdvanceSpans(&solo_error);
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
    ActiveDisturbances(sc, t, &disturbances);
    for (int m = 0; m < S; ++m) {
      MemberRun& mb = members[static_cast<std::size_t>(m)];
      if (!mb.running) continue;
      try {
        std::optional<RunStop> halt = TakeMemberSample(sc, t, ref, disturbances, nullptr, &mb);
        if (options.stop_after_sample) running_metrics[static_cast<std::size_t>(m)] = mb.metrics.metrics();
        const auto mi = static_cast<std::size_t>(m);
        bool stopped_here = false;
        if (options.stop_member_after_sample && !stopped[mi]) {
          // Where the standalone run checks RunOptions::stop_after_sample
          // (before the divergence check of the same sample).
          if (std::string why = options.stop_member_after_sample(m, mb.metrics.metrics()); !why.empty()) {
            RunResult r = MemberResult(mb, Ts);
            r.status = RunStatus::kConstraint;
            r.message = why + " at t = " + std::to_string(t) + " s";
            if (integrator) r.integrator = integrator->stats(m);
            r.wall_ms = NowMs() - wall_start;
            stopped[mi] = std::move(r);
            // With per-member steps (erk) nobody depends on its plant: it
            // stops here for real (unless the batch-wide hook counts it).
            if (integrator && integrator->per_member_steps() && !options.stop_after_sample) {
              stop(m, RunStatus::kConstraint, stopped[mi]->message);
              stopped_here = true;
            }
          }
        }
        if (halt && !stopped_here) stop(m, halt->status, std::move(halt->why));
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
    HoldInterval(sc, t, static_cast<double>(k + 1) * Ts, members, *integrator, AdvanceOrRetry, &splits);
  }

  out.members.reserve(Su);
  for (std::size_t m = 0; m < Su; ++m)
    out.members.push_back(stopped[m] ? std::move(*stopped[m]) : MemberResult(members[m], Ts));
  if (integrator) out.integrator = integrator->stats();
  out.wall_ms = NowMs() - wall_start;
  return out;
}

}  // namespace cleggtune
