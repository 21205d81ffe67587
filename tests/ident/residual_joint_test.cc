// The joint cross-correlation test of the residual analysis
// (residual_analysis.h), which the acceptance rule of `identify` uses: on
// white inputs it is the portmanteau N sum r^2; on a slowly varying input it
// does not count a cluster of correlated lags as many independent ones; an
// input that leads the residual fails it by far.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/ident/residual_analysis.h"

namespace cleggtune {
namespace {

std::vector<double> White(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = z(g);
  return v;
}

// Levels held for `hold` samples (a PRBS-like input, strongly coloured).
std::vector<double> Held(std::size_t n, int hold, std::uint64_t seed) {
  const std::vector<double> w = White(n / hold + 1, seed);
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = w[k / hold] > 0 ? 1.0 : -1.0;
  return v;
}

ResidualSegment Segment(const std::vector<double>& e, const std::vector<double>& u) {
  ResidualSegment s;
  s.e_u = e;
  s.e_omega = e;
  s.u_ref = u;
  s.omega_ref = u;
  return s;
}

TEST(JointCrossCorrelation, OnWhiteSeriesItIsThePortmanteauOfAllLags) {
  const std::size_t n = 4000;
  const ResidualAnalysis a = AnalyseResiduals({Segment(White(n, 1), White(n, 2))}, 25, 0.02);
  const CorrelationCurve& c = a.cross[0][0];
  EXPECT_EQ(c.joint_dof, 51);
  double q = 0.0;
  for (double r : c.r) q += r * r;
  q *= static_cast<double>(n);
  EXPECT_NEAR(c.joint_statistic, q, 0.1 * q);
  EXPECT_NEAR(c.joint_limit, ChiSquareQuantile(51, kZJointFamily99), 1e-12);
  EXPECT_GT(c.joint_limit, ChiSquare99(51));
  EXPECT_TRUE(c.joint_pass);
  EXPECT_TRUE(a.independent_joint);
}

TEST(JointCrossCorrelation, ASlowInputWithIndependentResidualsPassesAndOneThatLeadsFails) {
  const std::size_t n = 3000;
  const std::vector<double> u = Held(n, 25, 3);  // levels held for 25 samples
  const std::vector<double> noise = White(n, 4);
  // Independent residuals pass; the slow input leaves fewer degrees of
  // freedom than lags (its neighbouring lags say nearly the same).
  const ResidualAnalysis independent = AnalyseResiduals({Segment(noise, u)}, 25, 0.02);
  EXPECT_LT(independent.cross[0][0].joint_dof, 51);
  EXPECT_GT(independent.cross[0][0].joint_dof, 0);
  EXPECT_TRUE(independent.cross[0][0].joint_pass) << independent.verdict;
  // Residuals that follow the input 3 samples later (a timing error).
  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) e[k] = noise[k] + 0.3 * (k >= 3 ? u[k - 3] : 0.0);
  const ResidualAnalysis timing = AnalyseResiduals({Segment(e, u)}, 25, 0.02);
  EXPECT_FALSE(timing.cross[0][0].joint_pass);
  EXPECT_GT(timing.cross[0][0].joint_statistic, 3 * timing.cross[0][0].joint_limit);
  EXPECT_FALSE(timing.independent_joint);
}

TEST(JointCrossCorrelation, TheChiSquareQuantileIsWilsonHilferty) {
  EXPECT_NEAR(ChiSquareQuantile(25, 2.3263478740408408), ChiSquare99(25), 1e-12);
  EXPECT_NEAR(ChiSquare99(25), 44.314, 0.25);             // tables: 44.314
  EXPECT_NEAR(ChiSquareQuantile(10, kZJointFamily99), 27.112, 0.2);  // chi^2_0.9975(10) = 27.112
  EXPECT_NEAR(ChiSquareQuantile(14, kZJointFamily99), 33.426, 0.2);  // chi^2_0.9975(14) = 33.426
}

}  // namespace
}  // namespace cleggtune
