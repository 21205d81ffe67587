#include "cleggtune/task/reference.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cleggtune/common/number_format.h"

namespace cleggtune {

bool CheckReferenceOptions(const ReferenceOptions& o, std::string* error) {
  std::string why;
  const auto require = [&why](bool ok, const char* key, double value, const char* rule) {
    if (ok && std::isfinite(value)) return;
    why += (why.empty() ? "reference." : "; reference.") + std::string(key) + " = " + YamlNumber(value) +
           " must be " + rule;
  };
  if (o.type != "inclined_square") why = "reference.type = '" + o.type + "' must be one of the allowed values";
  require(o.side > 0, "side", o.side, "> 0");
  require(true, "tilt_deg", o.tilt_deg, "finite");
  require(o.edge_time > 0, "edge_time", o.edge_time, "> 0");
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

InclinedSquareReference::InclinedSquareReference(const ReferenceOptions& options,
                                                 const TaskVector& start)
    : options_(options), start_(start) {
  std::string error;
  if (!CheckReferenceOptions(options_, &error)) throw std::invalid_argument(error);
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
