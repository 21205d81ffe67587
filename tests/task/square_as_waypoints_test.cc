// The inclined square written as waypoints (its corners at 0, 10, 20, 30,
// 40 s, linear interpolation) gives the same closed-loop runs as the
// built-in type. Not bit for bit: the waypoint segment's velocity is the
// secant (p_{i+1} - p_i) / T, which differs from the square's edge velocity
// in the last bits, so the runs agree to the integrator's tolerance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/model/kinematics.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/study/study_config.h"

namespace cleggtune {
namespace {

std::vector<Waypoint> SquareCorners(const Scenario& sc) {
  const TaskVector h0 = ForwardKinematics<double>(sc.plant, sc.initial_state);
  const double tilt = sc.reference.tilt_deg * std::numbers::pi / 180.0;
  const double T = sc.reference.edge_time, side = sc.reference.side;
  const TaskVector e1(1, 0, 0), e2(0, std::cos(tilt), std::sin(tilt));
  const TaskVector corners[5] = {h0, h0 + side * e1, h0 + side * e1 + side * e2, h0 + side * e2, h0};
  std::vector<Waypoint> points;
  for (int i = 0; i < 5; ++i) points.push_back({i * T, corners[i][0], corners[i][1], corners[i][2]});
  return points;
}

TEST(SquareAsWaypoints, SameRunsAsTheBuiltInSquare) {
  Scenario square;
  square.simulation.integrator.method = IntegratorMethod::kErk;
  square.simulation.duration = 45.0;  // past the last corner: the hold too
  Scenario path = square;
  path.reference.type = "waypoints";
  path.reference.interpolation = ReferenceInterpolation::kLinear;
  path.reference.points = SquareCorners(square);
  const ClosedLoop a(square), b(path);
  for (long k = 0; k <= 4500; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    EXPECT_NEAR((a.reference().At(t).position - b.reference().At(t).position).norm(), 0.0, 1e-15) << t;
    EXPECT_NEAR((a.reference().At(t).velocity - b.reference().At(t).velocity).norm(), 0.0, 1e-16) << t;
  }
  // The check-value gains (studies/check_value.yaml), which settle, and the
  // paper's SMC. (The paper's SMC+Clegg on this platform does not settle: its
  // reset decisions turn last-bit differences of hd_dot into differences of
  // 1e-5 relative in IAE, which is what a different reference would do too.)
  std::vector<ControllerConfig> controllers = {DefaultControllers()[0]};
  for (const char* type : {"smc", "smc_clegg"}) {
    ControllerConfig c;
    c.type = type;
    c.name = type;
    c.lambda1 = 10;
    c.k_d = 1;
    c.delta = 0.2;
    c.k_cl = 0.5;
    controllers.push_back(c);
  }
  for (const ControllerConfig& c : controllers) {
    const RunResult ra = a.Run(c), rb = b.Run(c);
    ASSERT_EQ(ra.status, RunStatus::kOk);
    ASSERT_EQ(rb.status, RunStatus::kOk);
    for (const MetricInfo& m : MetricCatalogue()) {
      if (m.whole) {
        EXPECT_EQ(ra.metrics[m.id], rb.metrics[m.id]) << c.name << " " << m.name;
      } else {
        // Within the integrator's tolerance: rtol per step, a few rtol over
        // the run (docs/simulation.md); TVu, a sum of |dU| over 4500 samples
        // of a resetting law, is the most sensitive (5e-8 relative for the
        // check gains' smc_clegg since the one closed-loop implementation).
        const double rtol = square.simulation.integrator.rtol;
        EXPECT_NEAR(ra.metrics[m.id], rb.metrics[m.id], 10 * rtol * std::abs(ra.metrics[m.id])) << c.name << " " << m.name;
      }
    }
  }
}

// The same through the study file: an inline list of points.
TEST(SquareAsWaypoints, InlinePointsInAStudyFile) {
  Scenario sc;
  std::string rows;
  for (const Waypoint& w : SquareCorners(sc)) {
    rows += std::string(rows.empty() ? "" : ", ") + "[" + std::to_string(w[0]);
    for (int i = 1; i < 4; ++i) rows += ", " + std::to_string(w[static_cast<std::size_t>(i)]);
    rows += "]";
  }
  const StudyConfig study = ParseStudyConfig(
      "name: w\nreference: {type: waypoints, interpolation: linear, points: [" + rows + "]}\n", "w.yaml");
  EXPECT_EQ(study.scenario.reference.points.size(), 5u);
  EXPECT_EQ(study.scenario.reference.interpolation, ReferenceInterpolation::kLinear);
  EXPECT_TRUE(study.scenario.disturbances.empty());  // absent: none on a user's path
  // The resolved config reads back to the same points.
  const StudyConfig again = ParseStudyConfig(ToYaml(study), "again.yaml");
  EXPECT_EQ(again.scenario.reference.points, study.scenario.reference.points);
  EXPECT_TRUE(again.scenario.disturbances.empty());
}

}  // namespace
}  // namespace cleggtune
