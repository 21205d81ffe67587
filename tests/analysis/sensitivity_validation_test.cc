// `cleggtune sensitivity` runs only what the controller type accepts: a
// controller outside its type's ranges is refused before any run, a step
// that would leave a gain's range is not run (and said so), and plant
// samples must be finite numbers with B1, B2 > 0 (the file, line and
// column in the message, exit 2, nothing written).
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/analysis/sensitivity.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/robust.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

StudyConfig ShortStudy(const std::string& controller) {
  return ParseStudyConfig("name: s\nsimulation: {duration: 0.5}\ncontrollers:\n  - " + controller + "\n", "s.yaml");
}

TEST(SensitivityValidation, AControllerOutsideItsTypesRangesIsRefusedBeforeAnyRun) {
  StudyConfig study = ShortStudy("{name: C, type: smc_clegg}");
  study.controllers[0].k_d = -5;  // edited after loading: the library checks again
  SensitivityOptions options;
  options.threads = 1;
  try {
    RunSensitivity(study, options);
    FAIL() << "not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "controller 'C'");
    EXPECT_CONTAINS(e.what(), "kD");
  }
  study.controllers[0].k_d = 11.5;
  options.plant_samples = {{0.26, 0.25, std::nan(""), 1.0, 0.0, 1.0}};
  try {
    RunSensitivity(study, options);
    FAIL() << "not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "plant sample 1: B3");
  }
}

TEST(SensitivityValidation, StepsThatLeaveTheTypesRangeAreNotRun) {
  // K_Cl = 1: +5 % and +10 % are outside [0, 1].
  const StudyConfig study = ShortStudy("{name: C, type: smc_clegg, K_Cl: 1}");
  SensitivityOptions options;
  options.threads = 2;
  options.gains = {"K_Cl"};
  const SensitivityResult r = RunSensitivity(study, options);
  ASSERT_EQ(r.gains.size(), 1u);
  const GainSensitivity& g = r.gains[0];
  ASSERT_EQ(g.in_domain.size(), 4u);
  EXPECT_TRUE(g.in_domain[0]);
  EXPECT_TRUE(g.in_domain[1]);
  EXPECT_FALSE(g.in_domain[2]);
  EXPECT_FALSE(g.in_domain[3]);
  EXPECT_CONTAINS(g.note, "outside the gain's range at 5 %");
}

TEST(SensitivityValidation, PlantSamplesMustBeFiniteWithPositiveB1AndB2) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-sensitivity-validation");
  const fs::path samples = dir / "samples.csv";
  const std::string header = "sample,B1,B2,B3,B4,B5,B6\n0,0.26,0.25,-5e-4,1.0,0.003,1.08\n";
  struct Case {
    std::string row, message;
  } cases[] = {
      {"1,0.26,0.25,nan,1.0,0.003,1.08\n", ":3: B3: not a finite number: 'nan'"},
      {"1,0.26,0.25,-5e-4,inf,0.003,1.08\n", ":3: B4: not a finite number: 'inf'"},
      {"1,0,0.25,-5e-4,1.0,0.003,1.08\n", ":3: B1: must be > 0 (it divides eq. 9), got 0"},
      {"1,0.26,0.25,-5e-4,1.0,0.003\n", ":3: expected 7 fields, got 6"},
  };
  const std::string study = (fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/paper.yaml").string();
  for (const Case& c : cases) {
    std::ofstream(samples) << header << c.row;
    try {
      tuning::ReadPlantSamplesCsv(samples.string());
      ADD_FAILURE() << c.row << ": not refused";
    } catch (const ConfigError& e) {
      EXPECT_CONTAINS(e.what(), samples.string() + c.message);
    }
    const testing_util::Output o = testing_util::RunCli(
        "sensitivity '" + study + "' --plant-samples '" + samples.string() + "' --no-figure --out '" +
            (dir / "out").string() + "'",
        dir);
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_CONTAINS(o.err, samples.string() + c.message);
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune
