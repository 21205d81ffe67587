// Limits in the robot's own units, applied by the runtime's step after the
// per-input clip (so the simulator and the robot saturate alike). Eigen and
// the standard library only (C++17), like the rest of the runtime.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

// The map form of `limits:` (docs/model.md), applied after the per-input
// clip of `limits`: the wheel speeds of the
// differential drive, omega_R,L = (u +- omega track_width / 2) / wheel_radius,
// by scaling (u, omega) together until the faster wheel is at its limit (the
// path's curvature u / omega is kept), and each joint velocity clipped.
struct ActuatorLimits {
  std::optional<double> wheel_speed;  // rad/s, |omega_R|, |omega_L| <= it
  double wheel_radius = 0.0;          // m (> 0 with wheel_speed)
  double track_width = 0.0;           // m, distance between the wheels (> 0 with wheel_speed)
  std::optional<Eigen::Vector3d> joint_velocity;  // rad/s, |dtheta_i| <= it
  bool IsSet() const { return wheel_speed.has_value() || joint_velocity.has_value(); }
  // omega_R, omega_L (rad/s) of the command (u, omega).
  Eigen::Vector2d WheelSpeeds(double u, double omega) const {
    const double half = 0.5 * omega * track_width;
    return Eigen::Vector2d((u + half) / wheel_radius, (u - half) / wheel_radius);
  }
  // U within the wheel and joint limits (the others untouched).
  void Apply(Input* U) const;
};

}  // namespace cleggtune
