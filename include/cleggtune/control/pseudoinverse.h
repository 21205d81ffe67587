// Jacobian pseudoinverse (paper eq. 12) with a damped least-squares fallback
// near singular configurations (SPEC §2, a choice).
#pragma once

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

struct Pseudoinverse {
  Eigen::Matrix<double, kInputSize, kTaskSize> matrix;  // J+ (5x3)
  double sigma_min = 0.0;  // smallest singular value of J
  bool damped = false;     // true when the damped fallback was used
};

// J+ = J^T (J J^T)^-1 when sigma_min(J) >= sigma_threshold, else
// J^T (J J^T + mu^2 I)^-1 with mu = damping.
Pseudoinverse ComputePseudoinverse(const TaskJacobian& J, double sigma_threshold, double damping);

}  // namespace cleggtune
