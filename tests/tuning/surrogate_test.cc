// The surrogate's pieces against hand-computed cases, finite differences
// and Monte-Carlo estimates.
#include "cleggtune/common/rng.h"
#include "cleggtune/tuning/surrogate.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <vector>

#include "cleggtune/common/rng.h"
#include "cleggtune/tuning/design.h"

namespace cleggtune::tuning {
namespace {

// Matern 5/2 written out: sf2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r).
double Matern52(double r, double sf2) {
  return sf2 * (1.0 + std::sqrt(5.0) * r + 5.0 / 3.0 * r * r) * std::exp(-std::sqrt(5.0) * r);
}

GpHyperparameters OneDimensional(double length, double sf2, double sn2) {
  GpHyperparameters h;
  h.log_length = {std::log(length)};
  h.log_signal_variance = std::log(sf2);
  h.log_noise_variance = std::log(sn2);
  return h;
}

TEST(GaussianProcess, PosteriorOfTwoPointsMatchesTheTwoByTwoFormulas) {
  // Targets 1 and 3 at x = 0.2, 0.6: standardised by mean 2 and sample
  // standard deviation sqrt 2, so ys = (-1, 1) / sqrt 2.
  const double l = 0.5, sf2 = 1.3, sn2 = 0.01;
  Eigen::MatrixXd x(2, 1);
  x << 0.2, 0.6;
  Eigen::VectorXd y(2);
  y << 1.0, 3.0;
  const GaussianProcess gp(x, y, OneDimensional(l, sf2, sn2));
  const double a = sf2 + sn2, b = Matern52(0.4 / l, sf2);
  const double det = a * a - b * b;
  // K^-1 = [a -b; -b a] / det.
  const double ys0 = -1.0 / std::sqrt(2.0), ys1 = 1.0 / std::sqrt(2.0);
  for (double xs : {0.0, 0.2, 0.35, 0.9}) {
    const double k0 = Matern52(std::abs(xs - 0.2) / l, sf2), k1 = Matern52(std::abs(xs - 0.6) / l, sf2);
    const double w0 = (a * k0 - b * k1) / det, w1 = (-b * k0 + a * k1) / det;  // K^-1 k*
    const double mean = 2.0 + std::sqrt(2.0) * (w0 * ys0 + w1 * ys1);
    const double variance = 2.0 * (sf2 - (w0 * k0 + w1 * k1));
    double m = 0, v = 0;
    gp.Predict(&xs, &m, &v);
    EXPECT_NEAR(m, mean, 1e-12) << "x " << xs;
    EXPECT_NEAR(v, variance, 1e-12) << "x " << xs;
    EXPECT_EQ(gp.PredictMean(&xs), m);  // the same arithmetic, bit for bit
  }
  // log N(ys; 0, K) = -1/2 ys^T K^-1 ys - 1/2 log det K - log 2 pi.
  const double quad = (a * ys0 * ys0 - 2 * b * ys0 * ys1 + a * ys1 * ys1) / det;
  const double lml = -0.5 * quad - 0.5 * std::log(det) - std::log(2 * std::numbers::pi);
  EXPECT_NEAR(gp.log_marginal_likelihood(), lml, 1e-12);
  Eigen::VectorXd ys(2);
  ys << ys0, ys1;
  EXPECT_NEAR(GaussianProcess::LogMarginalLikelihood(x, ys, OneDimensional(l, sf2, sn2)), lml, 1e-12);
}

TEST(GaussianProcess, PosteriorCovarianceIsTheVarianceOnTheDiagonalAndSymmetric) {
  Eigen::MatrixXd x(4, 2);
  x << 0.1, 0.2, 0.8, 0.3, 0.5, 0.9, 0.4, 0.4;
  Eigen::VectorXd y(4);
  y << 0.3, -1.0, 2.0, 0.5;
  GpHyperparameters h = GpHyperparameters::Default(2);
  h.log_length = {std::log(0.4), std::log(0.7)};
  const GaussianProcess gp(x, y, h);
  const double a[2] = {0.3, 0.6}, b[2] = {0.7, 0.1};
  double ma, va, mb, vb;
  Eigen::VectorXd wa, wb;
  gp.Predict(a, &ma, &va, &wa);
  gp.Predict(b, &mb, &vb, &wb);
  EXPECT_NEAR(gp.PosteriorCovariance(a, wa, a, wa), va, 1e-12);
  EXPECT_NEAR(gp.PosteriorCovariance(a, wa, b, wb), gp.PosteriorCovariance(b, wb, a, wa), 1e-15);
  // cov(a, b) = s^2 (k(a, b) - k_a^T K^-1 k_b), K written out with the kernel;
  // s^2 = the sample variance of y.
  Eigen::Matrix4d k;
  Eigen::Vector4d ka, kb;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double xi[2] = {x(i, 0), x(i, 1)}, xj[2] = {x(j, 0), x(j, 1)};
      k(i, j) = GaussianProcess::Kernel(xi, xj, 2, h) + (i == j ? std::exp(h.log_noise_variance) : 0.0);
    }
    const double xi[2] = {x(i, 0), x(i, 1)};
    ka[i] = GaussianProcess::Kernel(xi, a, 2, h);
    kb[i] = GaussianProcess::Kernel(xi, b, 2, h);
  }
  const double mean = y.mean(), s2 = (y.array() - mean).square().sum() / 3.0;
  const double direct = s2 * (GaussianProcess::Kernel(a, b, 2, h) - ka.dot(k.inverse() * kb));
  EXPECT_NEAR(gp.PosteriorCovariance(a, wa, b, wb), direct, 1e-12);
  EXPECT_GT(std::abs(direct), 1e-4);
}

TEST(GaussianProcess, LikelihoodGradientMatchesCentralDifferences) {
  const int d = 3, n = 25;
  const auto design = SobolDesign(n, d, 3);
  Eigen::MatrixXd x(n, d);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) x(i, j) = design[i][j];
    y[i] = std::sin(3 * x(i, 0)) + x(i, 1) * x(i, 2) - 0.5;
  }
  GpHyperparameters h;
  h.log_length = {std::log(0.3), std::log(0.8), std::log(0.15)};
  h.log_signal_variance = std::log(0.7);
  h.log_noise_variance = std::log(3e-3);
  std::vector<double> gradient;
  GaussianProcess::LogMarginalLikelihood(x, y, h, &gradient);
  const std::vector<double> theta = h.Vector();
  ASSERT_EQ(gradient.size(), theta.size());
  for (std::size_t j = 0; j < theta.size(); ++j) {
    // Central differences: error O(step^2 L''') ~ 1e-8 relative here.
    const double step = 1e-5;
    std::vector<double> up = theta, down = theta;
    up[j] += step;
    down[j] -= step;
    const double fd = (GaussianProcess::LogMarginalLikelihood(x, y, GpHyperparameters::FromVector(up)) -
                       GaussianProcess::LogMarginalLikelihood(x, y, GpHyperparameters::FromVector(down))) /
                      (2 * step);
    EXPECT_NEAR(gradient[j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "theta " << j;
  }
}

TEST(GaussianProcess, MaximumLikelihoodFitPredictsASmoothFunction) {
  const int d = 2, n = 40;
  const auto design = SobolDesign(n, d, 5);
  auto f = [](double a, double b) { return std::sin(4 * a) + 0.5 * std::cos(3 * b); };
  Eigen::MatrixXd x(n, d);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = design[i][0];
    x(i, 1) = design[i][1];
    y[i] = f(x(i, 0), x(i, 1));
  }
  const GaussianProcess fitted = GaussianProcess::Fit(x, y);
  const GaussianProcess start(x, y, GpHyperparameters::Default(d));
  EXPECT_GT(fitted.log_marginal_likelihood(), start.log_marginal_likelihood());
  // The same fit twice: bit-identical (a deterministic optimiser).
  const GaussianProcess again = GaussianProcess::Fit(x, y);
  EXPECT_EQ(fitted.hyperparameters().Vector(), again.hyperparameters().Vector());
  double worst = 0.0, covered = 0.0;
  const auto test = SobolDesign(200, d, 11);
  for (const auto& p : test) {
    double m, v;
    fitted.Predict(p.data(), &m, &v);
    const double error = std::abs(m - f(p[0], p[1]));
    worst = std::max(worst, error);
    covered += error <= 3 * std::sqrt(v) + 1e-3 ? 1 : 0;
  }
  EXPECT_LT(worst, 0.05);               // the function spans [-1.5, 1.5]
  EXPECT_GE(covered / test.size(), 0.95);  // the variance is honest
}

// ---- EHVI ----

const std::vector<ObjectivePoint> kFront = {{0.1, 0.8}, {0.4, 0.35}, {0.7, 0.1}};
const ObjectivePoint kReference{1.1, 1.1};

double Hvi(const ObjectivePoint& p) {
  std::vector<ObjectivePoint> with = kFront;
  with.push_back(p);
  return Hypervolume2D(with, kReference) - Hypervolume2D(kFront, kReference);
}

// Monte-Carlo EHVI with standard normal pairs from splitmix64 + Box-Muller;
// returns the mean and its standard error.
std::pair<double, double> MonteCarloEhvi(const PredictiveMarginal& m1, const PredictiveMarginal& m2, int samples) {
  std::uint64_t state = 12345;
  double sum = 0.0, sum2 = 0.0;
  auto sample = [](const PredictiveMarginal& m, double z) {
    const double y = m.mu + m.sigma * z;
    return ((m.log_normal ? std::exp(y) : y) - m.shift) / m.scale;
  };
  for (int i = 0; i < samples; ++i) {
    const double u1 = UniformFromBits(SplitMix64(&state)) + 1e-300, u2 = UniformFromBits(SplitMix64(&state));
    const double r = std::sqrt(-2 * std::log(u1));
    const double z1 = r * std::cos(2 * std::numbers::pi * u2), z2 = r * std::sin(2 * std::numbers::pi * u2);
    const double h = Hvi({sample(m1, z1), sample(m2, z2)});
    sum += h;
    sum2 += h * h;
  }
  const double mean = sum / samples;
  return {mean, std::sqrt((sum2 / samples - mean * mean) / samples)};
}

TEST(ExpectedHypervolumeImprovement, MatchesMonteCarloForGaussianPredictions) {
  for (const auto& [mu1, s1, mu2, s2] : std::vector<std::array<double, 4>>{
           {0.3, 0.2, 0.3, 0.2}, {0.05, 0.05, 0.9, 0.3}, {0.8, 0.4, 0.6, 0.1}, {1.5, 0.3, 1.2, 0.5}}) {
    PredictiveMarginal m1{false, mu1, s1}, m2{false, mu2, s2};
    const auto [mc, se] = MonteCarloEhvi(m1, m2, 100000);
    const double exact = ExpectedHypervolumeImprovement(kFront, kReference, m1, m2);
    EXPECT_NEAR(exact, mc, 4 * se + 1e-12) << mu1 << " " << s1 << " " << mu2 << " " << s2;
    EXPECT_GT(exact, 0.0);
  }
}

TEST(ExpectedHypervolumeImprovement, MatchesMonteCarloForLogNormalPredictionsOnANormalisedScale) {
  // Metrics modelled on a log scale: t = (Y - shift) / scale, ln Y ~ N(mu, s^2).
  for (const auto& [mu1, s1, mu2, s2] : std::vector<std::array<double, 4>>{
           {std::log(0.05), 0.5, std::log(12.0), 0.3}, {std::log(0.02), 0.2, std::log(30.0), 0.8}}) {
    PredictiveMarginal m1{true, mu1, s1, 0.01, 0.5}, m2{true, mu2, s2, 3.0, 60.0};
    const auto [mc, se] = MonteCarloEhvi(m1, m2, 100000);
    const double exact = ExpectedHypervolumeImprovement(kFront, kReference, m1, m2);
    EXPECT_NEAR(exact, mc, 4 * se + 1e-12);
    EXPECT_GT(exact, 1e-4);
  }
}

TEST(ExpectedHypervolumeImprovement, IsTheDeterministicImprovementWhenTheVarianceVanishes) {
  for (const ObjectivePoint& p : std::vector<ObjectivePoint>{{0.2, 0.5}, {0.05, 1.0}, {0.5, 0.5}, {0.9, 0.05}, {-0.2, 1.3}}) {
    PredictiveMarginal m1{false, p[0], 0.0}, m2{false, p[1], 0.0};
    EXPECT_NEAR(ExpectedHypervolumeImprovement(kFront, kReference, m1, m2), Hvi(p), 1e-14) << p[0] << " " << p[1];
  }
  // An empty front: the box between the point and the reference.
  PredictiveMarginal m1{false, 0.5, 0.0}, m2{false, 0.6, 0.0};
  EXPECT_NEAR(ExpectedHypervolumeImprovement({}, kReference, m1, m2), 0.6 * 0.5, 1e-14);
}

TEST(PredictiveMarginal, CdfAndShortfallOfALogNormal) {
  const PredictiveMarginal m{true, std::log(2.0), 0.5, 1.0, 2.0};  // t = (Y - 1) / 2
  EXPECT_NEAR(m.Median(), 0.5, 1e-15);
  EXPECT_NEAR(m.Cdf(0.5), 0.5, 1e-15);
  EXPECT_EQ(m.Cdf(-0.5), 0.0);  // Y > 0 always
  // G(u) = int_{-inf}^{u} F(t) dt: check against the trapezoidal rule.
  const double u = 1.3;
  double integral = 0.0;
  const int steps = 200000;
  const double lo = -0.5, h = (u - lo) / steps;
  for (int i = 0; i < steps; ++i) integral += 0.5 * h * (m.Cdf(lo + i * h) + m.Cdf(lo + (i + 1) * h));
  EXPECT_NEAR(m.ExpectedShortfall(u), integral, 1e-8);
}

}  // namespace
}  // namespace cleggtune::tuning
