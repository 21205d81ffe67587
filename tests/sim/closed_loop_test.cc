#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"
#include "sim/check_gains.h"

namespace cleggtune {
namespace {

using testing_util::CheckGains;

TEST(ClosedLoop, CleggWithZeroResetProportionEqualsSmcSampleForSample) {
  Scenario sc;
  sc.simulation.duration = 20;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  const ClosedLoop loop(sc);
  RunOptions opt;
  opt.record_log = true;
  const RunResult smc = loop.Run(CheckGains("smc"), opt);
  const RunResult clegg = loop.Run(CheckGains("smc_clegg", 0.0), opt);
  ASSERT_EQ(smc.status, RunStatus::kOk);
  ASSERT_EQ(clegg.status, RunStatus::kOk);
  ASSERT_EQ(smc.log->U.size(), 2000u);
  ASSERT_EQ(smc.log->U.size(), clegg.log->U.size());
  for (std::size_t k = 0; k < smc.log->U.size(); ++k) {
    // Bit-for-bit: (1 - 0) I_all + 0 I_reset is I_all exactly.
    ASSERT_EQ(smc.log->U[k], clegg.log->U[k]) << "k = " << k;
    ASSERT_EQ(smc.log->q[k], clegg.log->q[k]) << "k = " << k;
  }
  EXPECT_EQ(smc.metrics[Metric::kIAE], clegg.metrics[Metric::kIAE]);
  EXPECT_EQ(smc.metrics[Metric::kTVu], clegg.metrics[Metric::kTVu]);
  // The resets still fire (and are counted) even though they carry no weight.
  EXPECT_GT(clegg.metrics.resets(), 0);
  // ... and with a non-zero weight the runs differ.
  const RunResult half = loop.Run(CheckGains("smc_clegg", 0.5), opt);
  EXPECT_NE(half.metrics[Metric::kIAE], smc.metrics[Metric::kIAE]);
}

TEST(ClosedLoop, ArmJointsFollowTheHeldRatesExactly) {
  Scenario sc;
  sc.simulation.duration = 2;
  const ClosedLoop loop(sc);
  RunOptions opt;
  opt.record_log = true;
  const RunResult r = loop.Run(CheckGains("smc_clegg"), opt);
  ASSERT_EQ(r.status, RunStatus::kOk);
  const RunLog& log = *r.log;
  for (std::size_t k = 0; k + 1 < log.q.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double expected = log.q[k][kTheta1 + i] + log.U_applied[k][2 + i] * 0.01;
      ASSERT_NEAR(log.q[k + 1][kTheta1 + i], expected, 1e-15) << "k = " << k;
    }
  }
}

TEST(ClosedLoop, ReferenceStartsAtTheEndEffectorAndTurnsAtCorners) {
  Scenario sc;
  const ClosedLoop loop(sc);
  const auto& ref = loop.reference();
  const TaskVector h0 = loop.model().EndEffector(sc.initial_state);
  EXPECT_NEAR((ref.At(0).position - h0).norm(), 0.0, 1e-15);
  EXPECT_NEAR(ref.At(10.0).position[0] - h0[0], 1.0, 1e-12);  // end of edge 1
  // At a corner instant (k Ts with round-off) the new edge applies.
  const double t_corner = 1000 * 0.01;
  EXPECT_NEAR(ref.At(t_corner).velocity[0], 0.0, 1e-15);
  EXPECT_NEAR(ref.At(t_corner).velocity[1], 0.1 * std::cos(20 * M_PI / 180), 1e-15);
  EXPECT_NEAR(ref.At(t_corner).velocity[2], 0.1 * std::sin(20 * M_PI / 180), 1e-15);
  EXPECT_NEAR(ref.At(1999 * 0.01).velocity[1], 0.1 * std::cos(20 * M_PI / 180), 1e-15);
  EXPECT_NEAR(ref.At(2000 * 0.01).velocity[0], -0.1, 1e-15);  // edge 3: back along -x
  EXPECT_NEAR(ref.At(2999 * 0.01).velocity[0], -0.1, 1e-15);
  EXPECT_NEAR(ref.At(3000 * 0.01).velocity[1], -0.1 * std::cos(20 * M_PI / 180), 1e-15);
  EXPECT_NEAR(ref.At(3000 * 0.01).position[2] - h0[2], std::sin(20 * M_PI / 180), 1e-12);
  EXPECT_NEAR((ref.At(40.0).position - h0).norm(), 0.0, 1e-12);
  EXPECT_EQ(ref.At(45.0).velocity, TaskVector::Zero());
}

TEST(ClosedLoop, DisturbanceActsOnItsHalfOpenWindow) {
  Scenario sc;
  sc.simulation.duration = 16;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  const ClosedLoop loop(sc);
  RunOptions opt;
  opt.record_log = true;
  const RunResult r = loop.Run(CheckGains("smc"), opt);
  const RunLog& log = *r.log;
  const Input d = sc.disturbances[0].input;
  for (std::size_t k : {1499u, 1500u, 1549u, 1550u}) {
    const bool inside = k >= 1500 && k < 1550;
    const Input diff = log.U_applied[k] - log.U[k];
    EXPECT_NEAR((diff - (inside ? d : Input::Zero())).norm(), 0.0, 1e-12) << "k = " << k;
  }
}

TEST(ClosedLoop, DivergedRunReturnsAStatusWithPartialMetrics) {
  Scenario sc;
  sc.simulation.duration = 40;
  sc.simulation.divergence_error = 0.05;  // the paper's gains exceed this on the dynamic platform
  const ClosedLoop loop(sc);
  ControllerConfig c;  // paper gains
  const RunResult r = loop.Run(c);
  EXPECT_EQ(r.status, RunStatus::kDiverged);
  EXPECT_LT(r.samples, 4000);
  EXPECT_GT(r.metrics[Metric::kMaxError], 0.05);
  EXPECT_EQ(r.metrics.samples, r.samples);
  EXPECT_NE(r.message.find("divergence_error"), std::string::npos) << r.message;
}

TEST(ClosedLoop, NonFiniteGainsAreRejectedBeforeTheRun) {
  const Scenario scenario;
  const ClosedLoop loop(scenario);
  ControllerConfig c;
  c.delta = 0;
  EXPECT_THROW(loop.Run(c), std::invalid_argument);
}

TEST(ClosedLoop, KinematicPlatformTakesTheCommandedVelocities) {
  Scenario sc;
  sc.plant.platform = PlatformMode::kKinematic;
  sc.simulation.duration = 1;
  const ClosedLoop loop(sc);
  RunOptions opt;
  opt.record_log = true;
  const RunResult r = loop.Run(CheckGains("smc"), opt);
  ASSERT_EQ(r.status, RunStatus::kOk);
  for (std::size_t k = 1; k < r.log->q.size(); ++k) {
    ASSERT_EQ(r.log->q[k][kU], r.log->U_applied[k - 1][0]);
    ASSERT_EQ(r.log->q[k][kOmega], r.log->U_applied[k - 1][1]);
  }
}

TEST(ClosedLoop, RunsAreIndependentAcrossThreads) {
  Scenario sc;
  sc.simulation.duration = 10;
  sc.noise.position_std = 1e-3;
  const ClosedLoop loop(sc);
  const RunResult serial = loop.Run(CheckGains("smc_clegg"));
  std::vector<RunResult> parallel(4);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { parallel[i] = loop.Run(CheckGains("smc_clegg")); });
  for (auto& t : threads) t.join();
  for (const auto& p : parallel) {
    EXPECT_EQ(p.metrics[Metric::kIAE], serial.metrics[Metric::kIAE]);
    EXPECT_EQ(p.metrics.resets(), serial.metrics.resets());
  }
}

}  // namespace
}  // namespace cleggtune
