// The mobile-manipulator plant (paper eq. 10): dynamic differential-drive
// platform carrying a kinematic 3-DOF arm. The model is const and shared by
// any number of concurrent runs; it holds no per-run state.
#pragma once

#include <Eigen/Core>

#include "cleggtune/model/kinematics.h"
#include "cleggtune/model/parameters.h"
#include "cleggtune/model/platform_rhs.h"

namespace cleggtune {

class MobileManipulator {
 public:
  // Throws std::invalid_argument when `params.IsValid()` fails.
  explicit MobileManipulator(const ManipulatorParameters& params);

  const ManipulatorParameters& parameters() const { return params_; }

  TaskVector EndEffector(const State& q) const { return ForwardKinematics<double>(params_, q); }
  TaskJacobian Jacobian(const State& q) const { return EndEffectorJacobian<double>(params_, q); }

  // The platform's right-hand side's coefficients (model/platform_rhs.h).
  const PlatformCoefficients& platform() const { return platform_; }

  // Full state derivative qdot for a held input U (the applied input, i.e.
  // after disturbances and limits). For `kinematic`, u and omega are taken
  // from U and their derivatives are zero (the states are overwritten by the
  // simulator at every sample).
  State Derivative(const State& q, const Input& U) const;

  // The platform part only: d/dt [x, y, psi, u, omega] (PlatformDerivative of
  // model/platform_rhs.h). The arm joints have the exact solution theta(t) =
  // theta0 + dtheta t under a held input, so the simulator integrates just
  // these five states.
  Eigen::Matrix<double, 5, 1> PlatformDerivative(const double* platform_state,
                                                 const Input& U) const;

 private:
  ManipulatorParameters params_;
  PlatformCoefficients platform_;
};

}  // namespace cleggtune
