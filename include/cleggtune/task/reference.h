// Reference trajectories hd(t), hd_dot(t) for the end effector: the task
// the controller tracks. Eigen and the standard library only: this folder
// is part of the controller runtime a robot links.
//
// Reference::At(t) allocates nothing, throws nothing and does no I/O (a
// switch over the kind, a binary search over the waypoints); construction
// may allocate and throws std::invalid_argument for bad options.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/model/parameters.h"

namespace cleggtune {

// How waypoints are joined (docs/model.md). The zero value is the default.
enum class ReferenceInterpolation {
  kPchip,   // C1 piecewise cubic Hermite, Fritsch-Carlson slopes: no overshoot between points
  kLinear,  // C0: constant velocity on each segment (it jumps at the points)
  kCubic,   // C2 natural cubic spline (zero second derivative at the first and last point)
};
template <>
struct EnumTable<ReferenceInterpolation> {
  static constexpr EnumEntry<ReferenceInterpolation> kEntries[] = {
      {ReferenceInterpolation::kPchip, "pchip", "C1 monotone piecewise cubic (Fritsch-Carlson): no overshoot"},
      {ReferenceInterpolation::kLinear, "linear", "C0 straight segments, constant velocity on each"},
      {ReferenceInterpolation::kCubic, "cubic", "C2 natural cubic spline through every point"},
  };
};

// One waypoint of the end effector: [t (s), x, y, z (m)].
using Waypoint = std::array<double, 4>;

// `reference:` (docs/model.md). type inclined_square: the paper's square,
// which starts at the initial end-effector position; edge 1 along +x, edge
// 2 along (0, cos tilt, sin tilt), then back. type waypoints: `points`
// (inline, or read from `file` by the study loader) joined by
// `interpolation`; type from_log: the path of a recorded run, read from
// `file` by the study loader into `points` the same way.
struct ReferenceOptions {
  std::string type = "inclined_square";
  double side = 1.0;       // m
  double tilt_deg = 20.0;  // deg
  double edge_time = 10.0; // s per edge
  ReferenceInterpolation interpolation = ReferenceInterpolation::kPchip;
  // A CSV (waypoints: t,x,y,z; from_log: a `simulate --out` log or t,x,y,z),
  // relative to the study file. The study loader reads it into `points` and
  // clears it, so a resolved config carries its path inline.
  std::string file;
  std::vector<Waypoint> points;  // absolute positions of the end effector, t strictly increasing
  bool IsValid(std::string* error) const;
  template <typename Archive>
  void Serialize(Archive* a);
};

// Why `points` cannot be a reference ("" when they can): fewer than 2, a
// non-finite value, or a t not after the previous one. *row is the index
// of the offending point (or -1 for the count).
std::string WaypointsProblem(const std::vector<Waypoint>& points, long* row);

// The runtime's own check of `options` (no schema reader): a known type,
// side and edge_time > 0, every number finite, the points (when given) a
// path (WaypointsProblem); false with
// "reference.<key> = <value> must be ..." otherwise.
bool CheckReferenceOptions(const ReferenceOptions& options, std::string* error);

struct ReferenceSample {
  TaskVector position;  // hd (m)
  TaskVector velocity;  // hd_dot (m/s), the current edge's constant velocity
};

class InclinedSquareReference {
 public:
  InclinedSquareReference(const ReferenceOptions& options, const TaskVector& start);
  // At a corner instant the new edge applies; after the last edge it holds still.
  ReferenceSample At(double t) const;
  const TaskVector& start() const { return start_; }

 private:
  ReferenceOptions options_;
  TaskVector start_;
  TaskVector edge_velocity_[4];
};

// Waypoints joined by one interpolant; position and velocity from the same
// piecewise cubic (Hermite form on each segment). Before the first point and
// from the last point on, the reference holds that point (velocity 0). At a
// point's instant (within 1e-9 of the shortest segment) the segment that
// starts there applies, as at the square's corners.
class WaypointReference {
 public:
  WaypointReference() = default;  // no points: only for Reference's other kinds
  WaypointReference(const std::vector<Waypoint>& points, ReferenceInterpolation interpolation);
  ReferenceSample At(double t) const;
  const TaskVector& start() const { return p_.front(); }

 private:
  ReferenceInterpolation interpolation_ = ReferenceInterpolation::kPchip;
  std::vector<double> t_;
  std::vector<TaskVector> p_;
  std::vector<TaskVector> slope_;  // dp/dt at each point (pchip, cubic)
  std::vector<TaskVector> secant_;  // (p_{i+1} - p_i) / (t_{i+1} - t_i) per segment
  double tol_ = 0.0;               // s
};

// The reference of a scenario, whichever its type: what the closed loop and
// the runtime sample (a switch per sample, no virtual call).
class Reference {
 public:
  enum class Kind { kInclinedSquare, kWaypoints };
  // `start`: the initial end-effector position (where the square starts;
  // waypoints are absolute). Throws std::invalid_argument for invalid options
  // or waypoints (type waypoints/from_log with no points: the study loader
  // reads `file`; code must give `points`).
  Reference(const ReferenceOptions& options, const TaskVector& start);
  ReferenceSample At(double t) const {
    switch (kind_) {
      case Kind::kWaypoints:
        return waypoints_.At(t);
      case Kind::kInclinedSquare:
      default:
        return square_.At(t);
    }
  }
  // Where the reference starts (and holds before its first time).
  const TaskVector& start() const {
    return kind_ == Kind::kWaypoints ? waypoints_.start() : square_.start();
  }
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
  InclinedSquareReference square_;
  WaypointReference waypoints_;
};

}  // namespace cleggtune
