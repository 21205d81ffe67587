// J must equal the derivative of the forward kinematics composed with the
// platform kinematics (SPEC §1): d/dt h_ee = J [u, omega, dth1, dth2, dth3].
#include <random>

#include <gtest/gtest.h>

#include "cleggtune/model/kinematics.h"
#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/model/platform_rhs.h"

namespace cleggtune {
namespace {

// h_ee(q + qdot(q, v) tau) by central differences in tau: the exact time
// derivative of h_ee along the plant's velocity field for generalized
// velocities v = [u, omega, dth1, dth2, dth3].
TaskVector FiniteDifferenceRate(const ManipulatorParameters& p, const State& q, const Input& v,
                                double tau) {
  auto advance = [&](double dt) {
    State qs = q;
    // Eqs. 4-6 for the velocities v[0], v[1]: the kinematic platform's rate.
    PlatformCoefficients kinematic = PlatformCoefficients::Of(p);
    kinematic.mode = PlatformMode::kKinematic;
    double platform[kPlatformSize];
    PlatformDerivative(kinematic, q.data(), v[0], v[1], platform);
    qs[kX] += platform[0] * dt;
    qs[kY] += platform[1] * dt;
    qs[kPsi] += platform[2] * dt;
    for (int i = 0; i < 3; ++i) qs[kTheta1 + i] += v[2 + i] * dt;
    return ForwardKinematics<double>(p, qs);
  };
  return (advance(tau) - advance(-tau)) / (2 * tau);
}

TEST(EndEffectorJacobian, EqualsFiniteDifferencesOfKinematicsAt100RandomConfigurations) {
  ManipulatorParameters p;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  std::uniform_real_distribution<double> pos(-5, 5);
  std::uniform_real_distribution<double> vel(-2, 2);
  // Central differences of a smooth function: error O(tau^2) ~ 1e-10 and
  // round-off ~ eps / tau ~ 1e-11 for tau = 1e-5; 1e-7 leaves a wide margin.
  const double tau = 1e-5;
  double worst = 0;
  for (int trial = 0; trial < 100; ++trial) {
    State q;
    q << pos(rng), pos(rng), angle(rng), vel(rng), vel(rng), angle(rng), angle(rng), angle(rng);
    Input v;
    v << vel(rng), vel(rng), vel(rng), vel(rng), vel(rng);
    const TaskJacobian J = EndEffectorJacobian<double>(p, q);
    const TaskVector fd = FiniteDifferenceRate(p, q, v, tau);
    const double err = (J * v - fd).cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-7) << "trial " << trial;
    // Column by column too, so a wrong entry cannot hide behind a sum.
    for (int c = 0; c < kInputSize; ++c) {
      const TaskVector col_fd = FiniteDifferenceRate(p, q, Input::Unit(c), tau);
      EXPECT_LT((J.col(c) - col_fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial << " col " << c;
    }
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(ForwardKinematics, InitialConfigurationMatchesSpec) {
  ManipulatorParameters p;
  State q;
  q << 0, 0, 0, 0, 0, 0, 0.7853981633974483, -1.5707963267948966;
  const TaskVector h = ForwardKinematics<double>(p, q);
  // b + (l2 + l3) cos(pi/4) = 0.13 + 0.5 / sqrt(2); z = l1 + lm + 0 (the links cancel).
  EXPECT_NEAR(h[0], 0.13 + 0.5 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(h[0], 0.48355, 5e-6);
  EXPECT_NEAR(h[1], 0.0, 1e-15);
  EXPECT_NEAR(h[2], 0.6, 1e-15);
}

TEST(PlatformDynamics, CompensatedLoopGivesFirstOrderVelocityResponse) {
  ManipulatorParameters p;
  p.platform = PlatformMode::kCompensated;
  MobileManipulator model(p);
  State q = State::Zero();
  q[kU] = 0.3;
  q[kOmega] = -0.2;
  Input U;
  U << 0.5, 0.1, 0, 0, 0;
  const State d = model.Derivative(q, U);
  // Exact cancellation of eq. 9 leaves udot = kv (u_c - u), omegadot = kv (omega_c - omega).
  EXPECT_NEAR(d[kU], 20.0 * (0.5 - 0.3), 1e-12);
  EXPECT_NEAR(d[kOmega], 20.0 * (0.1 + 0.2), 1e-12);
}

TEST(MobileManipulator, RejectsNonPositiveInertiaTerms) {
  ManipulatorParameters p;
  p.B[0] = 0.0;
  EXPECT_THROW(MobileManipulator{p}, std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
