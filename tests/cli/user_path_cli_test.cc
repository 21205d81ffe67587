// The user's path and native limits end to end: the example study runs as
// printed in its header, a from_log study replays a simulate --out log, and
// a bad path file is exit code 2 naming the CSV's line and column with
// nothing written.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;

using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;

class UserPathCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-user-path"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(UserPathCli, ThePickAndPlaceExampleRunsAsPrinted) {
  const std::string study = std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/pick_and_place.yaml";
  const Output o = RunCli("simulate '" + study + "' --json", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& run : j["runs"]) {
    EXPECT_EQ(run["status"], "ok") << run["controller"];
    EXPECT_LT(run["max_error"].get<double>(), 0.05) << run["controller"];
  }
}

TEST_F(UserPathCli, FromLogReplaysTheReferenceOfALoggedRun) {
  Write("square.yaml", "name: square\nsimulation: {duration: 4, integrator: {method: erk}}\n"
                       "reference: {edge_time: 1, side: 0.2}\n"
                       "controllers:\n  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}\n");
  Output o = RunCli("simulate '" + (dir_ / "square.yaml").string() + "' --out '" + (dir_ / "run").string() + "'", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  Write("replay.yaml", "name: replay\nsimulation: {duration: 4, integrator: {method: erk}}\n"
                       "reference: {type: from_log, file: run/SMC.csv, interpolation: linear}\n"
                       "controllers:\n  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}\n");
  o = RunCli("simulate '" + (dir_ / "replay.yaml").string() + "' --out '" + (dir_ / "replay").string() + "'", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  // The replay's logged hd is the original's (both written with 10 digits).
  const std::string a = ReadText(dir_ / "run/SMC.csv"), b = ReadText(dir_ / "replay/SMC.csv");
  auto hd_of_row = [](const std::string& csv, int row) {
    std::size_t at = 0;
    for (int r = 0; r <= row; ++r) at = csv.find('\n', at) + 1;
    std::string line = csv.substr(at, csv.find('\n', at) - at);
    std::size_t end = 0;
    for (int field = 0; field < 4; ++field) end = line.find(',', end) + 1;
    return line.substr(0, end);  // t, hd_x, hd_y, hd_z
  };
  for (int row : {0, 1, 99, 100, 150, 250, 399}) EXPECT_EQ(hd_of_row(a, row), hd_of_row(b, row)) << row;
  // The resolved config carries the points inline, no file.
  const std::string config = ReadText(dir_ / "replay/config.yaml");
  EXPECT_NE(config.find("  points: [[0, "), std::string::npos);
  EXPECT_EQ(config.find("file:"), std::string::npos);
}

TEST_F(UserPathCli, ABadPathFileIsExitCodeTwoNamingItsLineAndColumn) {
  Write("p.csv", "t,x,y,z\n0,0.48,0,0.6\n1,0.5,abc,0.6\n");
  Write("bad.yaml", "name: bad\nreference: {type: waypoints, file: p.csv}\n");
  const fs::path out = dir_ / "out";
  const Output o = RunCli("simulate '" + (dir_ / "bad.yaml").string() + "' --out '" + out.string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find((dir_ / "p.csv").string() + ":3: y: not a number: 'abc'"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
