// The delay margin (analysis/delay_margin.h): the lifted one-step map at
// d = 0 is the stability map's; on the kinematic platform at rest the task
// error of each axis is a delayed discrete integrator under the linearised
// law, whose lifted map is written here by hand; and the simulated margin
// brackets the loss of tracking it claims.
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "cleggtune/analysis/delay_margin.h"
#include "cleggtune/analysis/stability.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/input_delay.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ShortController;
using testing_util::ShortScenario;

constexpr double kTs = 0.01;

// One task axis on the kinematic platform at rest: e' = -v with v the held
// (delayed) command in task space, v_k = a e_k + b w_k, w_{k+1} = w_k + Ts e_k,
// where the law U = J+ (lambda1 e + kD s / (||s|| + delta)), s = e + lambda1 w,
// linearised at s = 0 gives a = lambda1 + kD / delta, b = kD lambda1 / delta.
// State [e, w, v_{k-1}, ..., v_{k-m-1}]; with d = m Ts + f the interval sees
// v_{k-m-1} for f and v_{k-m} for Ts - f.
double AxisRadius(const ControllerConfig& c, double d) {
  const DelaySplit split = SplitDelay(d, kTs);
  const long m = split.whole_samples;
  const double f = split.fraction;
  const double a = c.lambda1 + c.k_d / c.delta, b = c.k_d * c.lambda1 / c.delta;
  const int n = static_cast<int>(2 + m + 1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  // v_k as a row over the state.
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(n);
  v[0] = a;
  v[1] = b;
  Eigen::RowVectorXd late = m == 0 ? v : Eigen::RowVectorXd(Eigen::RowVectorXd::Unit(n, 2 + (m - 1)));
  Eigen::RowVectorXd early = Eigen::RowVectorXd::Unit(n, 2 + m);
  A.row(0) = Eigen::RowVectorXd::Unit(n, 0) - (kTs - f) * late - f * early;
  A(1, 0) = kTs;
  A(1, 1) = 1.0;
  A.row(2) = v;
  for (long i = 1; i <= m; ++i) A(2 + i, 2 + i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(A, false);
  double r = 0;
  for (int i = 0; i < n; ++i) {
    const std::complex<double> z = solver.eigenvalues()[i];
    if (std::abs(z - 1.0) > 1e-6) r = std::max(r, std::abs(z));
  }
  return r;
}

TEST(DelayedOneStepMap, WithoutADelayIsTheStabilityMap) {
  for (PlatformMode mode : {PlatformMode::kKinematic, PlatformMode::kDynamic}) {
    const Scenario sc = ShortScenario(mode);
    const ControllerConfig c = ShortController("smc_clegg");
    for (ResetMode rm : {ResetMode::kFlow, ResetMode::kResetEverySample}) {
      const StabilityResult s = AnalyseLocalStability(sc, c, rm);
      EXPECT_NEAR(DelayedSpectralRadius(sc, c, rm, 0.0), s.radius_excluding_neutral, 1e-7) << ToString(mode);
    }
  }
}

// The lifted map of the whole loop (8 plant states, the integrals and 5 (m+1)
// commands in flight) has, besides neutral and zero modes, exactly the
// hand-written axis map's modes: the same radius at delays that put the
// arrival at different fractions of a sample.
TEST(DelayedOneStepMap, KinematicPlatformMatchesTheDelayedIntegratorByHand) {
  const Scenario sc = ShortScenario(PlatformMode::kKinematic);
  const ControllerConfig c = ShortController("smc");
  for (double d : {0.0, 0.3 * kTs, 1.0 * kTs, 1.5 * kTs, 3.7 * kTs, 6.0 * kTs, 8.25 * kTs}) {
    EXPECT_NEAR(DelayedSpectralRadius(sc, c, ResetMode::kFlow, d), AxisRadius(c, d), 1e-6) << "d = " << d;
  }
  // And the radius grows through 1 between 0 and 10 samples (the
  // continuous-time loop s^2 + (a s + b) e^{-s d} = 0 loses stability at
  // d = 88 ms for these gains).
  EXPECT_LT(AxisRadius(c, 0.0), 1.0);
  EXPECT_GT(AxisRadius(c, 0.1), 1.0);
}

TEST(DelayMargin, LinearisedMarginIsTheCrossingOfTheHandWrittenMap) {
  const Scenario sc = ShortScenario(PlatformMode::kKinematic);
  const ControllerConfig c = ShortController("smc");
  DelayMarginOptions o;
  o.tolerance = 1e-4;
  const LinearisedDelayMargin m = ComputeLinearisedDelayMargin(sc, c, ResetMode::kFlow, o);
  EXPECT_TRUE(m.stable_without);
  EXPECT_FALSE(m.beyond_bracket);
  // The axis map's own crossing, by bisection to 1e-6 s.
  double lo = 0.05, hi = 0.1;
  ASSERT_LT(AxisRadius(c, lo), 1.0);
  ASSERT_GT(AxisRadius(c, hi), 1.0);
  while (hi - lo > 1e-6) (AxisRadius(c, 0.5 * (lo + hi)) < 1.0 ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_NEAR(m.margin, lo, 1e-4 + 1e-6);
  EXPECT_LE(m.margin, lo + 1e-6);  // the last stable delay of the bracket
  // Close to the continuous-time 88 ms less the zero-order hold's Ts / 2.
  EXPECT_NEAR(m.margin, 0.0884 - 0.5 * kTs, 3e-3);
}

// The plant's own latency counts: the margin is what is left beyond it.
TEST(DelayMargin, IsBeyondThePlantsOwnDelay) {
  Scenario sc = ShortScenario(PlatformMode::kKinematic);
  const ControllerConfig c = ShortController("smc");
  DelayMarginOptions o;
  o.tolerance = 1e-4;
  const double without = ComputeLinearisedDelayMargin(sc, c, ResetMode::kFlow, o).margin;
  sc.plant.input_delay = 0.02;
  const double with = ComputeLinearisedDelayMargin(sc, c, ResetMode::kFlow, o).margin;
  EXPECT_NEAR(with, without - 0.02, 2e-4);
}

// The simulated margin: the run at the margin tracks, the run one
// tolerance beyond does not (by the criterion stated: ok and max_error
// within the bound).
TEST(DelayMargin, SimulatedMarginBracketsTheLossOfTracking) {
  const Scenario sc = ShortScenario(PlatformMode::kDynamic);
  const ControllerConfig c = ShortController("smc_clegg");
  DelayMarginOptions o;
  o.max_error_bound = 0.05;
  const SimulatedDelayMargin m = ComputeSimulatedDelayMargin(sc, c, o);
  ASSERT_TRUE(m.tracks_without);
  ASSERT_FALSE(m.beyond_bracket);
  EXPECT_GT(m.margin, 0.0);
  EXPECT_EQ(m.max_error_bound, 0.05);
  EXPECT_NE(m.lost.find("max_error"), std::string::npos) << m.lost;
  auto run = [&](double d) {
    Scenario s = sc;
    s.plant.input_delay = d;
    return ClosedLoop(s).Run(c);
  };
  const RunResult at = run(m.margin);
  EXPECT_EQ(at.status, RunStatus::kOk);
  EXPECT_LE(at.metrics[Metric::kMaxError], 0.05);
  const RunResult beyond = run(m.margin + o.tolerance);
  EXPECT_TRUE(beyond.status != RunStatus::kOk || beyond.metrics[Metric::kMaxError] > 0.05);
  // Bisection over [0, 0.25 s] to 1 ms: two end runs and 8 halvings.
  EXPECT_EQ(m.runs, 10);
}

TEST(DelayMargin, NotTrackingWithoutExtraDelayIsAMarginOfZero) {
  const Scenario sc = ShortScenario(PlatformMode::kDynamic);
  DelayMarginOptions o;
  o.max_error_bound = 1e-6;  // nothing tracks this tightly
  const SimulatedDelayMargin m = ComputeSimulatedDelayMargin(sc, ShortController("smc"), o);
  EXPECT_FALSE(m.tracks_without);
  EXPECT_EQ(m.margin, 0.0);
  EXPECT_EQ(m.runs, 1);
}

TEST(DelayMargin, BothReadingsForAResetLawAndOptionsChecked) {
  const Scenario sc = ShortScenario(PlatformMode::kKinematic);
  const DelayMargin m = ComputeDelayMargin(sc, ShortController("smc_clegg"));
  ASSERT_TRUE(m.flow && m.reset_every_sample);
  EXPECT_EQ(*m.Linearised(), std::min(m.flow->margin, m.reset_every_sample->margin));
  const DelayMargin smc = ComputeDelayMargin(sc, ShortController("smc"));
  EXPECT_TRUE(smc.flow);
  EXPECT_FALSE(smc.reset_every_sample);
  DelayMarginOptions bad;
  bad.tolerance = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("tolerance must be in (0, max_delay)"), std::string::npos) << error;
  EXPECT_THROW(ComputeDelayMargin(sc, ShortController("smc"), bad), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
