// Mobile-manipulator parameters (paper §2 and SPEC §1).
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace cleggtune {

// State q = [x, y, psi, u, omega, theta1, theta2, theta3]  (m, m, rad, m/s, rad/s, rad x3)
// Input U = [u_c, omega_c, dtheta1, dtheta2, dtheta3]      (m/s, rad/s, rad/s x3)
inline constexpr int kStateSize = 8;
inline constexpr int kInputSize = 5;
inline constexpr int kTaskSize = 3;

enum StateIndex : int {
  kX = 0, kY = 1, kPsi = 2, kU = 3, kOmega = 4, kTheta1 = 5, kTheta2 = 6, kTheta3 = 7
};

using State = Eigen::Matrix<double, kStateSize, 1>;
using Input = Eigen::Matrix<double, kInputSize, 1>;
using TaskVector = Eigen::Matrix<double, kTaskSize, 1>;
using TaskJacobian = Eigen::Matrix<double, kTaskSize, kInputSize>;

// How the controller's [u_c, omega_c] reach the platform (SPEC §1, a choice).
enum class PlatformMode {
  kDynamic,      // u_r = u_c, omega_r = omega_c into eq. 9 (the paper read literally)
  kKinematic,    // u = u_c, omega = omega_c instantly
  kCompensated,  // inner velocity loop with gain kv in front of eq. 9
};

const char* ToString(PlatformMode mode);
// Returns false if `name` is not one of dynamic | kinematic | compensated.
bool ParsePlatformMode(const std::string& name, PlatformMode* mode);

struct ManipulatorParameters {
  // Geometry (m): link lengths, base height, point of interest a, arm offset b.
  double l1 = 0.4;
  double l2 = 0.25;
  double l3 = 0.25;
  double lm = 0.2;
  double a = 0.13;
  double b = 0.13;
  // Platform dynamic parameters B1..B6 of eq. 9 (Martins et al. 2008), SI units.
  std::array<double, 6> B{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  PlatformMode platform = PlatformMode::kDynamic;
  double velocity_loop_gain = 20.0;  // kv (1/s), `compensated` only

  // Ceres-style validation: false with a reason when a value cannot be simulated.
  bool IsValid(std::string* error) const;
};

}  // namespace cleggtune
