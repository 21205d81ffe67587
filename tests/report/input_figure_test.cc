// simulate --plot's `inputs` figure: one series per input, each in its own
// unit and with its limit, the wheel speeds when wheel limits are given.
#include <gtest/gtest.h>

#include <string>

#include "cleggtune/report/simulation_figures.h"
#include "cleggtune/sim/closed_loop.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

TEST(InputFigure, OneSeriesPerInputInItsOwnUnitAgainstItsLimit) {
  SimulationResult result;
  Scenario& sc = result.study.scenario;
  sc = testing_util::ShortScenario(PlatformMode::kKinematic, 1.0);
  sc.name = "inputs";
  sc.limits = (Input() << 0.5, 1.0, 2.0, 2.0, 2.0).finished();
  const ClosedLoop loop(sc);
  RunOptions logged;
  logged.record_log = true;
  result.runs.push_back(loop.Run(testing_util::ShortController("smc"), logged));
  const RunLog& log = *result.runs[0].log;

  std::vector<InputSeries> series = InputSeriesOf(sc, log);
  ASSERT_EQ(series.size(), 5u);  // no wheel limits: the five inputs
  const char* names[] = {"u", "omega", "dth1", "dth2", "dth3"};
  const char* units[] = {"m/s", "rad/s", "rad/s", "rad/s", "rad/s"};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(series[i].name, names[i]);
    EXPECT_EQ(series[i].unit, units[i]);
    ASSERT_TRUE(series[i].limit);
    EXPECT_EQ(*series[i].limit, (*sc.limits)[static_cast<Eigen::Index>(i)]);
    ASSERT_EQ(series[i].values.size(), log.U.size());
    EXPECT_EQ(series[i].values[7], log.U[7][static_cast<Eigen::Index>(i)]);
  }

  // Wheel limits add omega_R and omega_L; a joint limit below the list's wins.
  sc.actuator_limits.wheel_speed = 12.0;
  sc.actuator_limits.wheel_radius = 0.1;
  sc.actuator_limits.track_width = 0.4;
  sc.actuator_limits.joint_velocity = Eigen::Vector3d(1.0, 3.0, 2.0);
  series = InputSeriesOf(sc, log);
  ASSERT_EQ(series.size(), 7u);
  EXPECT_EQ(*series[2].limit, 1.0);
  EXPECT_EQ(*series[3].limit, 2.0);
  EXPECT_EQ(series[5].name, "wheel_R");
  EXPECT_EQ(series[6].name, "wheel_L");
  EXPECT_EQ(series[5].unit, "rad/s");
  EXPECT_EQ(*series[6].limit, 12.0);
  EXPECT_DOUBLE_EQ(series[5].values[7], (log.U[7][0] + 0.2 * log.U[7][1]) / 0.1);
  EXPECT_DOUBLE_EQ(series[6].values[7], (log.U[7][0] - 0.2 * log.U[7][1]) / 0.1);

  // The figure: one data file per input and run, a labelled panel each, the
  // limits as dashed lines.
  const std::vector<Figure> figs = SimulationFigures(result, "");
  const Figure& inputs = figs.back();
  EXPECT_EQ(inputs.stem, "inputs");
  EXPECT_EQ(inputs.data.size(), 7u);
  EXPECT_EQ(inputs.data[0].first, "c0_in_u.dat");
  for (const char* label : {"'u (m/s)' noenhanced", "'omega (rad/s)' noenhanced", "'dth1 (rad/s)' noenhanced", "'wheel_R (rad/s)' noenhanced", "'wheel_L (rad/s)' noenhanced"})
    EXPECT_NE(inputs.body.find(label), std::string::npos) << label;
  EXPECT_NE(inputs.body.find("12 w l dt 2 lc rgb '#888888' t 'limit', -12 w l dt 2"), std::string::npos)
      << inputs.body;
  EXPECT_NE(inputs.body.find("set multiplot layout 7,1"), std::string::npos);

  // No limit: no limit line.
  sc.limits.reset();
  sc.actuator_limits = ActuatorLimits{};
  EXPECT_EQ(SimulationFigures(result, "").back().body.find("'limit'"), std::string::npos);
}

}  // namespace
}  // namespace cleggtune
