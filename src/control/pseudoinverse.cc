#include "cleggtune/control/pseudoinverse.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cleggtune {

Pseudoinverse ComputePseudoinverse(const TaskJacobian& J, double sigma_threshold, double damping) {
  Pseudoinverse out;
  const Eigen::Matrix3d JJt = J * J.transpose();
  // sigma_min(J)^2 is the smallest eigenvalue of the symmetric 3x3 J J^T; the
  // closed-form 3x3 solver is far cheaper than an SVD of J.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(JJt, Eigen::EigenvaluesOnly);
  out.sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  if (out.sigma_min >= sigma_threshold) {
    // eq. 12: J+ = J^T (J J^T)^-1
    out.matrix = J.transpose() * JJt.inverse();
  } else {
    // damped least squares: J^T (J J^T + mu^2 I)^-1
    out.damped = true;
    out.matrix = J.transpose() * (JJt + damping * damping * Eigen::Matrix3d::Identity()).inverse();
  }
  return out;
}

}  // namespace cleggtune
