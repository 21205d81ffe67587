#include "cleggtune/model/mobile_manipulator.h"

#include <stdexcept>
#include <string>

namespace cleggtune {

MobileManipulator::MobileManipulator(const ManipulatorParameters& params) : params_(params) {
  std::string error;
  if (!params_.IsValid(&error)) throw std::invalid_argument("invalid plant: " + error);
}

Eigen::Vector2d MobileManipulator::VelocityReferences(double u, double w, const Input& U) const {
  if (params_.platform == PlatformMode::kCompensated) {
    // Inner loop that cancels eq. 9's nonlinearity with nominal_B (default
    // the plant's own B, so that udot = kv (u_c - u) and omegadot =
    // kv (omega_c - omega); with another B the cancellation is imperfect).
    const auto& B = params_.CompensationB();
    const double kv = params_.velocity_loop_gain;
    return {B[0] * kv * (U[0] - u) - B[2] * w * w + B[3] * u,
            B[1] * kv * (U[1] - w) + B[4] * u * w + B[5] * w};
  }
  return {U[0], U[1]};
}

Eigen::Matrix<double, 5, 1> MobileManipulator::PlatformDerivative(const double* z,
                                                                  const Input& U) const {
  Eigen::Matrix<double, 5, 1> d;
  const bool kinematic = params_.platform == PlatformMode::kKinematic;
  const double u = kinematic ? U[0] : z[3];
  const double w = kinematic ? U[1] : z[4];
  d.head<3>() = PlatformKinematics<double>(params_, z[2], u, w);
  if (kinematic) {
    d[3] = 0.0;
    d[4] = 0.0;
  } else {
    const Eigen::Vector2d ref = VelocityReferences(z[3], z[4], U);
    d.tail<2>() = PlatformDynamics<double, double>(params_.B.data(), z[3], z[4], ref[0], ref[1]);
  }
  return d;
}

State MobileManipulator::Derivative(const State& q, const Input& U) const {
  State d;
  d.head<5>() = PlatformDerivative(q.data(), U);
  d.tail<3>() = U.tail<3>();
  return d;
}

}  // namespace cleggtune
