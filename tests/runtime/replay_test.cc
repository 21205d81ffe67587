// Proof of sameness (docs/runtime.md): `simulate --out` logs every sample's
// measured q, reference hd, hd_dot, the error the controller was given (em)
// and its command U, round-trip exact; replayed through the C API of
// cleggtune/runtime.h, every controller type gives the logged commands to
// the last bit. Without noise the replay is the step (q, h_ref,
// v_ref); with measurement noise (noise on the measured end-effector
// position, hence on e, not on q) it is cleggtune_controller_step_error on
// the logged em, what the simulated controller saw.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/control/controller.h"
#include "cleggtune/runtime.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::FreshTestDirectory;
using testing_util::RunCli;

struct Log {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<double>> rows;
  double At(std::size_t k, const std::string& name) const { return rows[k][column.at(name)]; }
};

Log ReadLog(const fs::path& path) {
  Log log;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  std::string name;
  for (std::size_t i = 0; std::getline(header, name, ','); ++i) log.column[name] = i;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    log.rows.push_back(row);
  }
  return log;
}

// Every registered type, 3 s (300 samples, the disturbance window moved
// into them), kinematic and dynamic platforms alike: the runtime does not
// model the plant.
std::string Study(double noise_std, const std::string& platform) {
  std::string s = "name: replay\nplant: {platform: " + platform +
                  "}\nsimulation: {sample_time: 0.01, duration: 3, integrator: {method: erk}}\n"
                  "disturbances:\n  - {start: 1.0, end: 1.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                  "noise: {position_std: " + std::to_string(noise_std) + ", seed: 7}\n"
                  "limits: [0.8, 1.5, 2.0, 2.0, 2.0]\ncontrollers:\n";
  for (const std::string& type : ControllerTypeNames()) {
    s += "  - {name: R_" + type + ", type: " + type;
    if (IsResetType(type)) s += ", K_Cl: 0.5";
    if (type.find("reset") != std::string::npos) s += ", pole: 2.0, gamma: 0.25";
    s += "}\n";
  }
  return s;
}

// Replays every controller of the study in `dir`; the number of samples
// compared.
long ReplayAll(const fs::path& dir, bool noisy) {
  long compared = 0;
  for (const std::string& type : ControllerTypeNames()) {
    const std::string name = "R_" + type;
    SCOPED_TRACE(name);
    const Log log = ReadLog(dir / "out" / (name + ".csv"));
    EXPECT_EQ(log.rows.size(), 300u);
    char error[512] = "";
    // The resolved study simulate wrote (every key explicit), as a robot would get it.
    cleggtune_controller* c =
        cleggtune_controller_load((dir / "out" / "config.yaml").c_str(), name.c_str(), error, sizeof error);
    EXPECT_NE(c, nullptr) << error;
    if (!c) continue;
    EXPECT_EQ(cleggtune_controller_sample_time(c), 0.01);
    for (std::size_t k = 0; k < log.rows.size(); ++k) {
      const double q[6] = {log.At(k, "x"),      log.At(k, "y"),      log.At(k, "psi"),
                           log.At(k, "theta1"), log.At(k, "theta2"), log.At(k, "theta3")};
      const double hd[3] = {log.At(k, "hd_x"), log.At(k, "hd_y"), log.At(k, "hd_z")};
      const double hd_dot[3] = {log.At(k, "hd_dot_x"), log.At(k, "hd_dot_y"), log.At(k, "hd_dot_z")};
      const double em[3] = {log.At(k, "em_x"), log.At(k, "em_y"), log.At(k, "em_z")};
      const double logged[5] = {log.At(k, "U_u"), log.At(k, "U_omega"), log.At(k, "U_dth1"), log.At(k, "U_dth2"),
                                log.At(k, "U_dth3")};
      // The study's reference is the logged one.
      double h_ref[3], v_ref[3];
      cleggtune_controller_reference(c, log.At(k, "t"), h_ref, v_ref);
      double command[5];
      const int rc = noisy ? cleggtune_controller_step_error(c, q, em, hd_dot, command)
                           : cleggtune_controller_step(c, q, hd, hd_dot, command);
      const bool same = std::memcmp(h_ref, hd, sizeof hd) == 0 && std::memcmp(v_ref, hd_dot, sizeof hd_dot) == 0 &&
                        rc == 0 && std::memcmp(command, logged, sizeof logged) == 0;
      if (!same) {  // the first difference only
        ADD_FAILURE() << "sample " << k << ": rc " << rc << ", U_u " << command[0] << " vs logged " << logged[0]
                      << ", hd_x " << h_ref[0] << " vs logged " << hd[0];
        break;
      }
      ++compared;
    }
    cleggtune_controller_free(c);
  }
  return compared;
}

class RuntimeReplay : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = FreshTestDirectory("cleggtune-replay"); }
  void TearDown() override { fs::remove_all(dir_); }

  void Simulate(const std::string& study) {
    std::ofstream(dir_ / "study.yaml") << study;
    const auto r = RunCli("simulate " + (dir_ / "study.yaml").string() + " --out " + (dir_ / "out").string(), dir_);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  fs::path dir_;
};

TEST_F(RuntimeReplay, EveryTypeReplaysBitForBitWithoutNoise) {
  Simulate(Study(0.0, "dynamic"));
  const long n = ReplayAll(dir_, false);
  EXPECT_EQ(n, 300L * static_cast<long>(ControllerTypeNames().size()));
  // Without noise the controller was given the true error.
  const Log log = ReadLog(dir_ / "out" / "R_smc_clegg.csv");
  for (std::size_t k = 0; k < log.rows.size(); ++k) EXPECT_EQ(log.At(k, "em_x"), log.At(k, "e_x"));
}

TEST_F(RuntimeReplay, EveryTypeReplaysBitForBitWithMeasurementNoise) {
  Simulate(Study(0.002, "kinematic"));
  const long n = ReplayAll(dir_, true);
  EXPECT_EQ(n, 300L * static_cast<long>(ControllerTypeNames().size()));
  const Log log = ReadLog(dir_ / "out" / "R_smc.csv");
  int differ = 0;
  for (std::size_t k = 0; k < log.rows.size(); ++k) differ += log.At(k, "em_x") != log.At(k, "e_x");
  EXPECT_GT(differ, 250) << "the noise reached the controller's error";
}

TEST_F(RuntimeReplay, LoadNamesTheStudyAndTheMissingController) {
  Simulate(Study(0.0, "kinematic"));
  char error[512] = "";
  EXPECT_EQ(cleggtune_controller_load((dir_ / "out" / "config.yaml").c_str(), "nope", error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("no controller named 'nope'"), std::string::npos) << error;
  EXPECT_NE(std::string(error).find("config.yaml"), std::string::npos) << error;
  EXPECT_EQ(cleggtune_controller_load((dir_ / "missing.yaml").c_str(), nullptr, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("missing.yaml"), std::string::npos) << error;
  // A short buffer gets a truncated, terminated message.
  char small[8];
  std::memset(small, 'x', sizeof small);
  EXPECT_EQ(cleggtune_controller_load((dir_ / "missing.yaml").c_str(), nullptr, small, sizeof small), nullptr);
  EXPECT_EQ(std::strlen(small), 7u);
  // NULL: the first controller.
  cleggtune_controller* c = cleggtune_controller_load((dir_ / "out" / "config.yaml").c_str(), nullptr, error, sizeof error);
  ASSERT_NE(c, nullptr) << error;
  cleggtune_controller_free(c);
}

// Issue 22 item 4: the picked study and the ROS 2 parameter file `pick`
// wrote beside it (results/robust_paper_pick) load to the same law: the
// same reference and, on one trajectory of measurements, the same commands
// bit for bit.
TEST(RuntimeLoad, PickedStudyAndRos2ParameterFileGiveTheSameCommands) {
  const std::string dir = std::string(CLEGGTUNE_SOURCE_DIR) + "/results/robust_paper_pick/";
  for (const char* knee : {"smc_knee", "smc_clegg_knee"}) {
    char error[512] = "";
    cleggtune_controller* study = cleggtune_controller_load((dir + knee + ".yaml").c_str(), nullptr, error, sizeof error);
    ASSERT_NE(study, nullptr) << error;
    cleggtune_controller* ros =
        cleggtune_controller_load((dir + knee + "_ros2_params.yaml").c_str(), nullptr, error, sizeof error);
    ASSERT_NE(ros, nullptr) << error;
    EXPECT_EQ(cleggtune_controller_sample_time(study), cleggtune_controller_sample_time(ros));
    const double Ts = cleggtune_controller_sample_time(study);
    for (int k = 0; k < 2000; ++k) {
      const double t = k * Ts;
      double h1[3], v1[3], h2[3], v2[3];
      cleggtune_controller_reference(study, t, h1, v1);
      cleggtune_controller_reference(ros, t, h2, v2);
      ASSERT_EQ(std::memcmp(h1, h2, sizeof h1), 0) << knee << " t = " << t;
      ASSERT_EQ(std::memcmp(v1, v2, sizeof v1), 0) << knee << " t = " << t;
      // A platform and arm that wander off the reference, so every term acts.
      const double q[6] = {0.05 * std::sin(t), 0.03 * std::cos(0.7 * t), 0.2 * std::sin(0.3 * t),
                           0.1 * std::sin(1.3 * t), 0.7853981633974483 + 0.05 * std::cos(t),
                           -1.5707963267948966 + 0.04 * std::sin(2 * t)};
      double u1[5], u2[5];
      ASSERT_EQ(cleggtune_controller_step(study, q, h1, v1, u1), 0);
      ASSERT_EQ(cleggtune_controller_step(ros, q, h2, v2, u2), 0);
      ASSERT_EQ(std::memcmp(u1, u2, sizeof u1), 0) << knee << " sample " << k;
    }
    cleggtune_controller_free(study);
    cleggtune_controller_free(ros);
  }
}

// The plain-C parameters take waypoints and native-unit limits: a straight
// line at constant speed gives its exact position and velocity; a wheel
// speed limit scales (u, omega) together.
TEST(RuntimeCreate, WaypointsAndWheelLimitsFromPlainParameters) {
  cleggtune_controller_params p;
  cleggtune_controller_params_init(&p);
  const double points[] = {0.0, 0.5, 0.0, 0.6,   // t, x, y, z
                           4.0, 0.9, 0.2, 0.6};
  p.points = points;
  p.point_count = 2;
  p.interpolation = 1;  // linear
  p.wheel_speed_limit = 2.0;
  p.wheel_radius = 0.1;
  p.track_width = 0.4;
  char error[512] = "";
  cleggtune_controller* c = cleggtune_controller_create(&p, error, sizeof error);
  ASSERT_NE(c, nullptr) << error;
  double h[3], v[3];
  cleggtune_controller_reference(c, 1.0, h, v);
  EXPECT_NEAR(h[0], 0.6, 1e-15);
  EXPECT_NEAR(h[1], 0.05, 1e-15);
  EXPECT_NEAR(v[0], 0.1, 1e-15);
  EXPECT_NEAR(v[1], 0.05, 1e-15);
  EXPECT_EQ(v[2], 0.0);
  // Far from the reference: the command saturates at the wheel limit, the
  // faster wheel at exactly 2 rad/s.
  const double q[6] = {-1.0, 1.0, 0.3, 0.0, 0.7853981633974483, -1.5707963267948966};
  double u[5];
  ASSERT_EQ(cleggtune_controller_step(c, q, h, v, u), 0);
  const double right = (u[0] + 0.5 * u[1] * 0.4) / 0.1, left = (u[0] - 0.5 * u[1] * 0.4) / 0.1;
  EXPECT_NEAR(std::max(std::abs(right), std::abs(left)), 2.0, 1e-12);
  cleggtune_controller_free(c);
  p.interpolation = 7;
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("interpolation"), std::string::npos) << error;
}

TEST(RuntimeCreate, InvalidParametersAreRefusedWithTheKey) {
  cleggtune_controller_params p;
  cleggtune_controller_params_init(&p);
  char error[512] = "";
  p.k_d = -1.0;
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("kD = -1 must be >= 0"), std::string::npos) << error;
  cleggtune_controller_params_init(&p);
  p.l2 = 0.0;
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("plant.l2 = 0 must be > 0"), std::string::npos) << error;
  cleggtune_controller_params_init(&p);
  p.type = "pid";
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("unknown type 'pid'"), std::string::npos) << error;
  cleggtune_controller_params_init(&p);
  p.sample_time = 0.0;
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("sample time = 0 must be > 0"), std::string::npos) << error;
  cleggtune_controller_params_init(&p);
  p.edge_time = -2.0;
  EXPECT_EQ(cleggtune_controller_create(&p, error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("reference.edge_time = -2 must be > 0"), std::string::npos) << error;
}

}  // namespace
}  // namespace cleggtune
