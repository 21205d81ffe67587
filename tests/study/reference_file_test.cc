// reference.type waypoints / from_log read through the study file: a CSV of
// t,x,y,z relative to the study file, the log `simulate --out` writes, the
// absent disturbance block, and the file:line errors of a bad file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "cleggtune/common/config_error.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/study/study_config.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

class ReferenceFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-reference-file"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  ConfigError Error(const std::string& study_text) {
    const fs::path study = Write("study.yaml", study_text);
    try {
      LoadStudyConfig(study.string());
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "no ConfigError";
    return ConfigError("", 0, "", "");
  }
  fs::path dir_;
};

TEST_F(ReferenceFile, WaypointsFromACsvRelativeToTheStudyFile) {
  Write("paths/pick.csv", "t,x,y,z\n0,0.48,0,0.6\n2,0.6,0.1,0.5\n4,0.7,0.1,0.4\n");
  const fs::path study = Write("studies/pick.yaml", "name: pick\nreference: {type: waypoints, file: ../paths/pick.csv}\n");
  const StudyConfig s = LoadStudyConfig(study.string());
  ASSERT_EQ(s.scenario.reference.points.size(), 3u);
  EXPECT_EQ(s.scenario.reference.points[1], (Waypoint{2, 0.6, 0.1, 0.5}));
  EXPECT_EQ(s.scenario.reference.file, "");  // read: the resolved config carries the points
  EXPECT_TRUE(s.scenario.disturbances.empty());
  EXPECT_NE(ToYaml(s).find("points: [[0, 0.48, 0, 0.6], [2, 0.6, 0.1, 0.5], [4, 0.7, 0.1, 0.4]]"), std::string::npos)
      << ToYaml(s);
  // A study that states its disturbances keeps them.
  const fs::path with = Write("studies/with.yaml",
                              "name: with\nreference: {type: waypoints, file: ../paths/pick.csv}\n"
                              "disturbances:\n  - {start: 1, end: 1.5, input: [0.1, 0, 0, 0, 0]}\n");
  EXPECT_EQ(LoadStudyConfig(with.string()).scenario.disturbances.size(), 1u);
  // The paper's square keeps the paper's default pulse.
  EXPECT_EQ(LoadStudyConfig(Write("square.yaml", "name: sq\n").string()).scenario.disturbances.size(), 1u);
}

// from_log of the log simulate --out writes follows the logged hd.
TEST_F(ReferenceFile, FromLogReproducesTheLoggedReference) {
  Scenario sc;
  sc.simulation.duration = 6.0;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  sc.reference.edge_time = 2.0;
  sc.reference.side = 0.2;
  const ClosedLoop loop(sc);
  RunOptions options;
  options.record_log = true;
  const RunResult run = loop.Run(DefaultControllers()[0], options);
  ASSERT_TRUE(run.log);
  Write("run/SMC.csv", RunLogCsv(run));
  const fs::path study =
      Write("replay.yaml", "name: replay\nsimulation: {duration: 6}\n"
                           "reference: {type: from_log, file: run/SMC.csv, interpolation: linear}\n");
  const StudyConfig s = LoadStudyConfig(study.string());
  ASSERT_EQ(s.scenario.reference.points.size(), run.log->t.size());
  const ClosedLoop replay(s.scenario);
  for (std::size_t k = 0; k < run.log->t.size(); ++k) {
    // The log has 10 significant digits.
    const TaskVector hd = run.log->hd[k];
    EXPECT_NEAR((replay.reference().At(run.log->t[k]).position - hd).norm(), 0.0, 1e-9) << k;
  }
  // Inside an edge the logged velocity too.
  EXPECT_NEAR((replay.reference().At(1.005).velocity - run.log->hd_dot[100]).norm(), 0.0, 1e-7);
}

TEST_F(ReferenceFile, BadFilesGiveTheirFileAndLine) {
  const std::string study = "name: bad\nreference: {type: waypoints, file: p.csv}\n";
  const fs::path csv = Write("p.csv", "t,x,y,z\n0,0,0,0\n1,0.1,abc,0\n");
  ConfigError e = Error(study);
  EXPECT_EQ(e.file(), csv.string());
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "y");
  EXPECT_NE(std::string(e.what()).find("not a number: 'abc'"), std::string::npos) << e.what();

  Write("p.csv", "t,x,y,z\n0,0,0,0\n1,0.1,0,0\n1,0.2,0,0\n");
  e = Error(study);
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "t");
  EXPECT_NE(std::string(e.what()).find("is not after the previous row's"), std::string::npos) << e.what();

  Write("p.csv", "time,x,y,z\n0,0,0,0\n1,0.1,0,0\n");
  e = Error(study);
  EXPECT_EQ(e.line(), 1);
  EXPECT_NE(std::string(e.what()).find("no column 't'"), std::string::npos) << e.what();

  Write("p.csv", "t,x,y,z\n0,0,0,0\n");
  EXPECT_NE(std::string(Error(study).what()).find("needs at least 2 rows"), std::string::npos);

  Write("p.csv", "t,x,y,z\n0,0,0,0\n1,0.1,0\n");
  e = Error(study);
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "z");

  // More rows than a resolved config can carry back: refused at the first one too many.
  std::string many = "t,x,y,z\n";
  for (int k = 0; k <= 200000; ++k) many += std::to_string(k) + ",0,0,0\n";
  Write("p.csv", many);
  e = Error(study);
  EXPECT_EQ(e.line(), 200002);
  EXPECT_NE(std::string(e.what()).find("more than 200000 rows (200001)"), std::string::npos) << e.what();

  fs::remove(csv);
  e = Error(study);
  EXPECT_EQ(e.file(), csv.string());
  EXPECT_NE(std::string(e.what()).find("p.csv"), std::string::npos);
}

TEST_F(ReferenceFile, BadKeysNameTheStudyLine) {
  ConfigError e = Error("name: bad\nreference:\n  type: waypoints\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("type waypoints needs points"), std::string::npos) << e.what();
  e = Error("name: bad\nreference:\n  type: waypoints\n  points: [[0, 0, 0, 0], [0, 1, 1, 1]]\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "reference.points");
  EXPECT_NE(std::string(e.what()).find("point 1: t = 0.000000 s is not after"), std::string::npos) << e.what();
  e = Error("name: bad\nreference:\n  type: waypoints\n  points: [[0, 0, 0]]\n");
  EXPECT_EQ(e.line(), 4);
  e = Error("name: bad\nreference:\n  type: waypoints\n  interpolation: spline\n  points: [[0, 0, 0, 0], [1, 0, 0, 0]]\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(std::string(e.what()).find("pchip | linear | cubic"), std::string::npos) << e.what();
  e = Error("name: bad\nreference:\n  points: [[0, 0, 0, 0], [1, 0, 0, 0]]\n");
  EXPECT_NE(std::string(e.what()).find("belong to type waypoints or from_log"), std::string::npos) << e.what();
  e = Error("name: bad\nreference: {type: waypoints, file: a.csv, points: [[0, 0, 0, 0], [1, 0, 0, 0]]}\n");
  EXPECT_NE(std::string(e.what()).find("give points or file, not both"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace cleggtune
