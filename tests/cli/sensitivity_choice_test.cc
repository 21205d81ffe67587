// `cleggtune sensitivity` perturbs the controller the user names: on a study
// of several (a tune's knee.yaml: the paper's gains and the knees) it asks
// which, exit 2 with the list, and writes nothing; with --controller it warns
// on stderr, as `simulate` does, when that controller's run does not settle
// (the paper's SMC on robust_paper's scenario oscillates at 1.7 Hz).
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::RunCli;

class SensitivityChoice : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-sensitivity-choice"); }
  void TearDown() override { fs::remove_all(dir_); }
  Output Sensitivity(const std::string& extra) {
    return RunCli("sensitivity '" + knee_ + "' --no-figure --threads 2 --out '" + (dir_ / "out").string() + "'" + extra,
                  dir_);
  }
  fs::path dir_;
  const std::string knee_ = std::string(CLEGGTUNE_SOURCE_DIR) + "/results/robust_paper/knee.yaml";
};

TEST_F(SensitivityChoice, AStudyOfSeveralControllersNeedsControllerAndListsThem) {
  const Output o = Sensitivity("");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, knee_ + ": --controller: the study has 4 controllers: say which to perturb with "
                                 "--controller NAME (one of SMC, SMC+Clegg, SMC knee, SMC+Clegg knee)");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const Output unknown = Sensitivity(" --controller 'SMC kne'");
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  EXPECT_CONTAINS(unknown.err, "no controller named 'SMC kne' (the study's: SMC, SMC+Clegg, SMC knee, SMC+Clegg knee)");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(SensitivityChoice, ABaseRunThatDoesNotSettleIsWarnedAbout) {
  Output o = Sensitivity(" --controller SMC");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "warning: SMC does not settle: max ||e|| over the last 10 s is ");
  EXPECT_CONTAINS(o.err, "(the elasticities describe the gains around that run)");
  EXPECT_CONTAINS(o.out, "SMC at its gains: ok");
  o = Sensitivity(" --controller 'SMC knee' --overwrite");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.err.find("warning"), std::string::npos) << o.err;
  EXPECT_CONTAINS(o.out, "SMC knee at its gains: ok");
}

}  // namespace
}  // namespace cleggtune
