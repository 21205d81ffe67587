// What a new user meets on the command line: a misspelt command or option
// is answered with the right one (exit 2, nothing run), --version names the
// libraries, and the long commands print progress with a rate and time left.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/versions.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::RunCli;

class CliUsability : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-usability");
    std::ofstream(dir_ / "short.yaml") << "name: short\nsimulation: {duration: 2, integrator: {method: erk}}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliUsability, AMisspeltCommandSuggestsTheRightOne) {
  Output o = RunCli("simualte short.yaml", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("error: unknown command 'simualte' (did you mean 'simulate'?)"), std::string::npos)
      << o.err;
  EXPECT_EQ(o.out, "");
  o = RunCli("reprodcue", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("(did you mean 'reproduce'?)"), std::string::npos) << o.err;
  // Nothing close: the list of commands instead.
  o = RunCli("frobnicate", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err.find("did you mean"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("the commands are bag-info, compare, completion, excite, help, identify, keys, pick, reproduce, sensitivity, simulate, tune, validate"),
            std::string::npos)
      << o.err;
}

TEST_F(CliUsability, AMisspeltOptionSuggestsTheRightOneAndNothingRuns) {
  const fs::path out = dir_ / "out";
  Output o = RunCli("simulate short.yaml --jsn --out " + out.string(), dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("error: unknown option '--jsn' for 'simulate' (did you mean '--json'?)"), std::string::npos)
      << o.err;
  EXPECT_FALSE(fs::exists(out));
  // Before the positional, with an attached value, and on another command.
  o = RunCli("simulate --ot=" + out.string() + " short.yaml", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("unknown option '--ot' for 'simulate' (did you mean '--out'?)"), std::string::npos) << o.err;
  o = RunCli("tune short.yaml --evaluation 5", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("unknown option '--evaluation' for 'tune' (did you mean '--evaluations'?)"),
            std::string::npos)
      << o.err;
  // Nothing close: the command's options are listed.
  o = RunCli("simulate short.yaml --zzzzzz", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("its options are --help, -h, --json, --out, --plot"), std::string::npos) << o.err;
  // A root option, misspelt.
  o = RunCli("--verison", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("unknown option '--verison' (did you mean '--version'?)"), std::string::npos) << o.err;
  // A negative number is a value, not an unknown option: CLI11's own check answers.
  o = RunCli("tune short.yaml --seconds -1", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err.find("unknown option"), std::string::npos) << o.err;
}

TEST_F(CliUsability, VersionNamesTheLibraries) {
  const Output o = RunCli("--version", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(std::regex_search(o.out, std::regex("^cleggtune [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << o.out;
  for (const auto& [name, version] : cleggtune::ComponentVersions()) {
    EXPECT_TRUE(std::regex_match(version, std::regex("[0-9]+\\.[0-9]+\\.[0-9]+"))) << name << " " << version;
    EXPECT_NE(o.out.find(name + " " + version), std::string::npos) << name << "\n" << o.out;
  }
  EXPECT_NE(o.out.find("CLI11 2."), std::string::npos) << o.out;
}

TEST_F(CliUsability, TuneProgressCountsEvaluationsWithRateAndTimeLeft) {
  // Two controllers, 60 evaluations each: one unit over the whole study.
  std::ofstream(dir_ / "tune.yaml") << R"(name: tiny_tune
simulation: {duration: 2, integrator: {method: erk}}
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}
tuning: {front: {search: classic, points: 4}, budget: {evaluations: 60, seconds: 60, starts: 1}}
)";
  const Output o = RunCli("tune " + (dir_ / "tune.yaml").string() + " --no-figure --threads 2 --out " + (dir_ / "out").string(), dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  // stderr is not a terminal here: plain lines.
  EXPECT_TRUE(std::regex_search(o.err, std::regex("SMC \\(1/2\\): [a-z ]+, [0-9]+/60 evaluations"))) << o.err;
  EXPECT_TRUE(std::regex_search(o.err, std::regex("SMC\\+Clegg \\(2/2\\): [a-z ]+, [0-9]+/60 evaluations"))) << o.err;
  EXPECT_TRUE(std::regex_search(o.err, std::regex("[0-9.]+ evaluations/s, [0-9.]+ (s|min [0-9]+ s) left"))) << o.err;
  EXPECT_EQ(o.err.find('\r'), std::string::npos);
}

}  // namespace
