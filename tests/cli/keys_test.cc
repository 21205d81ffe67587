// `cleggtune keys`: the reference of every config key comes from the
// declarations, docs/keys.md is its Markdown form, and every key is documented.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/study/study_config.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/tuning/recipe.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;

// Each test's own directory for the CLI's captured stderr: tests that
// shared the temp directory itself raced on one stderr.txt under ctest -j.
struct ScratchDir {
  fs::path path = cleggtune::testing_util::FreshTestDirectory("cleggtune-keys");
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(Keys, DocsKeysMdIsTheGeneratedReference) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  const auto o = RunCli("keys --markdown", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string committed = ReadText(fs::path(CLEGGTUNE_SOURCE_DIR) / "docs/keys.md");
  EXPECT_EQ(committed, o.out) << "docs/keys.md drifted from the code: regenerate it with "
                                 "`build/cleggtune keys --markdown > docs/keys.md`";
}

TEST(Keys, EveryKeyHasADoc) {
  for (const auto& rows : {cleggtune::StudyKeys(), cleggtune::tuning::RecipeKeysDoc(), cleggtune::ReproduceKeysDoc(),
                           cleggtune::IdentifyKeysDoc(), cleggtune::ExciteKeysDoc()}) {
    for (const cleggtune::KeyDoc& r : rows) EXPECT_FALSE(r.doc.empty()) << r.path;
  }
}

TEST(Keys, ASectionAloneAndAnUnknownSectionWithASuggestion) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  auto o = RunCli("keys recipe", dir);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("budget.evaluations"), std::string::npos);
  EXPECT_EQ(o.out.find("simulation.sample_time"), std::string::npos);
  o = RunCli("keys recipie", dir);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("did you mean 'recipe'?"), std::string::npos) << o.err;
}

// The identification and excitation study keys come from their schema
// declarations (ident/identify_study_keys.cc, ident/excite_study_keys.cc),
// each section alone.
TEST(Keys, IdentifyAndExciteSections) {
  const ScratchDir scratch;
  const fs::path& dir = scratch.path;
  auto o = RunCli("keys identify", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  for (const char* key : {"logs", "logs[].path", "logs[].columns.t_command", "logs[].topics.odometry",
                          "identification.loss_scale", "identification.bounds.B1.min", "identification.derivative.window",
                          "identification.max_condition", "plots"}) {
    EXPECT_NE(o.out.find(key), std::string::npos) << key << "\n" << o.out;
  }
  EXPECT_EQ(o.out.find("excitation.sample_time"), std::string::npos) << "excite's keys belong to `keys excite`";
  EXPECT_EQ(o.out.find("budget.evaluations"), std::string::npos);
  o = RunCli("keys excite", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  for (const char* key : {"output", "plant.B", "excitation.sample_time", "excitation.u_ref.prbs_order",
                          "excitation.omega_ref.frequencies", "noise.outlier_fraction"}) {
    EXPECT_NE(o.out.find(key), std::string::npos) << key << "\n" << o.out;
  }
  EXPECT_EQ(o.out.find("identification.loss"), std::string::npos);
  o = RunCli("keys identfy", dir);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("did you mean 'identify'?"), std::string::npos) << o.err;
}

}  // namespace
