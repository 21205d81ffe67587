// plant.input_delay and the delay margin through the CLI: simulate sees the
// latency, `simulate --delay-margin` reports both readings (docs/json.md),
// and metrics.json stays the object without them.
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
using cleggtune::testing_util::RunCli;

class DelayMarginCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-delay"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

std::string Study(const std::string& plant) {
  return "name: short\n"
         "simulation: {duration: 3, integrator: {method: erk}}\n" +
         plant +
         "controllers:\n"
         "  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}\n"
         "  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}\n";
}

TEST_F(DelayMarginCli, SimulateSeesTheLatency) {
  const Output a = RunCli("simulate " + Write("a.yaml", Study("")).string() + " --json", dir_);
  const Output b =
      RunCli("simulate " + Write("b.yaml", Study("plant: {input_delay: 0.015}\n")).string() + " --json", dir_);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(jb["runs"][i]["IAE"].get<double>(), 1.1 * ja["runs"][i]["IAE"].get<double>()) << i;
    EXPECT_FALSE(ja["runs"][i].contains("delay_margin"));
  }
}

TEST_F(DelayMarginCli, SimulateDelayMarginReportsBothReadings) {
  const fs::path study = Write("k.yaml", Study("plant: {platform: kinematic}\n"));
  const fs::path out = dir_ / "out";
  const Output o = RunCli("simulate " + study.string() + " --json --delay-margin --out " + out.string(), dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["delay_margin_criterion"]["max_error_bound"], 0.2);
  EXPECT_EQ(j["delay_margin_criterion"]["tolerance"], 0.001);
  for (int i = 0; i < 2; ++i) {
    const auto& m = j["runs"][i]["delay_margin"];
    EXPECT_EQ(m["plant_input_delay"], 0.0);
    EXPECT_TRUE(m["simulated"]["tracks_without"].get<bool>());
    EXPECT_GT(m["simulated"]["margin"].get<double>(), 0.01);
    EXPECT_LT(m["simulated"]["margin"].get<double>(), 0.25);
    // The check gains on the kinematic platform: the linearised crossing
    // near 84 ms (tests/analysis/delay_margin_test.cc).
    EXPECT_NEAR(m["flow"]["margin"].get<double>(), 0.084, 2e-3);
    EXPECT_EQ(m["linearised"], i == 0 ? m["flow"]["margin"]
                                      : nlohmann::json(std::min(m["flow"]["margin"].get<double>(),
                                                                m["reset_every_sample"]["margin"].get<double>())));
  }
  EXPECT_FALSE(j["runs"][0]["delay_margin"].contains("reset_every_sample"));
  EXPECT_TRUE(j["runs"][1]["delay_margin"].contains("reset_every_sample"));
  // metrics.json is simulate's object without the margins.
  std::ifstream in(out / "metrics.json");
  const auto metrics = nlohmann::json::parse(in);
  EXPECT_FALSE(metrics["runs"][0].contains("delay_margin"));
  EXPECT_FALSE(metrics.contains("delay_margin_criterion"));
  // The text form says the same in one line per controller.
  const Output t = RunCli("simulate " + study.string() + " --delay-margin", dir_);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("SMC: delay margin beyond plant.input_delay 0 ms: simulated "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("(reset_every_sample)"), std::string::npos) << t.out;
}

}  // namespace
