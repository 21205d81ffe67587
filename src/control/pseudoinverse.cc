#include "cleggtune/control/pseudoinverse.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cleggtune {
namespace {

// The smallest eigenvalue of the symmetric positive semi-definite 3x3 A, the
// smallest root of p(l) = det(A - l I) = -l^3 + c2 l^2 - c1 l + c0 (c2 the
// trace, c1 the sum of the principal 2x2 minors, c0 the determinant). On
// [0, l_min] p is positive, decreasing and convex (p'' = 2 c2 - 6 l > 0 as
// l_min <= c2 / 3), so Newton's method from l = 0 climbs to l_min without
// overshooting: ~6 iterations on this manipulator's J J^T (at most 16 over
// 1e5 random configurations), 1e-13 relative accuracy where Eigen's
// closed-form (trigonometric) 3x3 solver gives 1e-11, at an eighth of its
// cost; the pseudoinverse is evaluated at every controller sample.
//
// The root's error is p's round-off (~1e-16 c2^3) over |p'(l_min)| =
// (l2 - l_min)(l3 - l_min): when the smallest eigenvalue is (nearly)
// repeated that slope vanishes, the root is ill-conditioned and Newton slow,
// so below |p'| = 1e-4 c2^2 (an error above ~1e-12 c2) the closed-form
// solver answers instead.
double SmallestEigenvalue(const Eigen::Matrix3d& A) {
  const double c2 = A.trace();
  const double c1 = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1) + A(0, 0) * A(2, 2) -
                    A(0, 2) * A(0, 2) + A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2);
  const double c0 = A.determinant();
  if (!(c0 > 0.0)) return 0.0;  // singular (or not finite): the root is at 0
  double l = 0.0;
  for (int it = 0; it < 32; ++it) {
    const double p = ((c2 - l) * l - c1) * l + c0;
    const double dp = (2.0 * c2 - 3.0 * l) * l - c1;
    if (!(-dp >= 1e-4 * c2 * c2)) break;  // (nearly) repeated root
    const double step = -p / dp;
    // Converged when the step reaches round-off of the largest eigenvalue
    // (<= c2); a non-positive step is round-off at the root.
    if (!(step > 4e-16 * c2)) return step > 0.0 ? l + step : l;
    l += step;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(A, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()[0];
}

}  // namespace

Pseudoinverse ComputePseudoinverse(const TaskJacobian& J, double sigma_threshold, double damping) {
  Pseudoinverse out;
  const Eigen::Matrix3d JJt = J * J.transpose();
  // sigma_min(J)^2 is the smallest eigenvalue of the symmetric 3x3 J J^T.
  out.sigma_min = std::sqrt(std::max(0.0, SmallestEigenvalue(JJt)));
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
