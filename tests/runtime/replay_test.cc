// Proof of sameness (docs/runtime.md): `simulate --out` logs every sample's
// measured q, reference hd, hd_dot, the error the controller was given (em)
// and its command U, round-trip exact; replayed through the C API of
// cleggtune/runtime.h, every controller type gives the logged commands to
// the last bit. Without noise the replay is the step (q, h_ref,
// v_ref); with measurement noise (noise on the measured end-effector
// position, hence on e, not on q) it is cleggtune_controller_step_error on
// the logged em, what the simulated controller saw.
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
