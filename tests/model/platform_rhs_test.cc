// The platform's one right-hand side (model/platform_rhs.h): its analytic
// Jacobian against central differences of the same function, for every
// platform mode, and the forms the integrators and the identification use
// against each other bit for bit.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cleggtune/model/kinematics.h"
#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/model/platform_rhs.h"

namespace cleggtune {
namespace {

// Checks PlatformJacobian(p) at z against central differences of
// PlatformDerivative(p) and returns the largest scaled error.
double JacobianError(const PlatformCoefficients& p, const double* z, double u_c, double w_c) {
  double J[25];
  PlatformJacobian(p, z, u_c, w_c, J);
  const double h = 1e-6;
  double worst = 0.0;
  for (int col = 0; col < kPlatformSize; ++col) {
    double zp[kPlatformSize], zm[kPlatformSize], fp[kPlatformSize], fm[kPlatformSize];
    std::copy(z, z + kPlatformSize, zp);
    std::copy(z, z + kPlatformSize, zm);
    zp[col] += h;
    zm[col] -= h;
    PlatformDerivative(p, zp, u_c, w_c, fp);
    PlatformDerivative(p, zm, u_c, w_c, fm);
    for (int row = 0; row < kPlatformSize; ++row) {
      const double fd = (fp[row] - fm[row]) / (2 * h);
      // Central differences: h^2 |f'''| ~ 1e-11 truncation, eps |f| / h
      // ~ 1e-10 rounding (|f| <= ~100 here: kv = 20, B2 = 0.2).
      worst = std::max(worst, std::abs(J[5 * col + row] - fd) / (1.0 + std::abs(fd)));
    }
  }
  return worst;
}

ManipulatorParameters Plant(PlatformMode mode) {
  ManipulatorParameters p;
  p.platform = mode;
  p.B = {0.3, 0.2, -0.05, 0.9, 0.04, 1.1};
  return p;
}

TEST(PlatformRhs, JacobianMatchesCentralDifferencesInEveryMode) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kKinematic, PlatformMode::kCompensated}) {
    const PlatformCoefficients p = PlatformCoefficients::Of(Plant(mode));
    for (int trial = 0; trial < 30; ++trial) {
      double z[kPlatformSize];
      for (double& v : z) v = 2.0 * uni(rng);
      z[2] = 3.2 * uni(rng);  // every quadrant of psi
      EXPECT_LT(JacobianError(p, z, uni(rng), uni(rng)), 1e-7) << ToString(mode) << " trial " << trial;
    }
  }
}

// With plant.nominal_B the compensated inner loop cancels eq. 9 with
// another B than the plant's: the Jacobian's other branch.
TEST(PlatformRhs, JacobianMatchesCentralDifferencesWithAMismatchedInnerLoop) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  ManipulatorParameters plant = Plant(PlatformMode::kCompensated);
  plant.nominal_B = std::array<double, 6>{0.25, 0.26, 0.01, 1.2, -0.02, 0.8};
  const PlatformCoefficients p = PlatformCoefficients::Of(plant);
  EXPECT_TRUE(p.nominal);
  for (int trial = 0; trial < 30; ++trial) {
    double z[kPlatformSize];
    for (double& v : z) v = 2.0 * uni(rng);
    const double u_c = uni(rng), w_c = uni(rng);
    EXPECT_LT(JacobianError(p, z, u_c, w_c), 1e-7) << "trial " << trial;
    double J[25];
    PlatformJacobian(p, z, u_c, w_c, J);
    // A mismatch changes the velocity dynamics (d u' / d u = -kv without one).
    EXPECT_NE(J[5 * 3 + 3], -p.kv);
  }
}

// nominal_B = B is the plant's own inner loop: the same derivative, and
// then u' = kv (u_c - u), omega' = kv (omega_c - omega).
TEST(PlatformRhs, TheOwnInnerLoopGivesFirstOrderVelocityResponses) {
  ManipulatorParameters own = Plant(PlatformMode::kCompensated);
  ManipulatorParameters same = own;
  same.nominal_B = own.B;
  const double z[kPlatformSize] = {0.1, -0.2, 0.7, 0.3, -0.2};
  double f_own[kPlatformSize], f_same[kPlatformSize];
  PlatformDerivative(PlatformCoefficients::Of(own), z, 0.5, 0.1, f_own);
  PlatformDerivative(PlatformCoefficients::Of(same), z, 0.5, 0.1, f_same);
  for (int i = 0; i < kPlatformSize; ++i) EXPECT_EQ(f_own[i], f_same[i]) << i;
  EXPECT_NEAR(f_own[3], own.velocity_loop_gain * (0.5 - 0.3), 1e-12);
  EXPECT_NEAR(f_own[4], own.velocity_loop_gain * (0.1 + 0.2), 1e-12);
}

// The model's 8-state derivative, the 5-state one and the identification's
// eq. 9 (PlatformDynamics) are the same arithmetic, bit for bit.
TEST(PlatformRhs, ModelAndIdentificationFormsAgreeBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kKinematic, PlatformMode::kCompensated}) {
    const ManipulatorParameters plant = Plant(mode);
    const MobileManipulator model(plant);
    for (int trial = 0; trial < 20; ++trial) {
      State q;
      for (int i = 0; i < kStateSize; ++i) q[i] = 2.0 * uni(rng);
      Input U;
      for (int i = 0; i < kInputSize; ++i) U[i] = uni(rng);
      double f[kPlatformSize];
      PlatformDerivative(model.platform(), q.data(), U[0], U[1], f);
      const State d = model.Derivative(q, U);
      for (int i = 0; i < kPlatformSize; ++i) EXPECT_EQ(d[i], f[i]) << ToString(mode) << " " << i;
      for (int i = 0; i < 3; ++i) EXPECT_EQ(d[kTheta1 + i], U[2 + i]);
      if (mode == PlatformMode::kDynamic) {
        const Eigen::Vector2d ident = PlatformDynamics<double, double>(plant.B.data(), q[kU], q[kOmega], U[0], U[1]);
        EXPECT_EQ(ident[0], f[3]);
        EXPECT_EQ(ident[1], f[4]);
      }
    }
  }
}

}  // namespace
}  // namespace cleggtune
