// The `cleggtune simulate` command end to end: JSON contract (SPEC §5),
// --out files, and bad input -> exit code 2 with nothing written.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;

using cleggtune::testing_util::Output;
using cleggtune::testing_util::RunCli;


class SimulateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-cli");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

const char* kShortStudy = R"(name: short
simulation: {duration: 5, integrator: {method: erk}}
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}
)";

TEST_F(SimulateCli, JsonHasTheSpecKeysPerController) {
  const auto study = Write("short.yaml", kShortStudy);
  const Output o = RunCli("simulate " + study.string() + " --json", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["study"], "short");
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& r : j["runs"]) {
    for (const char* key : {"controller", "status", "IAE", "ISE", "TVu", "TVu_D", "max_error",
                            "resets", "wall_ms"})
      EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_EQ(r["status"], "ok");
    EXPECT_GT(r["IAE"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["runs"][0]["controller"], "SMC");
  EXPECT_EQ(j["runs"][0]["resets"], 0);
  EXPECT_GT(j["runs"][1]["resets"].get<int>(), 0);
}

TEST_F(SimulateCli, OutWritesLogsMetricsAndTheResolvedConfig) {
  const auto study = Write("short.yaml", kShortStudy);
  const fs::path out = dir_ / "out";
  const Output o = RunCli("simulate " + study.string() + " --out " + out.string(), dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(out / "SMC.csv"));
  EXPECT_TRUE(fs::exists(out / "SMC_Clegg.csv"));
  EXPECT_TRUE(fs::exists(out / "metrics.json"));
  ASSERT_TRUE(fs::exists(out / "config.yaml"));
  // 500 samples + header
  std::ifstream csv(out / "SMC.csv");
  std::string line;
  int lines = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("t,hd_x,hd_y,hd_z,", 0), 0u) << line;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 500);
  // The resolved config runs again to the same metrics.
  const Output again = RunCli("simulate " + (out / "config.yaml").string() + " --json", dir_);
  ASSERT_EQ(again.code, 0) << again.err;
  std::ifstream mj(out / "metrics.json");
  const auto first = nlohmann::json::parse(mj);
  const auto second = nlohmann::json::parse(again.out);
  EXPECT_EQ(first["runs"][1]["IAE"], second["runs"][1]["IAE"]);
  EXPECT_EQ(first["runs"][1]["resets"], second["runs"][1]["resets"]);
}

TEST_F(SimulateCli, BadInputExitsWithTwoAndWritesNothing) {
  const fs::path out = dir_ / "out";
  const auto typo = Write("typo.yaml", "name: t\nsimulation:\n  sample_tme: 0.01\n");
  Output o = RunCli("simulate " + typo.string() + " --out " + out.string(), dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("typo.yaml:3"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("simulation.sample_tme"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("did you mean 'sample_time'"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));

  const auto kcl = Write("kcl.yaml",
                         "controllers:\n  - {name: C, type: smc_clegg, K_Cl: 1.5}\n");
  o = RunCli("simulate " + kcl.string(), dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("kcl.yaml:2"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("K_Cl"), std::string::npos) << o.err;

  o = RunCli("simulate " + (dir_ / "missing.yaml").string(), dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("missing.yaml"), std::string::npos) << o.err;

  o = RunCli("simulate", dir_);  // no study: a usage error
  EXPECT_EQ(o.code, 2);
}

TEST_F(SimulateCli, ExistingOutputSurvivesABadStudy) {
  const auto study = Write("short.yaml", kShortStudy);
  const fs::path out = dir_ / "out";
  ASSERT_EQ(RunCli("simulate " + study.string() + " --out " + out.string(), dir_).code, 0);
  std::ifstream before_in(out / "metrics.json");
  std::stringstream before;
  before << before_in.rdbuf();
  const auto bad = Write("bad.yaml", "simulation: {sample_time: -1}\n");
  EXPECT_EQ(RunCli("simulate " + bad.string() + " --out " + out.string(), dir_).code, 2);
  std::ifstream after_in(out / "metrics.json");
  std::stringstream after;
  after << after_in.rdbuf();
  EXPECT_EQ(before.str(), after.str());
}

TEST_F(SimulateCli, ShippedPaperStudyRuns) {
  const Output o = RunCli("simulate " + std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/paper.yaml --json", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["study"], "paper");
  EXPECT_EQ(j["runs"].size(), 2u);
}

}  // namespace
