// The in-house Dormand-Prince 5(4) stepper of `erk` (sim/plant_integrator.h)
// against closed-form solutions: its tolerance, its order (5: the global
// error falls 32-fold when the step halves), its counters, its own step per
// member and a non-finite member failing alone.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/model/mobile_manipulator.h"
#include "sim/plant_integrator.h"

namespace cleggtune {
namespace {

IntegratorOptions Erk(double rtol, double atol) {
  IntegratorOptions o;
  o.method = IntegratorMethod::kErk;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

// The kinematic platform under constant [u, omega] turns on a circle:
// psi = omega t, and the point of interest (a ahead of the axle)
//   x = (u / omega) sin(omega t) + a (cos(omega t) - 1),
//   y = (u / omega) (1 - cos(omega t)) + a sin(omega t).
struct Circle {
  double u = 0.6, w = 2.0, a = 0.0;
  std::array<double, 3> At(double t) const {
    return {u / w * std::sin(w * t) + a * (std::cos(w * t) - 1), u / w * (1 - std::cos(w * t)) + a * std::sin(w * t),
            w * t};
  }
};

ManipulatorParameters Kinematic() {
  ManipulatorParameters p;
  p.platform = PlatformMode::kKinematic;
  return p;
}

Input Command(double u, double w) {
  Input U = Input::Zero();
  U[0] = u;
  U[1] = w;
  return U;
}

// Worst |x, y, psi| error over `spans` spans of length h from t = 0.
double CircleError(BatchedPlantIntegrator& integ, const Circle& c, double h, int spans) {
  double worst = 0.0;
  for (int k = 0; k < spans; ++k) {
    std::string error;
    EXPECT_TRUE(integ.Advance(k * h, (k + 1) * h, &error)) << error;
    const std::array<double, 3> exact = c.At((k + 1) * h);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(integ.state()[i] - exact[static_cast<std::size_t>(i)]));
  }
  return worst;
}

TEST(DopriIntegrator, FollowsTheKinematicCircleWithinItsTolerance) {
  const ManipulatorParameters p = Kinematic();
  Circle c;
  c.a = p.a;
  for (double rtol : {1e-6, 1e-9}) {
    const IntegratorOptions o = Erk(rtol, rtol * 1e-2);
    std::vector<double> z0(5, 0.0);
    BatchedPlantIntegrator integ(p, {p.B}, o, 0.0, z0.data());
    integ.SetInput(0, Command(c.u, c.w));
    // 300 samples of 10 ms: almost a full turn (omega t = 6 rad).
    const double worst = CircleError(integ, c, 0.01, 300);
    // Each step's local error is within ~rtol |y| + atol (|y| <= 6), times
    // 10 for the error test's slack, over 300 restarts.
    EXPECT_LT(worst, 300 * 10 * (rtol * 6 + o.atol)) << "rtol " << rtol;
    EXPECT_GT(worst, 0.0);
  }
}

// Constant u_r on the dynamic platform, omega = 0 (the closed form of
// batched_integrator_test), over ONE long span: many steps of the
// controller's own choosing, the last landing on b exactly.
TEST(DopriIntegrator, OneLongSpanLandsOnItsEndWithinTheTolerance) {
  ManipulatorParameters p;
  const IntegratorOptions o = Erk(1e-10, 1e-12);
  std::vector<double> z0(5, 0.0);
  BatchedPlantIntegrator integ(p, {p.B}, o, 0.0, z0.data());
  const double ur = 0.4, B1 = p.B[0], B4 = p.B[3], T = 3.0;
  integ.SetInput(0, Command(ur, 0.0));
  std::string error;
  ASSERT_TRUE(integ.Advance(0.0, T, &error)) << error;
  const double u = ur / B4 * (1 - std::exp(-B4 * T / B1));
  const double x = ur / B4 * (T - B1 / B4 * (1 - std::exp(-B4 * T / B1)));
  EXPECT_NEAR(integ.state()[3], u, 1e-8);
  EXPECT_NEAR(integ.state()[0], x, 1e-8);
  EXPECT_GT(integ.stats().steps, 10);
  // rhs: one k1 at the span's start, Hairer's initial-step estimate, then
  // six per step tried (accepted or rejected).
  const IntegratorStats s = integ.stats();
  EXPECT_EQ(s.rhs_evals, 1 + 1 + 6 * (s.steps + s.error_test_failures));
}

// Order: with a loose tolerance every 0.1-s or 0.05-s span is ONE step (the
// counters say so), so the global error at t = 2 s is the method's
// fixed-step error, C h^5: halving h divides it by 2^5 = 32.
TEST(DopriIntegrator, IsFifthOrder) {
  const ManipulatorParameters p = Kinematic();
  Circle c;
  c.a = p.a;
  c.w = 3.0;
  const IntegratorOptions o = Erk(1e-2, 1e-2);
  std::array<double, 2> err{};
  const std::array<double, 2> h = {0.1, 0.05};
  for (int j = 0; j < 2; ++j) {
    std::vector<double> z0(5, 0.0);
    BatchedPlantIntegrator integ(p, {p.B}, o, 0.0, z0.data());
    integ.SetInput(0, Command(c.u, c.w));
    // A warm-up span carries a step proposal longer than h; then the circle
    // starts again from rest at t = 0.
    std::string error;
    ASSERT_TRUE(integ.Advance(0.0, 1.0, &error)) << error;
    for (int i = 0; i < 5; ++i) integ.state()[i] = 0.0;
    const long before = integ.stats().steps;
    const int spans = static_cast<int>(std::lround(2.0 / h[static_cast<std::size_t>(j)]));
    err[static_cast<std::size_t>(j)] = CircleError(integ, c, h[static_cast<std::size_t>(j)], spans);
    ASSERT_EQ(integ.stats().steps - before, spans) << "h = " << h[static_cast<std::size_t>(j)];
  }
  const double order = std::log2(err[0] / err[1]);
  EXPECT_GT(order, 4.6) << err[0] << " " << err[1];
  EXPECT_LT(order, 5.4) << err[0] << " " << err[1];
  EXPECT_GT(err[1], 1e-11);  // far above round-off
}

// Each member steps on its own: a member's states and counters are bit for
// bit those of its batch of one, whoever its batch-mates (a resting one, a
// fast one, one with a span of its own) and in whichever position.
TEST(DopriIntegrator, AMemberIsItsBatchOfOneBitForBit) {
  ManipulatorParameters p;
  const IntegratorOptions o = Erk(1e-8, 1e-10);
  std::vector<std::array<double, 6>> B = {p.B, p.B, p.B, p.B};
  B[1][0] *= 0.3;  // much faster dynamics: smaller steps
  B[3][3] *= 2.0;
  std::vector<double> z0(20, 0.0);
  BatchedPlantIntegrator batch(p, B, o, 0.0, z0.data());
  BatchedPlantIntegrator alone(p, {B[2]}, o, 0.0, z0.data());
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.01;
    const Input U = Command(0.3 + 0.2 * std::sin(0.1 * k), 0.5 * std::cos(0.07 * k));
    batch.SetInput(1, Command(1.0, -1.0));
    batch.SetInput(2, U);
    batch.SetInput(3, Command(-0.2, 0.8 * std::sin(0.3 * k)));
    alone.SetInput(0, U);
    // Member 3 integrates its interval in two parts (a latency's split).
    for (int m = 0; m < 3; ++m) batch.SetSpan(m, t, t + 0.01);
    batch.SetSpan(3, t, t + 0.004);
    std::string error;
    ASSERT_TRUE(batch.AdvanceSpans(&error)) << error;
    batch.SetSpan(0, t + 0.01, t + 0.01);
    batch.SetSpan(1, t + 0.01, t + 0.01);
    batch.SetSpan(2, t + 0.01, t + 0.01);
    batch.SetSpan(3, t + 0.004, t + 0.01);
    ASSERT_TRUE(batch.AdvanceSpans(&error)) << error;
    ASSERT_TRUE(alone.Advance(t, t + 0.01, &error)) << error;
    for (int i = 0; i < 5; ++i) ASSERT_EQ(batch.state()[10 + i], alone.state()[i]) << "k = " << k << ", i = " << i;
  }
  EXPECT_EQ(batch.stats(2).steps, alone.stats().steps);
  EXPECT_EQ(batch.stats(2).rhs_evals, alone.stats().rhs_evals);
  EXPECT_EQ(batch.stats(2).error_test_failures, alone.stats().error_test_failures);
  // The fast member took more steps than the others.
  EXPECT_GT(batch.stats(1).steps, batch.stats(2).steps);
  const IntegratorStats total = batch.stats();
  EXPECT_EQ(total.steps, batch.stats(0).steps + batch.stats(1).steps + batch.stats(2).steps + batch.stats(3).steps);
}

// A member whose state is not finite fails alone, with the right-hand
// side's message; its batch-mates finish the span as if it were not there,
// and go on after it is made inactive.
TEST(DopriIntegrator, ANonFiniteMemberFailsAloneAndTheOthersAreUntouched) {
  ManipulatorParameters p;
  const IntegratorOptions o = Erk(1e-8, 1e-10);
  std::vector<std::array<double, 6>> B(3, p.B);
  std::vector<double> z0(15, 0.0);
  BatchedPlantIntegrator batch(p, B, o, 0.0, z0.data());
  BatchedPlantIntegrator alone(p, {p.B}, o, 0.0, z0.data());
  const Input U = Command(0.4, 0.3);
  for (int m = 0; m < 3; ++m) batch.SetInput(m, U);
  alone.SetInput(0, U);
  std::string error;
  for (int k = 0; k < 50; ++k) {
    if (k == 20) batch.state()[5 + 4] = std::nan("");
    const bool ok = batch.Advance(k * 0.01, (k + 1) * 0.01, &error);
    ASSERT_TRUE(alone.Advance(k * 0.01, (k + 1) * 0.01, &error)) << error;
    if (k == 20) {
      EXPECT_FALSE(ok);
      EXPECT_NE(error.find("non-finite plant state of member 1"), std::string::npos) << error;
      EXPECT_TRUE(batch.failed(1));
      EXPECT_FALSE(batch.failed(0));
      EXPECT_FALSE(batch.failed(2));
      // Its own message names no member: the same as a standalone run's.
      EXPECT_NE(batch.failure(1).find("non-finite plant state at t = 0.2"), std::string::npos) << batch.failure(1);
      EXPECT_EQ(batch.failure(0), "");
      batch.SetActive(1, false);
    } else {
      ASSERT_TRUE(ok) << error;
      EXPECT_FALSE(batch.failed(1));
    }
    for (int m : {0, 2}) {
      for (int i = 0; i < 5; ++i) ASSERT_EQ(batch.state()[5 * m + i], alone.state()[i]) << "k = " << k;
    }
  }
  // A batch of one names no member.
  alone.state()[3] = std::nan("");
  EXPECT_FALSE(alone.Advance(0.5, 0.51, &error));
  EXPECT_NE(error.find("erk step failed: non-finite plant state at t = 0.5"), std::string::npos) << error;
}

// max_steps bounds the steps tried per span: a member whose span needs more
// fails alone with CVODE's word for it (mxstep).
TEST(DopriIntegrator, MaxStepsPerSpanFailsThatMemberAlone) {
  ManipulatorParameters p;
  IntegratorOptions o = Erk(1e-10, 1e-12);
  o.max_steps = 20;
  std::vector<double> z0(10, 0.0);
  BatchedPlantIntegrator batch(p, {p.B, p.B}, o, 0.0, z0.data());
  batch.SetInput(0, Command(0.3, 0.0));
  batch.SetInput(1, Command(0.3, 0.0));
  batch.SetSpan(0, 0.0, 0.01);
  batch.SetSpan(1, 0.0, 5.0);  // far more than 20 steps at rtol 1e-10
  std::string error;
  EXPECT_FALSE(batch.AdvanceSpans(&error));
  EXPECT_FALSE(batch.failed(0));
  EXPECT_TRUE(batch.failed(1));
  EXPECT_NE(batch.failure(1).find("mxstep = 20 steps taken before reaching t = 5"), std::string::npos)
      << batch.failure(1);
  EXPECT_NE(error.find("(member 1)"), std::string::npos) << error;
  EXPECT_GT(batch.state()[3], 0.0);
}

TEST(DopriIntegrator, InvalidOptionsAreRejected) {
  ManipulatorParameters p;
  std::vector<double> z0(5, 0.0);
  EXPECT_THROW(BatchedPlantIntegrator(p, {p.B}, Erk(-1.0, 1e-10), 0.0, z0.data()), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
