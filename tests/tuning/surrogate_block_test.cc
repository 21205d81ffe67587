// The surrogate's cost-saving paths (issue 24): the blocked prediction and the
// hyperparameter fit without a posterior give what the one-point paths give.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

#include "cleggtune/common/rng.h"
#include "cleggtune/tuning/surrogate.h"

namespace cleggtune::tuning {
namespace {

// n points in [0, 1]^d and a smooth target with a little roughness.
void Sample(int n, int d, std::uint64_t seed, Eigen::MatrixXd* x, Eigen::VectorXd* y) {
  std::uint64_t state = seed;
  x->resize(n, d);
  y->resize(n);
  for (int i = 0; i < n; ++i) {
    double f = 0.0;
    for (int j = 0; j < d; ++j) {
      (*x)(i, j) = UniformFromBits(SplitMix64(&state));
      f += std::sin(3.0 * (*x)(i, j) + j) * (j + 1);
    }
    (*y)[i] = f + 0.01 * UniformFromBits(SplitMix64(&state));
  }
}

TEST(GaussianProcessBlock, PredictBlockEqualsPredictPointByPoint) {
  Eigen::MatrixXd x, q;
  Eigen::VectorXd y, unused;
  Sample(300, 4, 7, &x, &y);  // the training set's size cap
  Sample(150, 4, 11, &q, &unused);
  GpHyperparameters h = GpHyperparameters::Default(4);
  h.log_length = {std::log(0.4), std::log(0.25), std::log(0.6), std::log(1.5)};
  const GaussianProcess gp(x, y, h);
  const Eigen::MatrixXd points = q.transpose();  // d x c
  Eigen::VectorXd mean, variance;
  Eigen::MatrixXd v;
  gp.PredictBlock(points, &mean, &variance, &v);
  ASSERT_EQ(mean.size(), 150);
  ASSERT_EQ(v.rows(), 300);
  ASSERT_EQ(v.cols(), 150);
  for (Eigen::Index j = 0; j < points.cols(); ++j) {
    double m = 0.0, s2 = 0.0;
    Eigen::VectorXd w;
    gp.Predict(points.col(j).data(), &m, &s2, &w);
    EXPECT_NEAR(mean[j], m, 1e-12 * std::max(1.0, std::abs(m))) << j;
    EXPECT_EQ(mean[j], gp.PredictMean(points.col(j).data())) << j;  // the same sum
    EXPECT_NEAR(variance[j], s2, 1e-12) << j;
    EXPECT_LT((v.col(j) - w).lpNorm<Eigen::Infinity>(), 1e-12) << j;
    // The covariance of two columns from the block equals the vector form's.
    const Eigen::Index other = (j + 37) % points.cols();
    Eigen::VectorXd wo;
    double mo = 0.0, so = 0.0;
    gp.Predict(points.col(other).data(), &mo, &so, &wo);
    EXPECT_NEAR(gp.PosteriorCovariance(points.col(j).data(), v.col(j).data(), points.col(other).data(),
                                       v.col(other).data()),
                gp.PosteriorCovariance(points.col(j).data(), w, points.col(other).data(), wo), 1e-12);
  }
}

TEST(GaussianProcessBlock, ABlockPredictsTheSameWhateverElseItHolds) {
  // A distributed search predicts fixed blocks on whichever rank: a column's
  // values must not depend on where it ran, only on the block (same block,
  // same bits), and agree across block sizes to rounding.
  Eigen::MatrixXd x, q;
  Eigen::VectorXd y, unused;
  Sample(120, 3, 3, &x, &y);
  Sample(64, 3, 5, &q, &unused);
  const GaussianProcess gp = GaussianProcess::Fit(x, y);
  const Eigen::MatrixXd points = q.transpose();
  Eigen::VectorXd m1, v1, m2, v2;
  gp.PredictBlock(points, &m1, &v1);
  gp.PredictBlock(points, &m2, &v2);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(v1, v2);
  Eigen::VectorXd mh, vh;
  gp.PredictBlock(points.leftCols(17), &mh, &vh);
  for (Eigen::Index j = 0; j < 17; ++j) {
    EXPECT_EQ(mh[j], m1[j]);
    EXPECT_NEAR(vh[j], v1[j], 1e-12);
  }
}

TEST(GaussianProcessBlock, AnEmptyModelPredictsItsPrior) {
  const GaussianProcess gp(Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), GpHyperparameters::Default(2));
  Eigen::MatrixXd points(2, 3);
  points.setConstant(0.5);
  Eigen::VectorXd mean, variance;
  Eigen::MatrixXd v;
  gp.PredictBlock(points, &mean, &variance, &v);
  ASSERT_EQ(mean.size(), 3);
  EXPECT_EQ(mean[0], 0.0);
  EXPECT_EQ(variance[2], 1.0);
  EXPECT_EQ(v.rows(), 0);
}

TEST(GaussianProcessBlock, FitHyperparametersAreFitsHyperparametersBitForBit) {
  // A distributed search sends FitHyperparameters' result and every rank
  // builds the posterior: the model must be Fit's.
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  Sample(80, 4, 9, &x, &y);
  GpHyperparameters warm = GpHyperparameters::Default(4);
  warm.log_length = {-1.0, -0.5, 0.0, 0.5};
  for (const GpHyperparameters* start : std::vector<const GpHyperparameters*>{nullptr, &warm}) {
    const GaussianProcess fitted = GaussianProcess::Fit(x, y, GpFitOptions{}, start);
    const GpHyperparameters h = GaussianProcess::FitHyperparameters(x, y, GpFitOptions{}, start);
    EXPECT_EQ(h.Vector(), fitted.hyperparameters().Vector());
    const GaussianProcess built(x, y, h);
    const double point[4] = {0.3, 0.6, 0.1, 0.9};
    double m1 = 0, v1 = 0, m2 = 0, v2 = 0;
    fitted.Predict(point, &m1, &v1);
    built.Predict(point, &m2, &v2);
    EXPECT_EQ(m1, m2);
    EXPECT_EQ(v1, v2);
  }
}

}  // namespace
}  // namespace cleggtune::tuning
