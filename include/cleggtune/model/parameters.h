// Mobile-manipulator parameters (paper §2 and SPEC §1).
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/schema/schema.h"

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

template <>
struct EnumTable<PlatformMode> {
  static constexpr EnumEntry<PlatformMode> kEntries[] = {
      {PlatformMode::kDynamic, "dynamic", "u_r = u_c, omega_r = omega_c into eq. 9 (the paper read literally)"},
      {PlatformMode::kKinematic, "kinematic", "the platform follows u_c, omega_c instantly"},
      {PlatformMode::kCompensated, "compensated",
       "an inner velocity loop (gain velocity_loop_gain) in front of eq. 9, with nominal_B (default: the plant's B)"},
  };
};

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
  // The B the `compensated` inner loop cancels eq. 9 with (a controller's
  // model of the platform); unset: the plant's own B (perfect
  // cancellation). With it, a Monte-Carlo over the plant's B is a mismatch.
  std::optional<std::array<double, 6>> nominal_B;
  // Input latency d (s): the command computed at t_k reaches the platform
  // and the arm at t_k + d (docs/model.md). 0: no latency.
  double input_delay = 0.0;

  // The inner loop's B: nominal_B, or B.
  const std::array<double, 6>& CompensationB() const { return nominal_B ? *nominal_B : B; }

  // Ceres-style validation through the key declaration (the schema's
  // validator; defined outside the runtime): false with a reason when a
  // value cannot be simulated.
  bool IsValid(std::string* error) const;

  // The keys of a study's `plant:` block (schema/schema.h).
  template <typename Archive>
  void Serialize(Archive* a);
};

// The controller runtime's own check of the same rules (no schema reader):
// every value finite, the lengths l2, l3 and B1, B2 (and nominal_B's) > 0,
// the other lengths and input_delay >= 0; false with "plant.<key> = <value>
// must be ..." for each bad key otherwise.
bool CheckManipulatorParameters(const ManipulatorParameters& p, std::string* error);

}  // namespace cleggtune
