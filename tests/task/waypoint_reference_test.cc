// The user's own path (docs/model.md, "The reference"): waypoints joined by
// linear, pchip or a natural cubic spline, the velocity from the same
// interpolant, the hold before the first and after the last point.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "cleggtune/task/reference.h"

namespace cleggtune {
namespace {

constexpr ReferenceInterpolation kAll[] = {ReferenceInterpolation::kLinear, ReferenceInterpolation::kPchip,
                                           ReferenceInterpolation::kCubic};

// A straight line at constant speed, sampled at uneven times: every
// interpolant is that line, its velocity the line's.
TEST(WaypointReference, StraightLineAtConstantSpeedGivesTheAnalyticVelocity) {
  const TaskVector p0(0.4, -0.1, 0.6);
  const TaskVector v(0.05, 0.02, -0.01);  // m/s
  std::vector<Waypoint> points;
  for (double t : {1.0, 1.7, 3.0, 3.2, 5.5, 8.0}) {
    const TaskVector p = p0 + v * (t - 1.0);
    points.push_back({t, p[0], p[1], p[2]});
  }
  for (ReferenceInterpolation how : kAll) {
    const WaypointReference ref(points, how);
    for (double t = 1.0; t < 8.0; t += 0.013) {
      const ReferenceSample s = ref.At(t);
      EXPECT_NEAR((s.velocity - v).norm(), 0.0, 1e-14) << ToString(how) << " t = " << t;
      EXPECT_NEAR((s.position - (p0 + v * (t - 1.0))).norm(), 0.0, 1e-14) << ToString(how) << " t = " << t;
    }
    // Before the first point and from the last point on: held, at rest.
    EXPECT_EQ(ref.At(0.5).position, p0);
    EXPECT_EQ(ref.At(0.5).velocity, TaskVector::Zero());
    EXPECT_EQ(ref.At(8.0).velocity, TaskVector::Zero());
    EXPECT_NEAR((ref.At(9.0).position - (p0 + v * 7.0)).norm(), 0.0, 1e-15);
  }
}

std::vector<Waypoint> PickAndPlace() {
  return {{0.0, 0.48, 0.0, 0.6},  {2.0, 0.6, 0.1, 0.5},  {3.0, 0.7, 0.15, 0.45},
          {5.5, 0.7, -0.2, 0.55}, {7.0, 0.5, -0.25, 0.5}, {9.0, 0.48, 0.0, 0.6}};
}

// Every interpolant passes through every point (at the point's instant the
// segment starting there applies: the same position from both sides).
TEST(WaypointReference, EveryInterpolationPassesThroughThePoints) {
  const std::vector<Waypoint> points = PickAndPlace();
  for (ReferenceInterpolation how : kAll) {
    const WaypointReference ref(points, how);
    for (const Waypoint& w : points) {
      const TaskVector p(w[1], w[2], w[3]);
      EXPECT_NEAR((ref.At(w[0]).position - p).norm(), 0.0, 1e-14) << ToString(how) << " t = " << w[0];
      EXPECT_NEAR((ref.At(w[0] - 1e-7).position - p).norm(), 0.0, 1e-6) << ToString(how);
    }
  }
}

// The velocity is the derivative of the same interpolant: central finite
// differences of the position inside each segment.
TEST(WaypointReference, VelocityIsTheDerivativeOfThePosition) {
  const std::vector<Waypoint> points = PickAndPlace();
  const double h = 1e-6;
  for (ReferenceInterpolation how : kAll) {
    const WaypointReference ref(points, how);
    for (double t = 0.05; t < 9.0; t += 0.0731) {
      bool near_point = false;
      for (const Waypoint& w : points) near_point |= std::abs(t - w[0]) < 2 * h;
      if (near_point) continue;
      const TaskVector fd = (ref.At(t + h).position - ref.At(t - h).position) / (2 * h);
      EXPECT_NEAR((ref.At(t).velocity - fd).norm(), 0.0, 1e-7) << ToString(how) << " t = " << t;
    }
  }
}

// pchip and the spline are C1 at the inner points (their velocity is
// continuous); the spline also C2: its second derivative, by differences of
// the velocity, is continuous. Linear jumps.
TEST(WaypointReference, SmoothnessAtTheInnerPoints) {
  const std::vector<Waypoint> points = PickAndPlace();
  const double h = 1e-7;
  for (ReferenceInterpolation how : kAll) {
    const WaypointReference ref(points, how);
    double largest_jump = 0;
    for (std::size_t i = 1; i + 1 < points.size(); ++i) {
      const double t = points[i][0];
      largest_jump = std::max(largest_jump, (ref.At(t + h).velocity - ref.At(t - h).velocity).norm());
      if (how == ReferenceInterpolation::kCubic) {
        const TaskVector acc_right = (ref.At(t + 2 * h).velocity - ref.At(t + h).velocity) / h;
        const TaskVector acc_left = (ref.At(t - h).velocity - ref.At(t - 2 * h).velocity) / h;
        EXPECT_NEAR((acc_right - acc_left).norm(), 0.0, 1e-4) << "t = " << t;
      }
    }
    if (how == ReferenceInterpolation::kLinear) {
      EXPECT_GT(largest_jump, 0.01);
    } else {
      EXPECT_LT(largest_jump, 1e-5) << ToString(how);
    }
  }
}

// The natural spline's ends have zero curvature; a hand-solved case: the
// points (0, 0), (1, 1), (2, 0) on x give the slopes m = [1.5, 0, -1.5].
TEST(WaypointReference, NaturalSplineSlopesAgainstAHandSolution) {
  const WaypointReference ref({{0, 0, 0, 0}, {1, 1, 0, 0}, {2, 0, 0, 0}}, ReferenceInterpolation::kCubic);
  EXPECT_NEAR(ref.At(0.0).velocity[0], 1.5, 1e-14);
  EXPECT_NEAR(ref.At(1.0).velocity[0], 0.0, 1e-14);
  // Hermite at s = 0.5 between (1, m=0) and (0, m=-1.5): 0.5 + 0.125 * 1.5 = 0.6875.
  EXPECT_NEAR(ref.At(1.5).position[0], 0.6875, 1e-14);
}

// pchip does not overshoot: between two equal points it stays flat.
TEST(WaypointReference, PchipDoesNotOvershoot) {
  const WaypointReference ref({{0, 0, 0, 0}, {1, 1, 0, 0}, {2, 1, 0, 0}, {3, 0, 0, 0}},
                              ReferenceInterpolation::kPchip);
  for (double t = 0; t <= 3; t += 0.01) {
    EXPECT_LE(ref.At(t).position[0], 1.0 + 1e-15);
    EXPECT_GE(ref.At(t).position[0], -1e-15);
  }
  EXPECT_NEAR(ref.At(1.5).position[0], 1.0, 1e-15);
}

TEST(WaypointReference, RefusesTooFewPointsAndTimesThatDoNotIncrease) {
  EXPECT_THROW(WaypointReference({{0, 0, 0, 0}}, ReferenceInterpolation::kLinear), std::invalid_argument);
  EXPECT_THROW(WaypointReference({{0, 0, 0, 0}, {0, 1, 0, 0}}, ReferenceInterpolation::kLinear),
               std::invalid_argument);
  EXPECT_THROW(WaypointReference({{0, 0, 0, 0}, {1, NAN, 0, 0}}, ReferenceInterpolation::kLinear),
               std::invalid_argument);
  long row = 0;
  EXPECT_EQ(WaypointsProblem({{0, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}}, &row),
            "point 2: t = 1.000000 s is not after the previous point's t = 1.000000 s (times must increase strictly)");
  EXPECT_EQ(row, 2);
}

// Reference: one type over both kinds; the square's arithmetic unchanged.
TEST(Reference, InclinedSquareIsTheBuiltInClassBitForBit) {
  ReferenceOptions options;
  const TaskVector start(0.48, 0.0, 0.6);
  const Reference ref(options, start);
  const InclinedSquareReference square(options, start);
  EXPECT_EQ(ref.kind(), Reference::Kind::kInclinedSquare);
  for (long k = -5; k < 4500; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    EXPECT_EQ(ref.At(t).position, square.At(t).position);
    EXPECT_EQ(ref.At(t).velocity, square.At(t).velocity);
  }
  options.type = "waypoints";
  EXPECT_THROW(Reference(options, start), std::invalid_argument);  // no points
  options.points = PickAndPlace();
  const Reference path(options, start);
  EXPECT_EQ(path.kind(), Reference::Kind::kWaypoints);
  EXPECT_EQ(path.start(), TaskVector(0.48, 0.0, 0.6));
}

}  // namespace
}  // namespace cleggtune
