// `cleggtune pick` writes a consistent pair: STUDY.yaml and
// STUDY_ros2_params.yaml describe the same pick after every pick, with or
// without --ros2-params (the README's step 4 runs three picks on one --out,
// only the first naming a node; the parameter file once kept the first
// pick beside a study of the third). A pick whose gains make its type a
// simpler law in practice (the robust_paper knee's K_Cl of 3.5e-19) says
// so on stdout and in both files. The results directories are copies of
// committed ones (no tuning run).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/study/ros2_parameters.h"
#include "cleggtune/study/study_config.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;

class PickPair : public ::testing::Test {
 protected:
  void SetUp() override { root_ = testing_util::FreshTestDirectory("cleggtune-pick-pair"); }
  void TearDown() override { fs::remove_all(root_); }

  fs::path Copy(const std::string& name, std::initializer_list<const char*> files) {
    const fs::path dir = root_ / name;
    fs::create_directories(dir);
    for (const char* f : files) fs::copy_file(fs::path(CLEGGTUNE_SOURCE_DIR) / "results" / name / f, dir / f);
    return dir;
  }
  Output Pick(const fs::path& results, const std::string& rule) {
    // From root_, as the README runs it: --out picked.yaml, relative.
    return testing_util::RunCommand("cd '" + root_.string() + "' && '" + CLEGGTUNE_CLI + "' pick '" +
                                        results.string() + "' --controller SMC+Clegg " + rule + " --out picked.yaml",
                                    root_);
  }
  // The study's controller and the parameter file's, which must be the same.
  void ExpectSamePick(double lambda1) {
    const StudyConfig study = LoadStudyConfig((root_ / "picked.yaml").string());
    const StudyConfig params = ReadRos2ParameterFile((root_ / "picked_ros2_params.yaml").string());
    ASSERT_EQ(study.controllers.size(), 1u);
    ASSERT_EQ(params.controllers.size(), 1u);
    const ControllerConfig& a = study.controllers[0];
    const ControllerConfig& b = params.controllers[0];
    EXPECT_EQ(a.type, b.type);
    for (const char* key : {"lambda1", "kD", "delta", "K_Cl"}) EXPECT_EQ(a.Get(key), b.Get(key)) << key;
    EXPECT_EQ(a.lambda1, lambda1);
  }

  fs::path root_;
};

TEST_F(PickPair, EveryPickRewritesBothFilesSoNoParameterFileOfAnEarlierPickIsLeft) {
  const fs::path results = Copy("pareto_paper", {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv",
                                                 "front_SMC_Clegg.csv"});
  // README step 4: the knee with a node, then two picks without one.
  Output o = Pick(results, "--knee --ros2-params clegg_controller");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "wrote picked.yaml and picked_ros2_params.yaml (node clegg_controller)");
  const StudyConfig knee = LoadStudyConfig((root_ / "picked.yaml").string());
  ExpectSamePick(knee.controllers[0].lambda1);
  EXPECT_CONTAINS(ReadText(root_ / "picked_ros2_params.yaml"), "\nclegg_controller:\n");

  o = Pick(results, "--rank 3");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "wrote picked.yaml and picked_ros2_params.yaml (node /**: every node; --ros2-params NODE "
                         "names one)");
  const StudyConfig third = LoadStudyConfig((root_ / "picked.yaml").string());
  ASSERT_NE(third.controllers[0].lambda1, knee.controllers[0].lambda1) << "the test needs two different picks";
  ExpectSamePick(third.controllers[0].lambda1);
  const std::string params = ReadText(root_ / "picked_ros2_params.yaml");
  EXPECT_CONTAINS(params, "\n\"/**\":\n");
  EXPECT_CONTAINS(params, "(rank 3, front row 3)");
  EXPECT_EQ(params.find("clegg_controller"), std::string::npos) << "the first pick's node is left in:\n" << params;
  // Only the pair (and the runner's stderr capture) in the directory: no temporaries.
  for (const auto& e : fs::directory_iterator(root_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "picked.yaml" || name == "picked_ros2_params.yaml" || name == "pareto_paper" ||
                name == "stderr.txt")
        << name;
  }
}

TEST_F(PickPair, APlantedParameterFileThatCannotBeReplacedRefusesThePickBeforeEitherIsWritten) {
  const fs::path results = Copy("pareto_paper", {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv",
                                                 "front_SMC_Clegg.csv"});
  fs::create_directory(root_ / "picked_ros2_params.yaml");  // not a regular file
  const Output o = Pick(results, "--rank 3");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "picked_ros2_params.yaml");
  EXPECT_CONTAINS(o.err, "only ever replaces regular files");
  EXPECT_FALSE(fs::exists(root_ / "picked.yaml"));
}

TEST_F(PickPair, AResetProportionBelowTheSolversResolutionIsReportedAsTheLawWithoutTheReset) {
  // The robust_paper SMC+Clegg knee as it was committed before 2026-12-22's
  // regeneration: K_Cl 3.51718e-19 at lambda1 18.46 (40-s run): 2 lambda1
  // K_Cl T = 5.2e-16, far below rtol 1e-8: plain SMC. The knee row of the
  // copied front is given those gains (the regenerated knee has K_Cl 0
  // exactly), and the row with the largest K_Cl is the one whose reset matters.
  const fs::path results = Copy("robust_paper", {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv",
                                                 "front_SMC_Clegg.csv", "front_SMC_Clegg_nominal.csv"});
  std::string largest_k_cl_rank;
  {
    std::istringstream in(ReadText(results / "front_SMC_Clegg.csv"));
    std::string line, out;
    std::getline(in, line);
    out = line + "\n";
    std::size_t lambda1 = 0, k_cl = 0, knee = 0, rank = 0;
    {
      std::istringstream h(line);
      std::string cell;
      for (std::size_t i = 0; std::getline(h, cell, ','); ++i) {
        if (cell == "lambda1") lambda1 = i;
        if (cell == "K_Cl") k_cl = i;
        if (cell == "knee") knee = i;
        if (cell == "rank") rank = i;
      }
    }
    double largest = -1;
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::istringstream r(line);
      for (std::string cell; std::getline(r, cell, ',');) cells.push_back(cell);
      if (cells.size() > knee && cells[knee] == "1") {
        cells[lambda1] = "18.4640453908";
        cells[k_cl] = "3.51717531504e-19";
      } else if (cells.size() > k_cl && !cells[k_cl].empty() && std::stod(cells[k_cl]) > largest) {
        largest = std::stod(cells[k_cl]);
        largest_k_cl_rank = cells[rank];
      }
      std::string joined;
      for (std::size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
      out += joined + "\n";
    }
    ASSERT_GT(largest, 0.01) << "the front has a row whose reset matters";
    std::ofstream(results / "front_SMC_Clegg.csv", std::ios::binary | std::ios::trunc) << out;
  }
  Output o = Pick(results, "--knee");
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string said = "effectively smc: K_Cl 3.52e-19 acts as 0 (2 lambda1 K_Cl T = 5.2e-16 <= rtol 1e-08, T = 40 s)";
  EXPECT_CONTAINS(o.out, "\n  " + said + "\n");
  EXPECT_CONTAINS(ReadText(root_ / "picked.yaml"), "\n# SMC+Clegg is " + said + ".\n");
  EXPECT_CONTAINS(ReadText(root_ / "picked_ros2_params.yaml"), "\n# SMC+Clegg is " + said + ".\n");
  // A row whose K_Cl matters says nothing of the kind.
  o = Pick(results, "--rank " + largest_k_cl_rank);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out.find("effectively"), std::string::npos) << o.out;
  EXPECT_EQ(ReadText(root_ / "picked.yaml").find("effectively"), std::string::npos);
}

}  // namespace
}  // namespace cleggtune
