// Batched lockstep runs against standalone ClosedLoop::Run calls.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "sim/check_gains.h"

namespace cleggtune {
namespace {

using testing_util::CheckGains;

constexpr double kRtol = 1e-9;

Scenario TightScenario(IntegratorMethod method) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = kRtol;
  sc.simulation.integrator.atol = kRtol * 1e-2;
  return sc;
}

PlatformB Scaled(const PlatformB& B, double b1, double b2, double b4, double b6) {
  PlatformB out = B;
  out[0] *= b1;
  out[1] *= b2;
  out[3] *= b4;
  out[5] *= b6;
  return out;
}

// Plant samples that all settle under the check gains: the nominal B and
// +-20-30 % on the inertia and damping terms.
std::vector<PlatformB> SettlingSamples(const Scenario& sc) {
  const PlatformB& B = sc.plant.B;
  return {B, Scaled(B, 1.3, 0.8, 1.2, 0.9), Scaled(B, 0.8, 1.1, 0.9, 1.1),
          Scaled(B, 1.1, 1.25, 0.75, 1.2)};
}

// How far a member may be from its standalone run. Both runs keep every
// step's local error within rtol |y| + atol (per member: the batch's norm is
// the largest member norm, so batching never loosens that test), but with
// different step sequences, so they differ by their global errors. The loop
// forgets an error within ~1 / (lambda1 Ts) = 10 samples, so the state error
// stays below ~10 n rtol |y|, n the steps per sample (ERK 1, CVODE Adams ~11
// and BDF ~20 at rtol 1e-9: each restart begins at order 1) and |y| <= ~1 m.
// The metrics integrate it over 40 s, IAE for instance by 40 s x 3 axes /
// IAE (0.17 m s) ~ 700 relative. Hence 1e4 n rtol, relative, for every
// metric (measured: 1e-11 for ERK, 1.5e-7 for Adams, 6.4e-6 for BDF, whose
// standalone runs are themselves 1.6e-6 from a converged run). A wrong B,
// noise sequence or sample instant moves the metrics by 1e-3 or more.
double MetricsRelTol(const RunResult& standalone) {
  const double steps_per_sample =
      static_cast<double>(standalone.integrator.steps) /
      static_cast<double>(std::max(1L, standalone.samples));
  return 1e4 * std::max(1.0, steps_per_sample) * kRtol;
}

void ExpectNear(double batch, double standalone, double rel, const std::string& what) {
  EXPECT_NEAR(batch, standalone, rel * std::abs(standalone)) << what;
}

void ExpectMatchesStandalone(const RunResult& batch, const RunResult& standalone,
                             const std::string& what) {
  EXPECT_EQ(batch.status, standalone.status) << what << ": " << batch.message;
  EXPECT_EQ(batch.samples, standalone.samples) << what;
  EXPECT_EQ(batch.stop_time, standalone.stop_time) << what;
  EXPECT_EQ(batch.metrics.samples, standalone.metrics.samples) << what;
  EXPECT_EQ(batch.controller, standalone.controller) << what;
  const double rel = MetricsRelTol(standalone);
  ExpectNear(batch.metrics[Metric::kIAE], standalone.metrics[Metric::kIAE], rel, what + " IAE");
  ExpectNear(batch.metrics[Metric::kISE], standalone.metrics[Metric::kISE], rel, what + " ISE");
  ExpectNear(batch.metrics[Metric::kTVu], standalone.metrics[Metric::kTVu], rel, what + " TVu");
  ExpectNear(batch.metrics[Metric::kTVuD], standalone.metrics[Metric::kTVuD], rel, what + " TVu_D");
  ExpectNear(batch.metrics[Metric::kMaxError], standalone.metrics[Metric::kMaxError], rel, what + " max_error");
  // The loop settles under the check gains, so no reset decision sits on a
  // round-off knife edge.
  EXPECT_EQ(batch.metrics.resets(), standalone.metrics.resets()) << what;
  EXPECT_EQ(batch.damped_samples, standalone.damped_samples) << what;
}

void ExpectBitIdentical(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.metrics[Metric::kIAE], b.metrics[Metric::kIAE]);
  EXPECT_EQ(a.metrics[Metric::kISE], b.metrics[Metric::kISE]);
  EXPECT_EQ(a.metrics[Metric::kTVu], b.metrics[Metric::kTVu]);
  EXPECT_EQ(a.metrics[Metric::kTVuD], b.metrics[Metric::kTVuD]);
  EXPECT_EQ(a.metrics[Metric::kMaxError], b.metrics[Metric::kMaxError]);
  EXPECT_EQ(a.metrics.resets(), b.metrics.resets());
}

class BatchedByMethod : public ::testing::TestWithParam<IntegratorMethod> {};

// A standalone run is a batch of one (sim/member_run.h): the same code, so
// one member is the standalone run bit for bit, integrator counters included.
TEST_P(BatchedByMethod, OneMemberIsTheStandaloneRunBitForBit) {
  const Scenario sc = TightScenario(GetParam());
  const ControllerConfig c = CheckGains("smc_clegg");
  const RunResult standalone = ClosedLoop(sc).Run(c);
  const BatchRunResult batch = BatchedClosedLoop(sc, {sc.plant.B}).Run(c);
  ASSERT_EQ(batch.members.size(), 1u);
  ASSERT_EQ(standalone.status, RunStatus::kOk);
  ExpectBitIdentical(batch.members[0], standalone);
  EXPECT_EQ(batch.members[0].stop_time, standalone.stop_time);
  EXPECT_EQ(batch.members[0].metrics[Metric::kITAE], standalone.metrics[Metric::kITAE]);
  EXPECT_EQ(batch.integrator.steps, batch.members[0].integrator.steps);
  EXPECT_EQ(batch.integrator.steps, standalone.integrator.steps);
  EXPECT_EQ(batch.integrator.rhs_evals, standalone.integrator.rhs_evals);
  EXPECT_EQ(batch.integrator.error_test_failures, standalone.integrator.error_test_failures);
  EXPECT_EQ(batch.retries, 0);
}

// With S > 1 the members share the batch's steps (the largest member error
// decides), which their standalone runs (batches of one) do not: two
// different integrations of each member, equal within the tolerance.
TEST_P(BatchedByMethod, MembersMatchTheirStandaloneRunsWithinTheTolerance) {
  const Scenario sc = TightScenario(GetParam());
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  for (const std::string type : {"smc", "smc_clegg"}) {
    const ControllerConfig c = CheckGains(type);
    const BatchRunResult r = batch.Run(c);
    ASSERT_EQ(r.members.size(), 4u);
    for (int m = 0; m < batch.size(); ++m) {
      const RunResult standalone = ClosedLoop(batch.MemberScenario(m)).Run(c);
      ASSERT_EQ(standalone.status, RunStatus::kOk) << standalone.message;
      ExpectMatchesStandalone(r.members[static_cast<std::size_t>(m)], standalone,
                              c.name + " member " + std::to_string(m));
    }
    // The members really differ (B matters on the dynamic platform).
    EXPECT_GT(std::abs(r.members[1].metrics[Metric::kIAE] / r.members[0].metrics[Metric::kIAE] - 1), 1e-2);
    EXPECT_EQ(r.retries, 0);
  }
}

// Two members that diverge in different ways among two that settle:
// B4 = -5 makes the platform's speed unstable (||e|| > 2 m at t = 0.40 s);
// B6 = -3 makes its turning rate unstable, and the integrator gives up
// (max_steps per interval) near t = 11 s. Each must stop exactly where its
// standalone run stops, and the settling members must be what they are in a
// batch without the diverging ones.
TEST_P(BatchedByMethod, DivergingMembersAreFrozenAndTheOthersUnchanged) {
  Scenario sc = TightScenario(GetParam());
  sc.simulation.integrator.max_steps = 500;  // the B6 = -3 member fails sooner
  const PlatformB& B = sc.plant.B;
  PlatformB speed_unstable = B, turn_unstable = B;
  speed_unstable[3] = -5.0;
  turn_unstable[5] = -3.0;
  const std::vector<PlatformB> settling = {B, Scaled(B, 1.3, 0.8, 1.2, 0.9)};
  const BatchedClosedLoop mixed(sc, {settling[0], speed_unstable, settling[1], turn_unstable});
  const BatchedClosedLoop clean(sc, settling);
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchRunResult with = mixed.Run(c);
  const BatchRunResult without = clean.Run(c);

  for (int m : {1, 3}) {
    const RunResult standalone = ClosedLoop(mixed.MemberScenario(m)).Run(c);
    const RunResult& member = with.members[static_cast<std::size_t>(m)];
    // Member 1 leaves the divergence bound; member 3's integrator fails.
    const RunStatus ending = m == 1 ? RunStatus::kDiverged : RunStatus::kIntegratorFailure;
    ASSERT_EQ(standalone.status, ending);
    EXPECT_EQ(member.status, ending);
    EXPECT_EQ(member.samples, standalone.samples) << member.message;
    EXPECT_EQ(member.stop_time, standalone.stop_time);
    const double rel = MetricsRelTol(standalone);
    ExpectNear(member.metrics[Metric::kIAE], standalone.metrics[Metric::kIAE], rel, "IAE of diverged member");
    ExpectNear(member.metrics[Metric::kTVu], standalone.metrics[Metric::kTVu], rel, "TVu of diverged member");
    EXPECT_EQ(member.metrics.resets(), standalone.metrics.resets());
    const char* reason = m == 1 ? "exceeds divergence_error" : "mxstep";
    EXPECT_NE(standalone.message.find(reason), std::string::npos) << standalone.message;
    EXPECT_NE(member.message.find(reason), std::string::npos) << member.message;
  }
  EXPECT_EQ(with.members[1].samples, 41);  // t = 0.40 s
  EXPECT_GT(with.members[3].samples, 1000);
  // With shared steps (CVODE) the integrator failure of member 3 was found
  // by one member-by-member retry; `erk` steps each member on its own, so
  // the failure is member 3's from the start and needs no retry.
  EXPECT_EQ(with.retries, GetParam() == IntegratorMethod::kErk ? 0 : 1);

  for (int i = 0; i < 2; ++i) {
    const RunResult& a = with.members[static_cast<std::size_t>(2 * i)];
    const RunResult& b = without.members[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.status, RunStatus::kOk) << a.message;
    ExpectMatchesStandalone(a, b, "settling member " + std::to_string(i));
    ExpectMatchesStandalone(a, ClosedLoop(mixed.MemberScenario(2 * i)).Run(c),
                            "settling member " + std::to_string(i) + " standalone");
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, BatchedByMethod,
                         ::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                           IntegratorMethod::kErk),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// A frozen member has a zero derivative and so a zero error estimate: once
// the unstable member stops (t = 0.40 s) the batch takes the steps the
// settling members need, not more. Unfrozen, the member's speed would grow as
// exp(5 t / B1) and its steps would shrink everyone's.
TEST(BatchedClosedLoop, AFrozenMemberDoesNotShrinkTheOthersSteps) {
  const Scenario sc = TightScenario(IntegratorMethod::kErk);
  PlatformB unstable = sc.plant.B;
  unstable[3] = -5.0;
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchRunResult with = BatchedClosedLoop(sc, {sc.plant.B, unstable}).Run(c);
  const BatchRunResult without = BatchedClosedLoop(sc, {sc.plant.B}).Run(c);
  const RunResult alone = ClosedLoop(BatchedClosedLoop(sc, {unstable}).MemberScenario(0)).Run(c);
  ASSERT_EQ(with.members[1].status, RunStatus::kDiverged);
  // Extra steps at most those the unstable member needed before it stopped.
  EXPECT_LE(with.integrator.steps, without.integrator.steps + alone.integrator.steps);
  EXPECT_GE(with.integrator.steps, without.integrator.steps);
}

TEST(BatchedClosedLoop, CompensatedPlatformMembersMatchTheirStandaloneRuns) {
  Scenario sc = TightScenario(IntegratorMethod::kErk);
  sc.plant.platform = PlatformMode::kCompensated;
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchRunResult r = batch.Run(c);
  for (int m = 0; m < batch.size(); ++m) {
    const RunResult standalone = ClosedLoop(batch.MemberScenario(m)).Run(c);
    ASSERT_EQ(standalone.status, RunStatus::kOk) << standalone.message;
    ExpectMatchesStandalone(r.members[static_cast<std::size_t>(m)], standalone,
                            "member " + std::to_string(m));
  }
}

// On the kinematic platform B does not enter at all: every member computes
// the same numbers, bit for bit, and they are the standalone run's.
TEST(BatchedClosedLoop, KinematicPlatformMembersAreAllTheStandaloneRun) {
  Scenario sc = TightScenario(IntegratorMethod::kErk);
  sc.plant.platform = PlatformMode::kKinematic;
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchRunResult r = BatchedClosedLoop(sc, SettlingSamples(sc)).Run(c);
  const RunResult standalone = ClosedLoop(sc).Run(c);
  ASSERT_EQ(standalone.status, RunStatus::kOk);
  for (const RunResult& m : r.members) {
    ExpectBitIdentical(m, r.members[0]);
    ExpectMatchesStandalone(m, standalone, "kinematic");
  }
}

// Noise, saturation and two overlapping disturbances, as the standalone run
// applies them: each member sees the seeded noise sequence its own run sees.
TEST(BatchedClosedLoop, NoiseLimitsAndDisturbancesAreTheStandaloneOnes) {
  Scenario sc = TightScenario(IntegratorMethod::kErk);
  sc.simulation.duration = 20;
  sc.noise.position_std = 1e-3;
  sc.noise.seed = 7;
  sc.limits = (Input() << 0.3, 0.6, 1.0, 1.0, 1.0).finished();
  Disturbance d;
  d.start = 5.0;
  d.end = 5.3;
  d.input = (Input() << -0.2, 0.1, 0.0, 0.2, 0.0).finished();
  sc.disturbances.push_back(d);
  d.start = 5.2;
  sc.disturbances.push_back(d);
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  const ControllerConfig c = CheckGains("smc");
  const BatchRunResult r = batch.Run(c);
  for (int m = 0; m < batch.size(); ++m) {
    const RunResult standalone = ClosedLoop(batch.MemberScenario(m)).Run(c);
    ASSERT_EQ(standalone.status, RunStatus::kOk) << standalone.message;
    ExpectMatchesStandalone(r.members[static_cast<std::size_t>(m)], standalone,
                            "member " + std::to_string(m));
  }
  // The noise is there: without it the metrics differ far beyond the tolerance.
  Scenario quiet = sc;
  quiet.noise.position_std = 0.0;
  const RunResult noiseless = ClosedLoop(quiet).Run(c);
  EXPECT_GT(std::abs(noiseless.metrics[Metric::kTVu] / r.members[0].metrics[Metric::kTVu] - 1), 1e-2);
}

TEST(BatchedClosedLoop, ConcurrentRunsOfOneBatchAgree) {
  Scenario sc;
  sc.simulation.duration = 10;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  sc.noise.position_std = 1e-3;
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchRunResult serial = batch.Run(c);
  std::vector<BatchRunResult> parallel(2);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < parallel.size(); ++i) {
    threads.emplace_back([&, i] { parallel[i] = batch.Run(c); });
  }
  for (auto& t : threads) t.join();
  for (const BatchRunResult& p : parallel) {
    ASSERT_EQ(p.members.size(), serial.members.size());
    for (std::size_t m = 0; m < p.members.size(); ++m) {
      ExpectBitIdentical(p.members[m], serial.members[m]);
    }
  }
}

TEST(BatchedClosedLoop, CancellationStopsEveryRunningMember) {
  Scenario sc;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  RequestCancellation();
  const BatchRunResult r = batch.Run(CheckGains("smc"));
  ResetCancellation();
  for (const RunResult& m : r.members) {
    EXPECT_EQ(m.status, RunStatus::kCancelled);
    EXPECT_EQ(m.samples, 0);
    EXPECT_STREQ(ToString(m.status), "cancelled");
  }
  // ... and the flag is read at every sample: cleared, the run completes.
  EXPECT_EQ(batch.Run(CheckGains("smc")).members[0].status, RunStatus::kOk);
}

TEST(BatchedClosedLoop, CancellationDuringARunStopsAtTheNextSample) {
  Scenario sc;
  sc.simulation.duration = 4000;  // long enough to be cancelled while running
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  const BatchedClosedLoop batch(sc, SettlingSamples(sc));
  // The flag is raised from inside the run, after sample 100, as a signal
  // handler would raise it: the members must stop at the next sample.
  BatchRunOptions options;
  long instants = 0;
  options.stop_after_sample = [&](const std::vector<Metrics>&, int) {
    if (++instants == 100) RequestCancellation();
    return std::string();
  };
  const BatchRunResult r = batch.Run(CheckGains("smc"), options);
  ResetCancellation();
  const long n = sc.simulation.NumSamples();
  for (const RunResult& m : r.members) {
    EXPECT_EQ(m.status, RunStatus::kCancelled) << m.message;
    EXPECT_EQ(m.samples, 100) << "stopped at the first sample after the flag was raised";
    EXPECT_LT(m.samples, n);
    EXPECT_EQ(m.samples, r.members[0].samples);  // lockstep: all at the same sample
    EXPECT_EQ(m.metrics.samples, m.samples);
  }
}

TEST(BatchedClosedLoop, InvalidInputIsRejectedBeforeTheRun) {
  const Scenario sc;
  EXPECT_THROW(BatchedClosedLoop(sc, {}), std::invalid_argument);
  PlatformB bad = sc.plant.B;
  bad[1] = 0.0;
  try {
    BatchedClosedLoop(sc, {sc.plant.B, bad});
    ADD_FAILURE() << "B2 = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant sample 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("B2"), std::string::npos) << e.what();
  }
  const BatchedClosedLoop batch(sc, {sc.plant.B});
  ControllerConfig c;
  c.delta = 0;
  EXPECT_THROW(batch.Run(c), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
