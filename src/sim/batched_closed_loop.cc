#include "cleggtune/sim/batched_closed_loop.h"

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
  Input U_applied = Input::Zero();
  long k = 0;  // samples taken
  bool running = true;
  RunResult result;
};

}  // namespace

BatchedClosedLoop::BatchedClosedLoop(const Scenario& scenario, std::vector<PlatformB> members,
                                     std::vector<std::uint64_t> noise_seeds)
    : loop_(scenario), members_(Validated(loop_.scenario(), std::move(members))), noise_seeds_(std::move(noise_seeds)) {
  if (!noise_seeds_.empty() && noise_seeds_.size() != members_.size())
    throw std::invalid_argument("a batched run needs one noise seed per plant sample (" +
                                std::to_string(members_.size()) + "), got " + std::to_string(noise_seeds_.size()));
}

Scenario BatchedClosedLoop::MemberScenario(int member) const {
  Scenario s = scenario();
  s.plant.B = members_.at(static_cast<std::size_t>(member));
  if (!noise_seeds_.empty()) s.noise.seed = noise_seeds_.at(static_cast<std::size_t>(member));
  return s;
}

BatchRunResult BatchedClosedLoop::Run(const ControllerConfig& config, const BatchRunOptions& options) const {
  const double wall_start = NowMs();
  const Scenario& sc = scenario();
  const double Ts = sc.simulation.sample_time;
  const long n = sc.simulation.NumSamples();
  const std::unique_ptr<Controller> law = MakeController(config, Ts);  // throws for an invalid config
  const Controller& controller = *law;
  const int S = size();
  const auto Su = static_cast<std::size_t>(S);

  std::vector<Member> members;
  members.reserve(Su);
  for (int m = 0; m < S; ++m) {
    members.emplace_back(controller, Ts, sc.initial_state);
    members.back().result.controller = config.name;
  }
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
        const SampleOutcome sample =
            TakeSample(sc, controller, mb.controller_state, mb.q, ref, member_noise, disturbances, &mb.metrics);
        if (sample.output.damped) ++mb.damped_samples;
        if (options.stop_after_sample) running_metrics[static_cast<std::size_t>(m)] = mb.metrics.metrics();
        ++mb.k;

        if (std::optional<RunStop> halt = CheckSample(sc, sample, t)) {
          stop(m, halt->status, std::move(halt->why));
          continue;
        }
        if (mb.k >= n) {
          stop(m, RunStatus::kOk, "");
          continue;
        }
        HoldPlatformVelocities(sc, sample.U_applied, z + kMember * m);
        integrator->SetInput(m, sample.U_applied);
        mb.U_applied = sample.U_applied;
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

    // Zero-order hold on [t_k, t_{k+1}): all platforms by SUNDIALS at once.
    const double t_next = static_cast<double>(k + 1) * Ts;
    std::copy(z, z + kMember * Su, z_start.begin());
    std::string error;
    bool ok = false;
    try {
      ok = integrator->Advance(t, t_next, &error);
    } catch (const std::exception& ex) {
      error = std::string("exception during the run: ") + ex.what();
    }
    if (!ok) {
      if (running == 1) {
        for (int m = 0; m < S; ++m) {
          if (members[static_cast<std::size_t>(m)].running) stop(m, RunStatus::kIntegratorFailure, error);
        }
      } else {
        // Which member failed the batch? Re-integrate this interval for each
        // running member alone (the others inactive): a member whose own
        // integration fails stops as its standalone run would; the others
        // keep their solo result and the batch goes on. Costs S intervals,
        // once per failure.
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
            solo_ok = integrator->Advance(t, t_next, &solo_error);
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
        if (running == 0) break;
      }
    }
    // The arm joints exactly.
    for (Member& mb : members) {
      if (mb.running) AdvanceArm(mb.U_applied, t_next - t, &mb.q);
    }
  }

  out.members.reserve(Su);
  for (Member& mb : members) {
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
