#include "cleggtune/task/reference.h"

#include <algorithm>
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
  const bool path = o.type == "waypoints" || o.type == "from_log";
  if (o.type != "inclined_square" && !path)
    why = "reference.type = '" + o.type + "' must be one of inclined_square, waypoints, from_log";
  require(o.side > 0, "side", o.side, "> 0");
  require(true, "tilt_deg", o.tilt_deg, "finite");
  require(o.edge_time > 0, "edge_time", o.edge_time, "> 0");
  if (path && !o.points.empty()) {
    long row = -1;
    if (const std::string problem = WaypointsProblem(o.points, &row); !problem.empty())
      why += (why.empty() ? "reference.points: " : "; reference.points: ") + problem;
  }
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

std::string WaypointsProblem(const std::vector<Waypoint>& points, long* row) {
  *row = -1;
  if (points.size() < 2)
    return "needs at least 2 points [t, x, y, z], got " + std::to_string(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    *row = static_cast<long>(i);
    for (double v : points[i]) {
      if (!std::isfinite(v)) return "point " + std::to_string(i) + " has a value that is not finite";
    }
    if (i > 0 && !(points[i][0] > points[i - 1][0]))
      return "point " + std::to_string(i) + ": t = " + std::to_string(points[i][0]) +
             " s is not after the previous point's t = " + std::to_string(points[i - 1][0]) +
             " s (times must increase strictly)";
  }
  *row = -1;
  return "";
}

namespace {

// Fritsch-Carlson end slope (the three-point formula, kept shape-preserving),
// as SciPy's PchipInterpolator has it.
double PchipEndSlope(double h0, double h1, double d0, double d1) {
  double m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (std::signbit(m) != std::signbit(d0) || d0 == 0.0) {
    m = 0.0;
  } else if (std::signbit(d0) != std::signbit(d1) && std::abs(m) > 3.0 * std::abs(d0)) {
    m = 3.0 * d0;
  }
  return m;
}

}  // namespace

WaypointReference::WaypointReference(const std::vector<Waypoint>& points,
                                     ReferenceInterpolation interpolation)
    : interpolation_(interpolation) {
  long row = -1;
  if (const std::string why = WaypointsProblem(points, &row); !why.empty())
    throw std::invalid_argument("reference.points: " + why);
  const std::size_t n = points.size();
  t_.resize(n);
  p_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    t_[i] = points[i][0];
    p_[i] = TaskVector(points[i][1], points[i][2], points[i][3]);
  }
  secant_.resize(n - 1);
  double shortest = t_[1] - t_[0];
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = t_[i + 1] - t_[i];
    shortest = std::min(shortest, h);
    secant_[i] = (p_[i + 1] - p_[i]) / h;
  }
  tol_ = 1e-9 * shortest;
  slope_.assign(n, TaskVector::Zero());
  if (interpolation_ == ReferenceInterpolation::kLinear) return;
  if (n == 2) {
    slope_[0] = slope_[1] = secant_[0];  // one segment: every interpolant is the straight line
    return;
  }
  auto h = [&](std::size_t i) { return t_[i + 1] - t_[i]; };
  if (interpolation_ == ReferenceInterpolation::kPchip) {
    for (int a = 0; a < kTaskSize; ++a) {
      for (std::size_t i = 1; i + 1 < n; ++i) {
        const double d0 = secant_[i - 1][a], d1 = secant_[i][a];
        if (d0 == 0.0 || d1 == 0.0 || std::signbit(d0) != std::signbit(d1)) {
          slope_[i][a] = 0.0;  // a local extremum (or a flat side): no overshoot
        } else {
          const double w1 = 2.0 * h(i) + h(i - 1), w2 = h(i) + 2.0 * h(i - 1);
          slope_[i][a] = (w1 + w2) / (w1 / d0 + w2 / d1);
        }
      }
      slope_[0][a] = PchipEndSlope(h(0), h(1), secant_[0][a], secant_[1][a]);
      slope_[n - 1][a] = PchipEndSlope(h(n - 2), h(n - 3), secant_[n - 2][a], secant_[n - 3][a]);
    }
    return;
  }
  // Natural cubic spline, solved for the slopes (C2 at every inner point):
  //   h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1} = 3 (h_i d_{i-1} + h_{i-1} d_i),
  //   2 m_0 + m_1 = 3 d_0,  m_{n-2} + 2 m_{n-1} = 3 d_{n-2}  (zero curvature at the ends);
  // tridiagonal and diagonally dominant: the Thomas algorithm.
  std::vector<double> lower(n), diag(n), upper(n);
  std::vector<TaskVector> rhs(n);
  diag[0] = 2.0;
  upper[0] = 1.0;
  rhs[0] = 3.0 * secant_[0];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    lower[i] = h(i);
    diag[i] = 2.0 * (h(i - 1) + h(i));
    upper[i] = h(i - 1);
    rhs[i] = 3.0 * (h(i) * secant_[i - 1] + h(i - 1) * secant_[i]);
  }
  lower[n - 1] = 1.0;
  diag[n - 1] = 2.0;
  rhs[n - 1] = 3.0 * secant_[n - 2];
  for (std::size_t i = 1; i < n; ++i) {
    const double w = lower[i] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  slope_[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) slope_[i] = (rhs[i] - upper[i] * slope_[i + 1]) / diag[i];
}

ReferenceSample WaypointReference::At(double t) const {
  ReferenceSample out;
  const double tt = t + tol_;
  if (tt < t_.front()) {
    out.position = p_.front();
    out.velocity.setZero();
    return out;
  }
  if (tt >= t_.back()) {
    out.position = p_.back();
    out.velocity.setZero();
    return out;
  }
  // The segment i with t_i <= t + tol < t_{i+1}.
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), tt) - t_.begin()) - 1;
  const double h = t_[i + 1] - t_[i];
  const double tau = std::max(0.0, t - t_[i]);
  if (interpolation_ == ReferenceInterpolation::kLinear) {
    out.position = p_[i] + secant_[i] * tau;
    out.velocity = secant_[i];
    return out;
  }
  // Cubic Hermite on [t_i, t_{i+1}] with s = tau / h.
  const double s = tau / h, s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
  out.position = h00 * p_[i] + (h10 * h) * slope_[i] + h01 * p_[i + 1] + (h11 * h) * slope_[i + 1];
  const double d00 = (6.0 * s2 - 6.0 * s) / h, d10 = 3.0 * s2 - 4.0 * s + 1.0;
  const double d01 = (-6.0 * s2 + 6.0 * s) / h, d11 = 3.0 * s2 - 2.0 * s;
  out.velocity = d00 * p_[i] + d10 * slope_[i] + d01 * p_[i + 1] + d11 * slope_[i + 1];
  return out;
}

namespace {

Reference::Kind KindOf(const ReferenceOptions& options) {
  return options.type == "inclined_square" ? Reference::Kind::kInclinedSquare : Reference::Kind::kWaypoints;
}

}  // namespace

Reference::Reference(const ReferenceOptions& options, const TaskVector& start)
    : kind_(KindOf(options)), square_(options, start) {
  if (kind_ == Kind::kWaypoints) {
    if (options.points.empty())
      throw std::invalid_argument("reference.type " + options.type +
                                  " has no points (reference.file is read by the study loader; give points)");
    waypoints_ = WaypointReference(options.points, options.interpolation);
  }
}

}  // namespace cleggtune
