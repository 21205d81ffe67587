// plant.input_delay in the sampled loop (sim/input_delay.h): the delay line
// by hand, the delayed integrator in closed form on the kinematic platform
// and the arm joints, the first samples by hand, d = 0 bit for bit as
// before, and the batched loop (members with different delays) against
// standalone runs.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/input_delay.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ShortController;
using testing_util::ShortScenario;

constexpr double kTs = 0.01;  // the scenario's default sample time

Input Constant(double v) { return Input::Constant(v); }

TEST(SplitDelay, WholeSamplesAndFractionWithinTheTolerance) {
  EXPECT_EQ(SplitDelay(0.0, kTs).whole_samples, 0);
  EXPECT_EQ(SplitDelay(0.0, kTs).fraction, 0.0);
  const DelaySplit half = SplitDelay(0.5 * kTs, kTs);
  EXPECT_EQ(half.whole_samples, 0);
  EXPECT_NEAR(half.fraction, 0.005, 1e-15);
  const DelaySplit one_and_half = SplitDelay(1.5 * kTs, kTs);
  EXPECT_EQ(one_and_half.whole_samples, 1);
  EXPECT_NEAR(one_and_half.fraction, 0.005, 1e-15);
  // 0.03 / 0.01 = 2.9999999999999996 in doubles: three whole samples, no
  // 1e-18 s first part.
  EXPECT_EQ(SplitDelay(0.03, kTs).whole_samples, 3);
  EXPECT_EQ(SplitDelay(0.03, kTs).fraction, 0.0);
  EXPECT_EQ(SplitDelay(3 * kTs * (1 - 1e-12), kTs).whole_samples, 3);
  EXPECT_EQ(SplitDelay(3 * kTs * (1 - 1e-12), kTs).fraction, 0.0);
  EXPECT_EQ(SplitDelay(1e-13, kTs).whole_samples, 0);
  EXPECT_EQ(SplitDelay(1e-13, kTs).fraction, 0.0);
}

// d = 1.5 Ts: after U_k is pushed, [t_k, t_k + Ts/2) holds U_{k-2} and
// [t_k + Ts/2, t_{k+1}) holds U_{k-1}; zeros before the first arrival.
TEST(InputDelayLine, HoldsTheCommandsInFlightComputedByHand) {
  InputDelayLine line(1.5 * kTs, kTs, 100);
  EXPECT_TRUE(line.splits_interval());
  EXPECT_EQ(line.held_samples(), 1);
  const double early[] = {0, 0, 1, 2};
  const double late[] = {0, 1, 2, 3};
  for (int k = 0; k < 4; ++k) {
    line.Push(Constant(k + 1));  // U_k = k + 1
    EXPECT_EQ(line.Early(), Constant(early[k])) << "k = " << k;
    EXPECT_EQ(line.Late(), Constant(late[k])) << "k = " << k;
  }
  // d = 0.5 Ts: U_k itself from t_k + Ts/2.
  InputDelayLine half(0.5 * kTs, kTs, 100);
  half.Push(Constant(7));
  EXPECT_EQ(half.Early(), Constant(0));
  EXPECT_EQ(half.Late(), Constant(7));
  half.Push(Constant(8));
  EXPECT_EQ(half.Early(), Constant(7));
  EXPECT_EQ(half.Late(), Constant(8));
  // Two whole samples: no split, U_{k-2} over the interval.
  InputDelayLine two(2 * kTs, kTs, 100);
  EXPECT_FALSE(two.splits_interval());
  for (int k = 0; k < 5; ++k) {
    two.Push(Constant(k + 1));
    EXPECT_EQ(two.Late(), Constant(k >= 2 ? k - 1 : 0)) << "k = " << k;
  }
}

TEST(InputDelayLine, ADelayBeyondTheRunHoldsNoMoreThanTheRun) {
  InputDelayLine line(1e6, kTs, 10);  // 1e8 samples asked, 10 in the run
  EXPECT_EQ(line.held_samples(), 10);
  for (int k = 0; k < 10; ++k) {
    line.Push(Constant(1));
    EXPECT_EQ(line.Late(), Constant(0));
    EXPECT_EQ(line.Early(), Constant(0));
  }
}

Scenario KinematicScenario(double delay, double duration = 1.2) {
  Scenario sc = ShortScenario(PlatformMode::kKinematic, duration);
  sc.simulation.integrator = {IntegratorMethod::kErk, 1e-12, 1e-14, 100000};
  sc.disturbances = {Disturbance{0.3, 0.4, Disturbance{}.input}};
  sc.plant.input_delay = delay;
  return sc;
}

// The disturbances of the scenario acting at t_k (ActiveDisturbances' rule).
Input DisturbanceAt(const Scenario& sc, double t) {
  Input d = Input::Zero();
  const double tol = 1e-9 * sc.simulation.sample_time;
  for (const Disturbance& w : sc.disturbances) {
    if (t >= w.start - tol && t < w.end - tol) d += w.input;
  }
  return d;
}

// The kinematic platform under a held [u, omega] for tau seconds, exactly:
// psi = psi0 + omega tau, x' = u cos psi - a omega sin psi,
// y' = u sin psi + a omega cos psi.
void ExactPart(const ManipulatorParameters& p, const Input& U, double tau, State* q) {
  const double u = U[0], w = U[1], psi0 = (*q)[kPsi], psi1 = psi0 + w * tau;
  double sin_over_w, cos_over_w;  // (sin psi1 - sin psi0) / w, (cos psi1 - cos psi0) / w
  if (std::abs(w * tau) > 1e-4) {
    sin_over_w = (std::sin(psi1) - std::sin(psi0)) / w;
    cos_over_w = (std::cos(psi1) - std::cos(psi0)) / w;
  } else {  // the series in w to w^2
    sin_over_w = tau * std::cos(psi0) - 0.5 * w * tau * tau * std::sin(psi0) -
                 w * w * tau * tau * tau * std::cos(psi0) / 6;
    cos_over_w = -tau * std::sin(psi0) - 0.5 * w * tau * tau * std::cos(psi0) +
                 w * w * tau * tau * tau * std::sin(psi0) / 6;
  }
  (*q)[kX] += u * sin_over_w + p.a * (std::cos(psi1) - std::cos(psi0));
  (*q)[kY] += -u * cos_over_w + p.a * (std::sin(psi1) - std::sin(psi0));
  (*q)[kPsi] = psi1;
  (*q)[kU] = u;
  (*q)[kOmega] = w;
  for (int i = 0; i < 3; ++i) (*q)[kTheta1 + i] += U[2 + i] * tau;
}

class DelayedIntegrator : public ::testing::TestWithParam<double> {};

// (a), (c): the kinematic platform and the arm joints are integrators of the
// held input, so each interval has a closed form given the logged commands:
// U_{k-m-1} + w(t_k) over [t_k, t_k + f), U_{k-m} + w(t_k) over the rest
// (w: the disturbance, not delayed), zeros before the first arrival. The
// fractions f = 0.25, 0.5, 0.8 Ts put the arrival at different places in
// the sample; the state matches to the solver's tolerance at every t_k.
TEST_P(DelayedIntegrator, EveryIntervalMatchesTheClosedForm) {
  const double d = GetParam() * kTs;
  const Scenario sc = KinematicScenario(d);
  RunOptions options;
  options.record_log = true;
  const RunResult r = ClosedLoop(sc).Run(ShortController("smc_clegg"), options);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const RunLog& log = *r.log;
  const DelaySplit split = SplitDelay(d, kTs);
  const long m = split.whole_samples;
  const double f = split.fraction;
  auto command = [&](long j) -> Input { return j < 0 ? Input::Zero() : log.U[static_cast<std::size_t>(j)]; };
  double worst_platform = 0, worst_arm = 0;
  for (std::size_t k = 0; k + 1 < log.q.size(); ++k) {
    const long kk = static_cast<long>(k);
    const Input w = DisturbanceAt(sc, log.t[k]);
    State expected = log.q[k];
    if (f > 0) ExactPart(sc.plant, command(kk - m - 1) + w, f, &expected);
    ExactPart(sc.plant, command(kk - m) + w, kTs - f, &expected);
    const State& actual = log.q[k + 1];
    worst_platform = std::max(worst_platform, (actual.head<5>() - expected.head<5>()).cwiseAbs().maxCoeff());
    worst_arm = std::max(worst_arm, (actual.tail<3>() - expected.tail<3>()).cwiseAbs().maxCoeff());
    // The log's applied input is the one in effect at t_k.
    const Input in_effect = (f > 0 ? command(kk - m - 1) : command(kk - m)) + w;
    ASSERT_TRUE(log.U_applied[k].isApprox(in_effect, 1e-15) || (log.U_applied[k] - in_effect).norm() < 1e-15)
        << "k = " << k;
  }
  // ERK at rtol 1e-12 on an interval of constant inputs; the arm is exact.
  EXPECT_LT(worst_platform, 1e-10);
  EXPECT_LT(worst_arm, 1e-13);
  // Nothing has arrived before t = d: the state stays at q0.
  for (std::size_t k = 0; k < log.q.size() && static_cast<double>(k) * kTs <= d + 1e-12; ++k) {
    EXPECT_EQ(log.q[k], sc.initial_state) << "k = " << k;
  }
  // The commands do move the plant once they arrive.
  EXPECT_GT((log.q.back() - sc.initial_state).norm(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Fractions, DelayedIntegrator, ::testing::Values(0.25, 0.5, 0.8, 1.5, 2.0, 2.5, 3.8));

// (b) d = 1.5 Ts, the first samples by hand: nothing moves on [0, 1.5 Ts);
// U_0 acts on [1.5 Ts, 2 Ts), then U_0 on [2 Ts, 2.5 Ts) and U_1 on
// [2.5 Ts, 3 Ts): theta(t_2) = theta0 + Ts/2 U_0, theta(t_3) = theta(t_2) +
// Ts/2 (U_0 + U_1).
TEST(InputDelay, TheFirstSamplesComputedByHand) {
  const Scenario sc = KinematicScenario(1.5 * kTs, 0.05);
  RunOptions options;
  options.record_log = true;
  const RunResult r = ClosedLoop(sc).Run(ShortController("smc"), options);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const RunLog& log = *r.log;
  ASSERT_GE(log.q.size(), 4u);
  const State& q0 = sc.initial_state;
  EXPECT_EQ(log.q[1], q0);
  EXPECT_EQ(log.U_applied[0], Input::Zero());
  EXPECT_EQ(log.U_applied[1], Input::Zero());
  EXPECT_EQ(log.U_applied[2], log.U[0]);
  EXPECT_EQ(log.U_applied[3], log.U[1]);
  ASSERT_GT(log.U[0].norm(), 0.0);
  for (int i = 0; i < 3; ++i) {
    const double th2 = q0[kTheta1 + i] + 0.5 * kTs * log.U[0][2 + i];
    const double th3 = th2 + 0.5 * kTs * log.U[0][2 + i] + 0.5 * kTs * log.U[1][2 + i];
    EXPECT_DOUBLE_EQ(log.q[2][kTheta1 + i], th2) << i;
    EXPECT_DOUBLE_EQ(log.q[3][kTheta1 + i], th3) << i;
  }
  // The platform: U_0 = [u, omega] for Ts/2 from rest, so psi(t_2) =
  // psi0 + omega_0 Ts/2 and the held velocities are U_0's.
  EXPECT_NEAR(log.q[2][kPsi], q0[kPsi] + 0.5 * kTs * log.U[0][1], 1e-14);
  EXPECT_EQ(log.q[2][kU], log.U[0][0]);
  EXPECT_EQ(log.q[2][kOmega], log.U[0][1]);
}

// A disturbance acts at its own time: with d = 2.5 Ts the plant receives,
// at the window's first sample, the command of three samples before plus
// the disturbance of now.
TEST(InputDelay, DisturbancesAreNotDelayed) {
  const Scenario sc = KinematicScenario(2.5 * kTs, 0.5);
  RunOptions options;
  options.record_log = true;
  const RunResult r = ClosedLoop(sc).Run(ShortController("smc"), options);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const RunLog& log = *r.log;
  const std::size_t k = 30;  // t_k = 0.3 s, the window [0.3, 0.4)
  ASSERT_NEAR(log.t[k], 0.3, 1e-12);
  EXPECT_TRUE((log.U_applied[k] - (log.U[k - 3] + sc.disturbances[0].input)).norm() < 1e-15);
  EXPECT_TRUE((log.U_applied[k - 1] - log.U[k - 4]).norm() < 1e-15);
}

// (d) d = 0 is today's loop bit for bit: the metrics of the 6-s default
// scenario under the paper's gains as the loop computed them before the
// latency existed (main at 80c50bc, printed with %.17g), standalone and as
// member 0 of a 3-member batch; and a delay below the 1e-9 Ts tolerance,
// which runs through the delay line, gives the same bits.
TEST(InputDelay, ZeroDelayIsBitIdenticalToTheLoopBeforeTheLatency) {
  Scenario sc;
  sc.simulation.duration = 6.0;
  const ControllerConfig smc;  // the paper's gains
  const RunResult r = ClosedLoop(sc).Run(smc);
  EXPECT_EQ(r.metrics[Metric::kIAE], 1.6516912541027999);
  EXPECT_EQ(r.metrics[Metric::kISE], 0.83503142654993778);
  EXPECT_EQ(r.metrics[Metric::kTVu], 838.53755495131861);
  EXPECT_EQ(r.metrics[Metric::kTVuD], 285.60629628703032);
  EXPECT_EQ(r.metrics[Metric::kMaxError], 0.80170167657295277);
  EXPECT_EQ(r.integrator.steps, 6467);

  std::vector<PlatformB> B = {sc.plant.B, sc.plant.B, sc.plant.B};
  B[1][0] *= 1.1;
  B[2][1] *= 0.9;
  const BatchRunResult batch = BatchedClosedLoop(sc, B).Run(smc);
  EXPECT_EQ(batch.members[0].metrics[Metric::kIAE], 1.6516914081952536);
  EXPECT_EQ(batch.members[0].metrics[Metric::kTVu], 838.53761609286039);
  EXPECT_EQ(batch.members[1].metrics[Metric::kIAE], 1.7973215412565882);
  EXPECT_EQ(batch.members[1].metrics[Metric::kTVu], 856.05695251627083);

  Scenario tiny = sc;
  tiny.plant.input_delay = 1e-13;
  const RunResult t = ClosedLoop(tiny).Run(smc);
  testing_util::ExpectSameMetrics(t.metrics, r.metrics);
  EXPECT_EQ(t.integrator.steps, r.integrator.steps);
  const BatchRunResult tb = BatchedClosedLoop(sc, B, {1e-13, 0.0, 1e-13}).Run(smc);
  for (int m = 0; m < 3; ++m) {
    testing_util::ExpectSameMetrics(tb.members[static_cast<std::size_t>(m)].metrics,
                                    batch.members[static_cast<std::size_t>(m)].metrics);
  }
}

// The latency matters on the dynamic platform: 15 ms (1.5 samples) raises
// the check gains' IAE (issue 21 measured 0.169 -> ~0.47 on the default
// 40-s scenario; here the 4-s short one).
TEST(InputDelay, ALatencyRaisesTheErrorOnTheDynamicPlatform) {
  Scenario sc = ShortScenario(PlatformMode::kDynamic);
  const ControllerConfig c = ShortController("smc");
  const RunResult r0 = ClosedLoop(sc).Run(c);
  sc.plant.input_delay = 0.015;
  const RunResult r1 = ClosedLoop(sc).Run(c);
  ASSERT_EQ(r0.status, RunStatus::kOk);
  EXPECT_GT(r1.metrics[Metric::kIAE], 1.2 * r0.metrics[Metric::kIAE]);
}

// The result does not depend on where the integrator happens to stop: a
// delay a hair above a whole number of samples (an arrival 1e-6 s into
// each interval) is within O(1e-6 s) of the whole-sample delay.
TEST(InputDelay, TheResultIsContinuousInTheDelay) {
  Scenario sc = ShortScenario(PlatformMode::kDynamic);
  sc.simulation.integrator = {IntegratorMethod::kErk, 1e-10, 1e-12, 100000};
  const ControllerConfig c = ShortController("smc");
  sc.plant.input_delay = 2 * kTs;
  const RunResult whole = ClosedLoop(sc).Run(c);
  sc.plant.input_delay = 2 * kTs + 1e-6;
  const RunResult split = ClosedLoop(sc).Run(c);
  ASSERT_EQ(whole.status, RunStatus::kOk);
  ASSERT_EQ(split.status, RunStatus::kOk);
  EXPECT_NEAR(split.metrics[Metric::kIAE], whole.metrics[Metric::kIAE], 1e-3 * whole.metrics[Metric::kIAE]);
  EXPECT_NE(split.metrics[Metric::kIAE], whole.metrics[Metric::kIAE]);
}

// (e) A batch whose members have different delays (and B): the shared
// integrator stops at the union of their arrival instants; each member
// matches its standalone run to the integrator's tolerance.
TEST(BatchedInputDelay, MixedDelaysMatchTheirStandaloneRuns) {
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kKinematic, PlatformMode::kCompensated}) {
    Scenario sc = ShortScenario(mode);
    sc.simulation.integrator = {IntegratorMethod::kErk, 1e-9, 1e-11, 100000};
    PlatformB B2 = sc.plant.B;
    B2[0] *= 1.2;
    const std::vector<PlatformB> B = {sc.plant.B, sc.plant.B, B2, B2, sc.plant.B};
    const std::vector<double> delays = {0.0, 0.5 * kTs, 1.5 * kTs, 1.25 * kTs, 2 * kTs};
    const BatchedClosedLoop batch(sc, B, delays);
    EXPECT_EQ(batch.input_delays(), delays);
    for (const std::string type : {"smc", "smc_clegg"}) {
      const ControllerConfig c = ShortController(type);
      const BatchRunResult r = batch.Run(c);
      ASSERT_EQ(r.members.size(), B.size());
      for (int m = 0; m < batch.size(); ++m) {
        const Scenario member = batch.MemberScenario(m);
        EXPECT_EQ(member.plant.input_delay, delays[static_cast<std::size_t>(m)]);
        const RunResult alone = ClosedLoop(member).Run(c);
        const RunResult& in_batch = r.members[static_cast<std::size_t>(m)];
        const std::string what = std::string(ToString(mode)) + " " + type + " member " + std::to_string(m);
        ASSERT_EQ(alone.status, RunStatus::kOk) << what << ": " << alone.message;
        EXPECT_EQ(in_batch.status, alone.status) << what << ": " << in_batch.message;
        EXPECT_EQ(in_batch.samples, alone.samples) << what;
        for (Metric id : {Metric::kIAE, Metric::kISE, Metric::kTVu, Metric::kMaxError}) {
          EXPECT_NEAR(in_batch.metrics[id], alone.metrics[id], 1e-5 * std::abs(alone.metrics[id]))
              << what << " " << static_cast<int>(id);
        }
      }
      // The delays matter: member 1 (0.5 Ts) is not member 0 (none).
      EXPECT_GT(std::abs(r.members[1].metrics[Metric::kIAE] / r.members[0].metrics[Metric::kIAE] - 1), 1e-4);
    }
  }
}

TEST(BatchedInputDelay, TheScenarioDelayIsEveryMembersAndBadListsAreRefused) {
  Scenario sc = ShortScenario(PlatformMode::kDynamic, 1.0);
  sc.plant.input_delay = 0.015;
  const BatchedClosedLoop batch(sc, {sc.plant.B, sc.plant.B});
  EXPECT_EQ(batch.input_delays(), (std::vector<double>{0.015, 0.015}));
  const ControllerConfig c = ShortController("smc");
  const BatchRunResult r = batch.Run(c);
  const RunResult alone = ClosedLoop(sc).Run(c);
  EXPECT_NEAR(r.members[0].metrics[Metric::kIAE], alone.metrics[Metric::kIAE],
              1e-6 * alone.metrics[Metric::kIAE]);
  try {
    BatchedClosedLoop(sc, {sc.plant.B, sc.plant.B}, {0.01});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one input delay per plant sample (2), got 1"), std::string::npos) << e.what();
  }
  try {
    BatchedClosedLoop(sc, {sc.plant.B}, {-0.01});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant sample 0: input_delay must be finite and >= 0"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cleggtune
