#include "cleggtune/task/reference.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cleggtune {

InclinedSquareReference::InclinedSquareReference(const ReferenceOptions& options,
                                                 const TaskVector& start)
    : options_(options), start_(start) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
  const double tilt = options_.tilt_deg * std::numbers::pi / 180.0;
  const double speed = options_.side / options_.edge_time;
  const TaskVector edge1(1.0, 0.0, 0.0);
  const TaskVector edge2(0.0, std::cos(tilt), std::sin(tilt));
  edge_velocity_[0] = speed * edge1;
  edge_velocity_[1] = speed * edge2;
  edge_velocity_[2] = -speed * edge1;
  edge_velocity_[3] = -speed * edge2;
}

ReferenceSample InclinedSquareReference::At(double t) const {
  ReferenceSample out;
  const double T = options_.edge_time;
  // Which edge: t_k = k Ts is not exact in binary, so a corner instant k Ts ==
  // m T may come out a few ulp below m T; the tolerance makes the new edge
  // apply at the corner as SPEC §3 says.
  const double tol = 1e-9 * T;
  const double edges = std::floor((t + tol) / T);
  if (t + tol < 0.0) {
    out.position = start_;
    out.velocity.setZero();
    return out;
  }
  if (edges >= 4.0) {
    out.position = start_;  // the square is closed: back at the start
    out.velocity.setZero();
    return out;
  }
  const int n = static_cast<int>(edges);
  TaskVector p = start_;
  for (int i = 0; i < n; ++i) p += edge_velocity_[i] * T;
  const double tau = std::max(0.0, t - n * T);
  out.position = p + edge_velocity_[n] * tau;
  out.velocity = edge_velocity_[n];
  return out;
}

}  // namespace cleggtune
