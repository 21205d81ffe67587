// limits: in the robot's own units (docs/model.md, "Input limits"): the
// wheel speeds of the differential drive, scaled together, and the joint
// velocities, clipped per joint; the list form as before.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cleggtune/common/config_error.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/study/study_config.h"

namespace cleggtune {
namespace {

ActuatorLimits Wheels() {
  ActuatorLimits l;
  l.wheel_speed = 12.0;  // rad/s
  l.wheel_radius = 0.1;  // m
  l.track_width = 0.4;   // m
  return l;
}

// u = 1, omega = 2: omega_R = (1 + 2 * 0.2) / 0.1 = 14, omega_L = 6 rad/s;
// the faster wheel at 12 means the scale 12 / 14 = 6 / 7 on both.
TEST(ActuatorLimits, WheelSpeedBeyondTheLimitScalesUAndOmegaTogether) {
  Input U = (Input() << 1.0, 2.0, 0.3, -0.2, 0.1).finished();
  Wheels().Apply(&U);
  EXPECT_DOUBLE_EQ(U[0], 6.0 / 7.0);
  EXPECT_DOUBLE_EQ(U[1], 12.0 / 7.0);
  EXPECT_NEAR(Wheels().WheelSpeeds(U[0], U[1])[0], 12.0, 1e-14);
  EXPECT_NEAR(Wheels().WheelSpeeds(U[0], U[1])[1], 36.0 / 7.0, 1e-14);
  EXPECT_EQ(U.tail<3>(), Eigen::Vector3d(0.3, -0.2, 0.1));  // the joints untouched
  EXPECT_DOUBLE_EQ(U[0] / U[1], 0.5);                       // the curvature kept
  // Reversing: the left wheel is the faster one, at -12.
  U << -1.0, 2.0, 0, 0, 0;
  Wheels().Apply(&U);
  EXPECT_NEAR(Wheels().WheelSpeeds(U[0], U[1])[1], -12.0, 1e-14);
  // Within the limit: not touched, to the bit.
  U << 0.5, 1.0, 0, 0, 0;  // omega_R = 7, omega_L = 3
  const Input before = U;
  Wheels().Apply(&U);
  EXPECT_EQ(U, before);
}

TEST(ActuatorLimits, JointVelocitiesAreClippedPerJoint) {
  ActuatorLimits l;
  l.joint_velocity = Eigen::Vector3d(2.0, 2.0, 1.0);
  Input U = (Input() << 5.0, 9.0, 3.0, -5.0, 0.5).finished();
  l.Apply(&U);
  EXPECT_EQ(U, (Input() << 5.0, 9.0, 2.0, -2.0, 0.5).finished());
}

TEST(ActuatorLimits, TheMapFormOfLimits) {
  const StudyConfig s = ParseStudyConfig(
      "name: l\nlimits: {wheel_speed: 12, wheel_radius: 0.1, track_width: 0.4, joint_velocity: 1.5}\n", "l.yaml");
  EXPECT_FALSE(s.scenario.limits.has_value());
  EXPECT_EQ(s.scenario.actuator_limits.wheel_speed, 12.0);
  EXPECT_EQ(s.scenario.actuator_limits.joint_velocity, Eigen::Vector3d::Constant(1.5));
  const std::string yaml = ToYaml(s);
  EXPECT_NE(yaml.find("limits:  # m/s, rad/s x4\n  wheel_speed: 12  # rad/s\n  wheel_radius: 0.1  # m\n"
                      "  track_width: 0.4  # m\n  joint_velocity: [1.5, 1.5, 1.5]  # rad/s\n"),
            std::string::npos)
      << yaml;
  const StudyConfig again = ParseStudyConfig(yaml, "again.yaml");
  EXPECT_EQ(again.scenario.actuator_limits.track_width, 0.4);
  EXPECT_EQ(again.scenario.actuator_limits.joint_velocity, Eigen::Vector3d::Constant(1.5));
  // Both: the per-input clip and the native ones.
  const StudyConfig both = ParseStudyConfig(
      "name: l\nlimits: {input: [1, 2, 3, 3, 3], joint_velocity: [1, 2, 0.5]}\n", "l.yaml");
  EXPECT_EQ(*both.scenario.limits, (Input() << 1, 2, 3, 3, 3).finished());
  EXPECT_EQ(both.scenario.actuator_limits.joint_velocity, Eigen::Vector3d(1, 2, 0.5));
}

// Today's list form reads and writes as before, to the byte.
TEST(ActuatorLimits, TheListFormIsUnchanged) {
  const StudyConfig none = ParseStudyConfig("name: l\n", "l.yaml");
  EXPECT_NE(ToYaml(none).find("\nlimits: null  # m/s, rad/s x4\n"), std::string::npos);
  const StudyConfig list = ParseStudyConfig("name: l\nlimits: [0.3, 0.6, 1, 1, 1]\n", "l.yaml");
  EXPECT_EQ(*list.scenario.limits, (Input() << 0.3, 0.6, 1, 1, 1).finished());
  EXPECT_FALSE(list.scenario.actuator_limits.IsSet());
  EXPECT_NE(ToYaml(list).find("\nlimits: [0.3, 0.6, 1, 1, 1]  # m/s, rad/s x4\n"), std::string::npos);
  // The map with only `input` is the list.
  const StudyConfig map = ParseStudyConfig("name: l\nlimits: {input: [0.3, 0.6, 1, 1, 1]}\n", "l.yaml");
  EXPECT_EQ(ToYaml(map), ToYaml(list));
}

TEST(ActuatorLimits, BadLimitsNameTheKey) {
  auto error = [](const std::string& text) -> std::string {
    try {
      ParseStudyConfig(text, "l.yaml");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error("name: l\nlimits:\n  wheel_speed: 12\n").find(
                "l.yaml:3: limits.wheel_speed: wheel_speed needs wheel_radius > 0 and track_width > 0"),
            std::string::npos)
      << error("name: l\nlimits:\n  wheel_speed: 12\n");
  EXPECT_NE(error("name: l\nlimits:\n  joint_velocity: -1\n").find("l.yaml:3: limits.joint_velocity"),
            std::string::npos);
  EXPECT_NE(error("name: l\nlimits:\n  joint_velocity: [1, 2]\n").find("l.yaml:3: limits.joint_velocity"),
            std::string::npos);
  EXPECT_NE(error("name: l\nlimits:\n  wheel_sped: 12\n").find("did you mean 'wheel_speed'"), std::string::npos);
  EXPECT_NE(error("name: l\nlimits: [1, 2]\n").find("l.yaml:2: limits"), std::string::npos);
}

// In the loop: the logged U (after the limits) never has a wheel beyond its
// limit or a joint beyond its own, and a run without them is unchanged.
TEST(ActuatorLimits, TheClosedLoopAppliesThem) {
  Scenario sc;
  sc.simulation.duration = 3.0;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  sc.reference.edge_time = 1.0;  // fast: the controller asks for more than the limits
  sc.actuator_limits = Wheels();
  sc.actuator_limits.wheel_speed = 2.0;
  sc.actuator_limits.joint_velocity = Eigen::Vector3d(0.3, 0.3, 0.3);
  RunOptions options;
  options.record_log = true;
  const RunResult r = ClosedLoop(sc).Run(DefaultControllers()[0], options);
  ASSERT_TRUE(r.log);
  double fastest = 0, joint = 0;
  for (const Input& U : r.log->U) {
    fastest = std::max(fastest, sc.actuator_limits.WheelSpeeds(U[0], U[1]).cwiseAbs().maxCoeff());
    joint = std::max(joint, U.tail<3>().cwiseAbs().maxCoeff());
  }
  EXPECT_LE(fastest, 2.0 * (1 + 1e-15));
  EXPECT_GT(fastest, 2.0 * (1 - 1e-12));  // reached: the limit was active
  EXPECT_EQ(joint, 0.3);
}

}  // namespace
}  // namespace cleggtune
