// Equation-error least squares and the Savitzky-Golay differentiator.
#include "cleggtune/ident/equation_error.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cleggtune/ident/excitation.h"
#include "cleggtune/model/kinematics.h"

namespace cleggtune {
namespace {

constexpr std::array<double, 6> kPaperB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};

// Rows from states and inputs with the exact derivatives of eq. 9.
EquationErrorData ExactData(const std::array<double, 6>& B, int n, std::uint64_t seed) {
  Random rng(seed);
  EquationErrorData d;
  for (int k = 0; k < n; ++k) {
    const double u = 1.5 * rng.Uniform() - 0.5, w = 3.0 * rng.Uniform() - 1.5;
    const double ur = 2.0 * rng.Uniform() - 1.0, wr = 4.0 * rng.Uniform() - 2.0;
    const Eigen::Vector2d dx = PlatformDynamics<double, double>(B.data(), u, w, ur, wr);
    d.u.push_back(u);
    d.omega.push_back(w);
    d.udot.push_back(dx[0]);
    d.omegadot.push_back(dx[1]);
    d.u_ref.push_back(ur);
    d.omega_ref.push_back(wr);
  }
  return d;
}

TEST(EquationError, RecoversBExactlyFromExactDerivatives) {
  const EquationErrorResult r = FitEquationError(ExactData(kPaperB, 500, 1));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.B[i], kPaperB[i], 1e-8 * std::abs(kPaperB[i])) << "B" << i + 1;
  }
  EXPECT_LT(r.rms_residual_u, 1e-13);
  EXPECT_LT(r.rms_residual_omega, 1e-13);
  EXPECT_LT(r.condition_u, 10.0);
  EXPECT_EQ(r.rows, 500u);
}

TEST(EquationError, FixedParametersKeepTheirValueAndTheRestIsExact) {
  std::array<bool, 6> fixed{};
  std::array<double, 6> value{};
  fixed[2] = true;  // B3
  value[2] = kPaperB[2];
  fixed[4] = true;  // B5 at a wrong value: the others absorb it, B5 stays put
  value[4] = 0.0;
  const EquationErrorData d = ExactData(kPaperB, 300, 2);
  const EquationErrorResult r = FitEquationError(d, fixed, value);
  EXPECT_EQ(r.B[2], kPaperB[2]);
  EXPECT_EQ(r.B[4], 0.0);
  EXPECT_NEAR(r.B[0], kPaperB[0], 1e-10);
  EXPECT_NEAR(r.B[3], kPaperB[3], 1e-10);
}

TEST(EquationError, ReportsRankDeficiencyAsInfiniteCondition) {
  EquationErrorData d = ExactData(kPaperB, 50, 3);
  for (double& w : d.omega) w = 0.0;  // no turning: B3, B5, B6 terms vanish
  const EquationErrorResult r = FitEquationError(d);
  EXPECT_TRUE(std::isinf(r.condition_omega) || r.condition_omega > 1e12);
  EXPECT_TRUE(std::isfinite(r.B[0]));
}

TEST(EquationError, FewerRowsThanParametersThrows) {
  EXPECT_THROW(FitEquationError(ExactData(kPaperB, 2, 4)), std::invalid_argument);
}

TEST(SavitzkyGolay, IsExactForPolynomialsOnAnIrregularGrid) {
  Random rng(5);
  std::vector<double> t, y;
  double tk = 0.0;
  for (int k = 0; k < 40; ++k) {
    tk += 0.005 + 0.01 * rng.Uniform();
    t.push_back(tk);
    y.push_back(1.0 - 2.0 * tk + 3.0 * tk * tk);
  }
  for (double tau : {t[0], 0.5 * (t[10] + t[11]), t[39]}) {
    for (std::ptrdiff_t first : {-3, 8, 35}) {  // clamped into range at both ends
      const SmoothedValue s = LocalPolynomialFit(t, y, tau, first, 10, 2);
      EXPECT_NEAR(s.value, 1.0 - 2.0 * tau + 3.0 * tau * tau, 1e-11);
      EXPECT_NEAR(s.derivative, -2.0 + 6.0 * tau, 1e-9);
    }
  }
}

TEST(EquationError, StartFromASmoothNoiseFreeLogIsClose) {
  ExcitationConfig c;
  c.duration = 30;
  c.u_ref.f_max = 0.5;  // smooth inputs: the smoothing differentiator is accurate
  c.omega_ref.type = SignalType::kMultisine;
  c.omega_ref.f_max = 0.5;
  const ExcitationResult r = GenerateExcitation(c);
  const EquationErrorData d = EquationErrorDataFromLog(r.log, r.log.size(), InputHold::kZeroOrderHold, {});
  EXPECT_EQ(d.size(), r.log.size() - 1);
  const EquationErrorResult e = FitEquationError(d);
  // The held input jumps at every sample, so the local polynomial smooths a
  // kink: a few per cent, enough for a start.
  for (int i : {0, 1, 3, 5}) EXPECT_NEAR(e.B[i], c.B[i], 0.05 * c.B[i]) << "B" << i + 1;
}

}  // namespace
}  // namespace cleggtune
