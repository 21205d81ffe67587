// The shipped example studies (studies/validate_{inside,outside}.yaml) over
// the closed-loop MCAP fixtures of tests/data/validate (written by the npm
// MCAP/CDR writer, tests/data/validate/README.md): exactly the model is
// inside its band, the other plant outside, and a joint name the
// recording lacks is an error naming the key and the names it has.
// (Skipped where the fixtures are not in the tree.)
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

class ValidateFixtureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSource / "tests/data/validate/inside.mcap") ||
        !fs::exists(kSource / "tests/data/validate/outside.mcap"))
      GTEST_SKIP() << "tests/data/validate/{inside,outside}.mcap are not in this tree";
    dir_ = testing_util::FreshTestDirectory("cleggtune-validate-fixture");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  testing_util::Output Validate(const std::string& study, const std::string& flags) {
    return testing_util::RunCli("validate '" + (kSource / study).string() + "' --out '" + (dir_ / "out").string() +
                                    "' --overwrite " + flags,
                                dir_);
  }
  fs::path dir_;
};

TEST_F(ValidateFixtureTest, ExactlyTheModelIsInsideAndAchievedEqualsPredicted) {
  const auto o = Validate("studies/validate_inside.yaml", "--json --require-within-band");
  ASSERT_EQ(o.code, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["verdict"], "inside");
  EXPECT_EQ(j["logs"][0]["reference"], "recorded");
  // TVu_D and resets from the law replayed on the bag's pose and joints, whose
  // commands are the recorded ones (the fixture's robot ran this law).
  EXPECT_LT(j["logs"][0]["replay_max_difference"].get<double>(), 1e-9);
  for (const auto& m : j["logs"][0]["metrics"]) {
    EXPECT_TRUE(m["recorded"].get<bool>()) << m["name"];
    const double a = m["achieved"], p = m["predicted"];
    // Stamps at the controller instants, float64 fields: the solver's tolerance.
    EXPECT_NEAR(a, p, 1e-6 * std::max(1.0, std::abs(p))) << m["name"];
    EXPECT_EQ(m["verdict"], "inside") << m["name"];
  }
  // The diagnosis (valf's DiagnoseModel): the recording agrees with the model.
  EXPECT_TRUE(j["diagnosis"]["ran"].get<bool>()) << j["diagnosis"];
  EXPECT_TRUE(j["diagnosis"]["moved"].empty()) << j["diagnosis"];
}

TEST_F(ValidateFixtureTest, AnotherPlantIsOutsideAndFailsTheBench) {
  const auto o = Validate("studies/validate_outside.yaml", "--json --require-within-band");
  EXPECT_EQ(o.code, 1) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["verdict"], "outside");
  EXPECT_EQ(j["logs"][0]["metrics"][0]["verdict"], "worse");
  // The diagnosis names what the truth changed: B1, B2 and the latency.
  ASSERT_TRUE(j["diagnosis"]["ran"].get<bool>()) << j["diagnosis"];
  const auto& moved = j["diagnosis"]["moved"];
  for (const char* name : {"B1", "B2", "input_delay"})
    EXPECT_NE(std::find(moved.begin(), moved.end(), name), moved.end()) << name << " in " << moved;
  EXPECT_EQ(j["diagnosis"]["next_step"], "re-identify");
}

TEST_F(ValidateFixtureTest, AJointNameTheRecordingLacksNamesTheKeyAndItsNames) {
  const fs::path study = dir_ / "bad.yaml";
  std::ofstream(study) << "name: bad\nscenario: " << (kSource / "tests/data/validate/knee_controller.yaml").string()
                       << "\nplant: " << (kSource / "results/identify_platform/identified.yaml").string()
                       << "\nlogs:\n  - {path: " << (kSource / "tests/data/validate/inside.mcap").string()
                       << ", joint_names: [joint1, joint2, wrist]}\n";
  const auto o = testing_util::RunCli("validate '" + study.string() + "' --out '" + (dir_ / "out").string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("logs[0].joint_names:"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("topic /joint_states has no name 'wrist'; its names: 'joint1', 'joint2', 'joint3'"),
            std::string::npos)
      << o.err;
}

}  // namespace
}  // namespace cleggtune
