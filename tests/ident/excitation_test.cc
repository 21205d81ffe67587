// The open-loop platform simulation (RK4 of eq. 9 under held inputs) and the
// excitation generator of `cleggtune excite`.
#include "cleggtune/ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "cleggtune/ident/platform_simulation.h"

namespace cleggtune {
namespace {

constexpr std::array<double, 6> kPaperB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};

double Rms(const std::vector<double>& y) {
  double s = 0.0;
  for (double v : y) s += v * v;
  return std::sqrt(s / y.size());
}

// With B3 = B5 = 0, eq. 9 is two decoupled first-order lags; under a held
// input the exact solution over an interval of length h is
// x(h) = x_ss + (x(0) - x_ss) exp(-h B4 / B1), x_ss = u_r / B4.
TEST(SimulatePlatform, MatchesTheClosedFormSolutionOfTheLinearCase) {
  std::array<double, 6> B = kPaperB;
  B[2] = 0.0;
  B[4] = 0.0;
  ExcitationConfig c;
  c.B = B;
  c.duration = 10.0;
  c.jitter = 0.004;  // irregular intervals too
  c.u_noise_std = c.omega_noise_std = 0.0;
  const ExcitationResult r = GenerateExcitation(c);
  const PlatformLog& log = r.log;
  double u = c.u0, w = c.omega0, worst = 0.0;
  for (std::size_t k = 0; k + 1 < log.size(); ++k) {
    const double h = log.t[k + 1] - log.t[k];
    const double uss = log.command.u_ref[k] / B[3], wss = log.command.omega_ref[k] / B[5];
    u = uss + (u - uss) * std::exp(-h * B[3] / B[0]);
    w = wss + (w - wss) * std::exp(-h * B[5] / B[1]);
    worst = std::max({worst, std::abs(u - r.u_true[k + 1]), std::abs(w - r.omega_true[k + 1])});
  }
  // RK4 with h = 0.5 ms against tau ~ 0.23 s: (h / tau)^4 / 120 ~ 1e-13.
  EXPECT_LT(worst, 1e-12);
}

TEST(SimulatePlatform, IsFourthOrderInTheStepForTheNonlinearModel) {
  ExcitationConfig c;
  c.B = {0.2604, 0.2509, -0.05, 0.9965, 0.1, 1.0768};  // strong nonlinear terms
  c.duration = 5.0;
  const ExcitationResult ref = GenerateExcitation(c);  // 20 substeps per sample
  auto error_with_step = [&](double max_step) {
    double worst = 0.0;
    SimulatePlatform<double, double>(c.B.data(), 0.0, 0.0, ref.log, ref.log.size(), InputHold::kZeroOrderHold,
                                     max_step, [&](std::size_t k, double u, double w) {
                                       worst = std::max({worst, std::abs(u - ref.u_true[k]),
                                                         std::abs(w - ref.omega_true[k])});
                                     });
    return worst;
  };
  const double e1 = error_with_step(0.01), e2 = error_with_step(0.005);
  EXPECT_GT(e1, 1e-12);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3);
}

TEST(SimulatePlatform, LinearHoldIntegratesARampInput) {
  // u_ref(t) = t on one interval, B3 = B5 = 0: B1 udot + B4 u = t has the
  // exact solution u = t/B4 - B1/B4^2 (1 - exp(-B4 t / B1)) from u(0) = 0.
  const PlatformLog log = SingleRateLog({0.0, 0.5}, {0.0, 0.5}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0});
  const double B[6] = {0.26, 0.25, 0.0, 1.0, 0.0, 1.0};
  double u_end = 0.0;
  SimulatePlatform<double, double>(B, 0.0, 0.0, log, 2, InputHold::kLinear, 0.001,
                                   [&](std::size_t k, double u, double) { if (k == 1) u_end = u; });
  const double t = 0.5;
  EXPECT_NEAR(u_end, t / B[3] - B[0] / (B[3] * B[3]) * (1 - std::exp(-B[3] * t / B[0])), 1e-12);
}

TEST(SimulatePlatform, StopsWhenTheStateIsNotFinite) {
  const PlatformLog log = SingleRateLog({0, 0.01, 0.02, 0.03}, {0, 0, 0, 0}, {1, 1, 1, 1}, {0, 0, 0, 0}, {0, 0, 0, 0});
  const double B[6] = {1e-300, 0.25, 1e300, 1.0, 0.0, 1.0};
  int visited = 0;
  const bool finite = SimulatePlatform<double, double>(B, 0.0, 1.0, log, 4, InputHold::kZeroOrderHold, 0.01,
                                                       [&](std::size_t, double, double) { ++visited; });
  EXPECT_FALSE(finite);
  EXPECT_EQ(visited, 1);
}

TEST(Prbs, HasMaximumLengthPeriodForEveryOrder) {
  for (int order = 2; order <= 16; ++order) {
    const std::size_t period = (std::size_t{1} << order) - 1;
    const std::vector<int> bits = PrbsBits(order, 2 * period + order, 7);
    // Period exactly 2^n - 1: the sequence repeats, and no shorter period
    // (a maximum-length sequence has 2^(n-1) ones per period).
    for (std::size_t i = 0; i < period + order; ++i) ASSERT_EQ(bits[i], bits[i + period]) << order;
    const int ones = std::count(bits.begin(), bits.begin() + period, 1);
    EXPECT_EQ(ones, 1 << (order - 1)) << "order " << order;
  }
}

TEST(ExcitationSignal, ShapesHaveTheirAmplitudeOffsetAndPeriod) {
  std::vector<double> t;
  for (int k = 0; k < 2000; ++k) t.push_back(k * 0.01);
  ExcitationSignal s;
  s.type = SignalType::kMultisine;
  s.amplitude = 0.4;
  s.offset = 0.1;
  const std::vector<double> m = SampleSignal(s, t, 1);
  double peak = 0.0;
  for (double v : m) peak = std::max(peak, std::abs(v - 0.1));
  EXPECT_NEAR(peak, 0.4, 1e-12);  // peak-normalised

  s.type = SignalType::kPrbs;
  s.period = 0.25;
  const std::vector<double> p = SampleSignal(s, t, 3);
  std::set<double> levels(p.begin(), p.end());
  EXPECT_EQ(levels, (std::set<double>{0.1 - 0.4, 0.1 + 0.4}));
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (p[k] != p[k - 1]) {
      const double boundary = t[k] / 0.25;
      EXPECT_NEAR(boundary, std::round(boundary), 1e-9) << "switches only at bit boundaries";
    }
  }

  s.type = SignalType::kSteps;
  s.period = 1.0;
  const std::vector<double> st = SampleSignal(s, t, 5);
  for (double v : st) EXPECT_LE(std::abs(v - 0.1), 0.4);
  EXPECT_EQ(st[150], st[199]);
  EXPECT_NE(st[150], st[250]);
  EXPECT_EQ(SampleSignal(s, t, 5), st) << "seeded";
  EXPECT_NE(SampleSignal(s, t, 6), st);
}

TEST(GenerateExcitation, JitteredTimeStaysStrictlyIncreasingAndNearTheGrid) {
  ExcitationConfig c;
  c.duration = 20;
  c.sample_time = 0.01;
  c.jitter = 0.0049;
  const ExcitationResult r = GenerateExcitation(c);
  ASSERT_EQ(r.log.size(), 2000u);
  EXPECT_EQ(r.log.t[0], 0.0);
  double max_dev = 0.0;
  for (std::size_t k = 1; k < r.log.size(); ++k) {
    ASSERT_GT(r.log.t[k], r.log.t[k - 1]);
    max_dev = std::max(max_dev, std::abs(r.log.t[k] - k * 0.01));
  }
  EXPECT_LE(max_dev, 0.0049);
  EXPECT_GT(max_dev, 0.004);
}

TEST(GenerateExcitation, RelativeNoiseHasTheRequestedStdAndIsSeeded) {
  ExcitationConfig c;
  c.duration = 100;
  c.relative_noise = true;
  c.u_noise_std = 0.01;
  c.omega_noise_std = 0.02;
  const ExcitationResult r = GenerateExcitation(c);
  EXPECT_DOUBLE_EQ(r.u_noise_std, 0.01 * Rms(r.u_true));
  EXPECT_DOUBLE_EQ(r.omega_noise_std, 0.02 * Rms(r.omega_true));
  std::vector<double> nu, nw;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    nu.push_back(r.log.u[k] - r.u_true[k]);
    nw.push_back(r.log.omega[k] - r.omega_true[k]);
  }
  // 10000 samples: the sample std is within ~3 / sqrt(2 N) = 2 % of sigma.
  EXPECT_NEAR(Rms(nu) / r.u_noise_std, 1.0, 0.02);
  EXPECT_NEAR(Rms(nw) / r.omega_noise_std, 1.0, 0.02);
  const ExcitationResult again = GenerateExcitation(c);
  EXPECT_EQ(again.log.u, r.log.u);
  c.noise_seed = 99;
  EXPECT_NE(GenerateExcitation(c).log.u, r.log.u);
}

TEST(GenerateExcitation, ReplacesTheRequestedFractionBySizedOutliers) {
  ExcitationConfig c;
  c.duration = 50;
  c.outlier_fraction = 0.02;
  c.outlier_amplitude = 0.3;
  const ExcitationResult r = GenerateExcitation(c);
  EXPECT_EQ(r.outliers, 200u);  // 2 % of 5000, per output
  int off_u = 0;
  for (std::size_t k = 0; k < r.log.size(); ++k) {
    const double d = std::abs(r.log.u[k] - r.u_true[k]);
    if (d > 0) {
      ++off_u;
      EXPECT_GE(d, 0.15 - 1e-12);
      EXPECT_LE(d, 0.3 + 1e-12);
    }
  }
  EXPECT_EQ(off_u, 100);
}

TEST(ExcitationConfig, RejectsBadValuesWithTheirNames) {
  ExcitationConfig c;
  std::string error;
  c.jitter = 0.006;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("jitter"), std::string::npos) << error;
  c = ExcitationConfig();
  c.B[1] = 0.0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("B2"), std::string::npos) << error;
  c = ExcitationConfig();
  c.u_ref.f_max = 60.0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("Nyquist"), std::string::npos) << error;
  EXPECT_THROW(GenerateExcitation(c), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
