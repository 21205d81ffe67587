#include <cmath>
#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/model/kinematics.h"

namespace cleggtune {
namespace {

TEST(Pseudoinverse, IsARightInverseAwayFromSingularities) {
  ManipulatorParameters p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-3, 3);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    State q = State::Zero();
    q[kPsi] = angle(rng);
    q[kTheta1] = angle(rng);
    q[kTheta2] = angle(rng);
    q[kTheta3] = angle(rng);
    const TaskJacobian J = EndEffectorJacobian<double>(p, q);
    const Pseudoinverse pinv = ComputePseudoinverse(J, 1e-3, 1e-2);
    if (pinv.damped) continue;
    ++checked;
    // J J+ = I to round-off amplified by the condition number of J J^T.
    const double tol = 1e-12 / (pinv.sigma_min * pinv.sigma_min);
    EXPECT_LT((J * pinv.matrix - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), tol);
    // Moore-Penrose conditions: J+ J J+ = J+ and J+ J symmetric.
    EXPECT_LT((pinv.matrix * J * pinv.matrix - pinv.matrix).cwiseAbs().maxCoeff(), tol * 10);
    const Eigen::Matrix<double, 5, 5> P = pinv.matrix * J;
    EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), tol * 10);
  }
  EXPECT_GT(checked, 150);
}

TEST(Pseudoinverse, SigmaMinEqualsSmallestSingularValue) {
  TaskJacobian J;
  J << 1, 2, 0, 0, 1, 0, 1, 3, 0, 0, 0, 0, 1, 1, 2;
  Eigen::JacobiSVD<TaskJacobian> svd(J);
  EXPECT_NEAR(ComputePseudoinverse(J, 1e-3, 1e-2).sigma_min, svd.singularValues()[2], 1e-12);
}

// sigma_min^2 is found by Newton's method on det(J J^T - l I); check it
// against the SVD for random J of every conditioning and for repeated
// smallest singular values (a double root converges linearly, a triple one
// falls back to the closed-form solver).
TEST(Pseudoinverse, SigmaMinMatchesTheSvdIncludingRepeatedSingularValues) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    TaskJacobian J;
    for (int i = 0; i < J.size(); ++i) J.data()[i] = normal(rng);
    // Shrink one direction by up to 1e-4 so that sigma_min spans 4 decades.
    J.row(trial % 3) *= std::pow(10.0, -4.0 * (trial % 7) / 6.0);
    Eigen::JacobiSVD<TaskJacobian> svd(J);
    const double expected = svd.singularValues()[2];
    EXPECT_NEAR(ComputePseudoinverse(J, 0.0, 1e-2).sigma_min, expected,
                1e-10 * expected + 1e-15 * svd.singularValues()[0])
        << "trial " << trial;
  }
  for (const Eigen::Vector3d& s : {Eigen::Vector3d(1.0, 0.5, 0.5), Eigen::Vector3d(0.3, 0.3, 0.3),
                                   Eigen::Vector3d(2.0, 2.0, 1e-3)}) {
    TaskJacobian J = TaskJacobian::Zero();
    for (int i = 0; i < 3; ++i) J(i, i + 2) = s[i];
    EXPECT_NEAR(ComputePseudoinverse(J, 0.0, 1e-2).sigma_min, s.minCoeff(), 1e-12)
        << s.transpose();
  }
  TaskJacobian rank2 = TaskJacobian::Zero();
  rank2(0, 0) = 1.0;
  rank2(1, 1) = 1.0;
  EXPECT_EQ(ComputePseudoinverse(rank2, 1e-3, 1e-2).sigma_min, 0.0);
}

TEST(Pseudoinverse, DampedFallbackEngagesOnlyBelowSigmaMin) {
  // A Jacobian with a prescribed smallest singular value s: J = diag(1, 1, s) [I 0].
  for (double s : {1e-1, 2e-3, 1.0001e-3, 0.9999e-3, 1e-4, 0.0}) {
    TaskJacobian J = TaskJacobian::Zero();
    J(0, 0) = 1.0;
    J(1, 1) = 1.0;
    J(2, 2) = s;
    const Pseudoinverse pinv = ComputePseudoinverse(J, 1e-3, 1e-2);
    EXPECT_EQ(pinv.damped, s < 1e-3) << "s = " << s;
    const double expected = pinv.damped ? s / (s * s + 1e-4) : 1.0 / s;
    EXPECT_NEAR(pinv.matrix(2, 2), expected, 1e-9 * std::max(1.0, expected)) << "s = " << s;
  }
}

}  // namespace
}  // namespace cleggtune
