// The plant integration between samples (CVODE and erk) against closed-form solutions,
// through the standalone run's integrator: a batch of one platform.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/model/mobile_manipulator.h"
#include "sim/plant_integrator.h"

namespace cleggtune {
namespace {

// One platform as a standalone run integrates it (sim/member_run.h): the
// batched integrator with one member, the state copied in and out.
class OnePlatform {
 public:
  OnePlatform(const ManipulatorParameters& p, const IntegratorOptions& opt, const double* z0)
      : integ_(p, {p.B}, opt, 0.0, z0) {}
  bool Advance(double t0, double t1, const Input& U, double* z, std::string* error) {
    std::copy(z, z + 5, integ_.state());
    integ_.SetInput(0, U);
    if (!integ_.Advance(t0, t1, error)) return false;
    std::copy(integ_.state(), integ_.state() + 5, z);
    return true;
  }
  IntegratorStats stats() const { return integ_.stats(); }

 private:
  BatchedPlantIntegrator integ_;
};

class PlantIntegratorTest : public ::testing::TestWithParam<std::tuple<IntegratorMethod, double>> {};

// omega = 0 and a constant u_r: udot = -(B4/B1) u + u_r/B1, so
//   u(t) = (u_r/B4)(1 - exp(-B4 t/B1)),  x(t) = (u_r/B4)(t - (B1/B4)(1 - exp(-B4 t/B1))).
TEST_P(PlantIntegratorTest, DynamicPlatformStepResponseMatchesClosedForm) {
  const auto [method, rtol] = GetParam();
  ManipulatorParameters p;
  IntegratorOptions opt;
  opt.method = method;
  opt.rtol = rtol;
  opt.atol = rtol * 1e-2;
  double z[5] = {0, 0, 0, 0, 0};
  OnePlatform integ(p, opt, z);
  Input U = Input::Zero();
  const double ur = 0.4;
  U[0] = ur;
  const double B1 = p.B[0], B4 = p.B[3];
  const double Ts = 0.01;
  double worst_u = 0, worst_x = 0;
  for (int k = 0; k < 200; ++k) {  // 2 s, 200 restarts as in the closed loop
    std::string error;
    ASSERT_TRUE(integ.Advance(k * Ts, (k + 1) * Ts, U, z, &error)) << error;
    const double t = (k + 1) * Ts;
    const double u = ur / B4 * (1 - std::exp(-B4 * t / B1));
    const double x = ur / B4 * (t - B1 / B4 * (1 - std::exp(-B4 * t / B1)));
    worst_u = std::max(worst_u, std::abs(z[3] - u));
    worst_x = std::max(worst_x, std::abs(z[0] - x));
    ASSERT_EQ(z[1], 0.0);
    ASSERT_EQ(z[2], 0.0);
    ASSERT_EQ(z[4], 0.0);
  }
  // Each of the 200 restarts may contribute a local error up to ~rtol |y| (+atol);
  // the global error bound is their sum, with a factor 10 for the controller's
  // error-test slack. |u| <= 0.4 m/s, |x| <= 0.6 m.
  const double bound = 200 * 10 * (rtol * 0.6 + opt.atol);
  EXPECT_LT(worst_u, bound);
  EXPECT_LT(worst_x, bound);
  // and the accuracy improves with the tolerance (not a constant error)
  EXPECT_GT(integ.stats().steps, 199);
}

INSTANTIATE_TEST_SUITE_P(
    Methods, PlantIntegratorTest,
    ::testing::Combine(::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                         IntegratorMethod::kErk),
                       ::testing::Values(1e-6, 1e-9)),
    [](const auto& info) {
      return std::string(ToString(std::get<0>(info.param))) +
             (std::get<1>(info.param) > 1e-7 ? "_rtol1e6" : "_rtol1e9");
    });

// Kinematic platform with constant u, omega: psi = w t, and the point a ahead
// moves on a circle: x = (u/w) sin(w t) + a (cos(w t) - 1), y = (u/w)(1 - cos(w t)) + a sin(w t).
TEST(PlantIntegrator, KinematicPlatformArcMatchesClosedForm) {
  ManipulatorParameters p;
  p.platform = PlatformMode::kKinematic;
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  double z[5] = {0, 0, 0, 0, 0};
  OnePlatform integ(p, opt, z);
  Input U = Input::Zero();
  const double u = 0.3, w = 0.7, a = p.a;
  U[0] = u;
  U[1] = w;
  for (int k = 0; k < 300; ++k) {
    std::string error;
    ASSERT_TRUE(integ.Advance(k * 0.01, (k + 1) * 0.01, U, z, &error)) << error;
  }
  const double t = 3.0;
  EXPECT_NEAR(z[2], w * t, 1e-12);
  EXPECT_NEAR(z[0], u / w * std::sin(w * t) + a * (std::cos(w * t) - 1), 300 * 10 * 1e-10);
  EXPECT_NEAR(z[1], u / w * (1 - std::cos(w * t)) + a * std::sin(w * t), 300 * 10 * 1e-10);
}

TEST(PlantIntegrator, NonFiniteStateIsAFailureNotAnException) {
  ManipulatorParameters p;
  IntegratorOptions opt;
  double z[5] = {0, 0, 0, 0, 0};
  OnePlatform integ(p, opt, z);
  z[3] = std::nan("");
  std::string error;
  EXPECT_FALSE(integ.Advance(0.0, 0.01, Input::Zero(), z, &error));
  EXPECT_NE(error.find("CVode"), std::string::npos) << error;
  EXPECT_NE(error.find("non-finite plant state"), std::string::npos) << error;
  EXPECT_EQ(error.find("member"), std::string::npos) << "a batch of one names no member: " << error;
}

}  // namespace
}  // namespace cleggtune
