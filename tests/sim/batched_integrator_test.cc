// The lockstep integrator of S platforms against closed-form solutions and
// against a batch of one (the standalone run's integrator).
#include <array>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/model/mobile_manipulator.h"
#include "sim/plant_integrator.h"

namespace cleggtune {
namespace {

class BatchedIntegratorTest : public ::testing::TestWithParam<IntegratorMethod> {};

IntegratorOptions Options(IntegratorMethod method, double rtol) {
  IntegratorOptions opt;
  opt.method = method;
  opt.rtol = rtol;
  opt.atol = rtol * 1e-2;
  return opt;
}

// Member m: omega = 0 and a constant u_r_m, so (as for one platform)
//   u(t) = (u_r/B4)(1 - exp(-B4 t/B1)),  x(t) = (u_r/B4)(t - (B1/B4)(1 - exp(-B4 t/B1))),
// each with its own B1, B4. A member made inactive does not move.
TEST_P(BatchedIntegratorTest, EachMemberFollowsItsOwnClosedForm) {
  ManipulatorParameters p;
  const IntegratorOptions opt = Options(GetParam(), 1e-9);
  std::vector<std::array<double, 6>> B(4, p.B);
  B[1][0] = 0.5;   // slower
  B[2][3] = 2.0;   // more damped
  B[3][0] = 0.1;   // faster (inactive below)
  const std::array<double, 4> ur = {0.4, 0.3, -0.2, 0.5};
  std::vector<double> z0(20, 0.0);
  z0[5 * 3 + 0] = 0.7;  // the inactive member sits at x = 0.7, u = 0.1
  z0[5 * 3 + 3] = 0.1;
  BatchedPlantIntegrator integ(p, B, opt, 0.0, z0.data());
  ASSERT_EQ(integ.size(), 4);
  integ.SetActive(3, false);
  for (int m = 0; m < 4; ++m) {
    Input U = Input::Zero();
    U[0] = ur[static_cast<std::size_t>(m)];
    integ.SetInput(m, U);
  }
  const double Ts = 0.01;
  std::array<double, 3> worst_u{}, worst_x{};
  for (int k = 0; k < 200; ++k) {
    std::string error;
    ASSERT_TRUE(integ.Advance(k * Ts, (k + 1) * Ts, &error)) << error;
    const double t = (k + 1) * Ts;
    const double* z = integ.state();
    for (int m = 0; m < 3; ++m) {
      const double B1 = B[static_cast<std::size_t>(m)][0], B4 = B[static_cast<std::size_t>(m)][3];
      const double r = ur[static_cast<std::size_t>(m)];
      const double u = r / B4 * (1 - std::exp(-B4 * t / B1));
      const double x = r / B4 * (t - B1 / B4 * (1 - std::exp(-B4 * t / B1)));
      double& wu = worst_u[static_cast<std::size_t>(m)];
      double& wx = worst_x[static_cast<std::size_t>(m)];
      wu = std::max(wu, std::abs(z[5 * m + 3] - u));
      wx = std::max(wx, std::abs(z[5 * m] - x));
      ASSERT_EQ(z[5 * m + 1], 0.0);
      ASSERT_EQ(z[5 * m + 2], 0.0);
      ASSERT_EQ(z[5 * m + 4], 0.0);
    }
    ASSERT_EQ(z[15], 0.7);
    ASSERT_EQ(z[18], 0.1);
  }
  // The bound of the single-platform test: 200 restarts, each a local error
  // up to ~rtol |y| + atol, times 10 for the error test's slack.
  const double bound = 200 * 10 * (opt.rtol * 0.6 + opt.atol);
  for (int m = 0; m < 3; ++m) {
    EXPECT_LT(worst_u[static_cast<std::size_t>(m)], bound) << "member " << m;
    EXPECT_LT(worst_x[static_cast<std::size_t>(m)], bound) << "member " << m;
  }
}

// The batch's error norm is the largest member norm, not the RMS over all
// members: one moving platform among resting ones (zero derivative, zero
// error) is integrated with exactly the steps it takes in a batch of its own,
// bit for bit. Under the RMS norm over 16 members its error would count
// sqrt(16) = 4 times less and the batch would take fewer, larger steps. The
// batch of one agrees with a converged integration (rtol 1e-12) within its
// tolerance.
TEST_P(BatchedIntegratorTest, OneMovingMemberTakesTheStepsItTakesAlone) {
  ManipulatorParameters p;
  const IntegratorOptions opt = Options(GetParam(), 1e-6);
  constexpr int S = 16;
  std::vector<std::array<double, 6>> B(S, p.B);
  std::vector<double> z0(5 * S, 0.0);
  BatchedPlantIntegrator batch(p, B, opt, 0.0, z0.data());
  BatchedPlantIntegrator alone(p, {p.B}, opt, 0.0, z0.data());
  BatchedPlantIntegrator converged(p, {p.B}, Options(GetParam(), 1e-12), 0.0, z0.data());
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    // A turning, accelerating platform, its input changing at every sample.
    Input U = Input::Zero();
    U[0] = 0.3 + 0.2 * std::sin(0.1 * k);
    U[1] = 0.5 * std::cos(0.07 * k);
    batch.SetInput(5, U);
    alone.SetInput(0, U);
    std::string error;
    ASSERT_TRUE(batch.Advance(k * 0.01, (k + 1) * 0.01, &error)) << error;
    ASSERT_TRUE(alone.Advance(k * 0.01, (k + 1) * 0.01, &error)) << error;
    converged.SetInput(0, U);
    ASSERT_TRUE(converged.Advance(k * 0.01, (k + 1) * 0.01, &error)) << error;
    for (int i = 0; i < 5; ++i) {
      ASSERT_EQ(batch.state()[25 + i], alone.state()[i]) << "k = " << k;
      worst = std::max(worst, std::abs(alone.state()[i] - converged.state()[i]));
    }
  }
  // The member's own counters (`erk` counts per member; CVODE's are the
  // shared system's).
  EXPECT_EQ(batch.stats(5).steps, alone.stats().steps);
  EXPECT_EQ(batch.stats(5).error_test_failures, alone.stats().error_test_failures);
  EXPECT_GT(alone.stats().steps, 100);
  // 100 restarts of local error <= rtol |y| + atol, |y| <= 0.5 (x after 1 s).
  EXPECT_LT(worst, 100 * 10 * (opt.rtol * 0.5 + opt.atol));
}

TEST_P(BatchedIntegratorTest, ANonFiniteActiveMemberFailsTheIntervalAndAnInactiveOneDoesNot) {
  ManipulatorParameters p;
  const IntegratorOptions opt = Options(GetParam(), 1e-8);
  std::vector<std::array<double, 6>> B(3, p.B);
  std::vector<double> z0(15, 0.0);
  BatchedPlantIntegrator integ(p, B, opt, 0.0, z0.data());
  integ.state()[5 + 3] = std::nan("");
  std::string error;
  EXPECT_FALSE(integ.Advance(0.0, 0.01, &error));
  EXPECT_NE(error.find("non-finite plant state of member 1"), std::string::npos) << error;
  // Frozen, the member's state is replaced by zeros (finite error weights)
  // and the others integrate.
  std::fill(integ.state(), integ.state() + 15, 0.0);
  integ.state()[5 + 3] = std::nan("");
  integ.SetActive(1, false);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(integ.state()[5 + i], 0.0);
  Input U = Input::Zero();
  U[0] = 0.2;
  integ.SetInput(0, U);
  EXPECT_TRUE(integ.Advance(0.0, 0.01, &error)) << error;
  EXPECT_GT(integ.state()[3], 0.0);
  EXPECT_EQ(integ.state()[5 + 3], 0.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, BatchedIntegratorTest,
                         ::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                           IntegratorMethod::kErk),
                         [](const auto& info) { return std::string(ToString(info.param)); });

TEST(BatchedIntegrator, InvalidMembersAreRejected) {
  ManipulatorParameters p;
  std::vector<std::array<double, 6>> B(2, p.B);
  B[1][0] = -1.0;
  std::vector<double> z0(10, 0.0);
  EXPECT_THROW(BatchedPlantIntegrator(p, B, IntegratorOptions{}, 0.0, z0.data()),
               std::invalid_argument);
  EXPECT_THROW(BatchedPlantIntegrator(p, {}, IntegratorOptions{}, 0.0, z0.data()),
               std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
