// The reset family's controller types in a study file: their keys are read
// and written back, their ranges are refused with file:line, and a key of
// another type (kD on sta, pole on smc_clegg) is named as such.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/study/study_config.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

class FamilyFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-family");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& text) {
    const fs::path p = dir_ / "study.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  // The error of loading `text`, expected at file:line for `key`.
  std::string ErrorAt(const std::string& text, int line, const std::string& key) {
    const std::string path = Write(text);
    try {
      LoadStudyConfig(path);
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.key(), key) << e.what();
      const std::string where = path + ":" + std::to_string(line) + ": " + key + ": ";
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no ConfigError for:\n" << text;
    return "";
  }
  fs::path dir_;
};

TEST_F(FamilyFiles, EveryKeyOfTheNewTypesIsReadAndWrittenBack) {
  const StudyConfig s = LoadStudyConfig(Write(R"(controllers:
  - {name: FORE, type: smc_reset, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5, pole: 2, gamma: -0.25, reset_filter_window: 7}
  - {name: STA, type: sta, lambda1: 12, k1: 1.5, k2: 0, delta: 0.4, sigma_min: 0.002, damping: 0.05}
  - {name: STA+reset, type: sta_reset, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, K_Cl: 0.75, pole: 0.5, gamma: 1}
)"));
  ASSERT_EQ(s.controllers.size(), 3u);
  const ControllerConfig& f = s.controllers[0];
  EXPECT_EQ(f.type, "smc_reset");
  EXPECT_EQ(f.pole, 2.0);
  EXPECT_EQ(f.gamma, -0.25);
  EXPECT_EQ(f.k_cl, 0.5);
  EXPECT_EQ(f.reset_filter_window, 7);
  const ControllerConfig& t = s.controllers[1];
  EXPECT_EQ(t.k1, 1.5);
  EXPECT_EQ(t.k2, 0.0);
  EXPECT_EQ(t.delta, 0.4);
  EXPECT_EQ(t.sigma_min, 0.002);
  const ControllerConfig& r = s.controllers[2];
  EXPECT_EQ(r.k_cl, 0.75);
  EXPECT_EQ(r.pole, 0.5);
  EXPECT_EQ(r.gamma, 1.0);
  // The resolved YAML has each type's keys and no other, and reads back.
  const std::string yaml = ToYaml(s);
  EXPECT_CONTAINS(yaml, "{name: STA, type: sta, lambda1: 12, k1: 1.5, k2: 0, delta: 0.4, reset_filter_window: 5");
  EXPECT_EQ(yaml.find("name: STA, type: sta, lambda1: 12, kD"), std::string::npos);
  const StudyConfig back = ParseStudyConfig(yaml, "resolved.yaml");
  EXPECT_EQ(ToYaml(back), yaml);
  EXPECT_EQ(back.controllers[0].gamma, -0.25);
  EXPECT_EQ(back.controllers[2].pole, 0.5);
}

TEST_F(FamilyFiles, KdOnASuperTwistingControllerIsRefusedAtItsLine) {
  const std::string e = ErrorAt(R"(controllers:
  - name: S
    type: sta
    lambda1: 10
    kD: 1
)",
                                5, "controllers[0].kD");
  EXPECT_CONTAINS(e, "kD applies only to smc, smc_clegg, smc_reset, not to type sta");
  ErrorAt("controllers:\n  - {name: T, type: sta_reset, kD: 2}\n", 2, "controllers[0].kD");
}

TEST_F(FamilyFiles, ResetElementKeysOnTypesWithoutOneAreRefused) {
  const std::string pole = ErrorAt("controllers:\n  - {name: C, type: smc_clegg, pole: 2}\n", 2, "controllers[0].pole");
  EXPECT_CONTAINS(pole, "pole applies only to smc_reset, sta_reset, not to type smc_clegg");
  const std::string gamma = ErrorAt("controllers:\n  - {name: S, type: sta, gamma: 0.5}\n", 2, "controllers[0].gamma");
  EXPECT_CONTAINS(gamma, "gamma applies only to smc_reset, sta_reset");
  const std::string k1 = ErrorAt("controllers:\n  - {name: M, type: smc, k1: 1}\n", 2, "controllers[0].k1");
  EXPECT_CONTAINS(k1, "k1 applies only to sta, sta_reset");
  const std::string kcl = ErrorAt("controllers:\n  - {name: S, type: sta, K_Cl: 0.5}\n", 2, "controllers[0].K_Cl");
  EXPECT_CONTAINS(kcl, "K_Cl applies only to smc_clegg, smc_reset, sta_reset");
}

TEST_F(FamilyFiles, OutOfRangeValuesAreRefusedWithTheirRange) {
  EXPECT_CONTAINS(ErrorAt(R"(controllers:
  - name: F
    type: smc_reset
    pole: -1
)",
                          4, "controllers[0].pole"),
                  "must be >= 0, got -1");
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {type: smc_reset, gamma: 1.5}\n", 2, "controllers[0].gamma"),
                  "must be in [-1, 1], got 1.5");
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {type: sta_reset, gamma: -1.01}\n", 2, "controllers[0].gamma"),
                  "must be in [-1, 1], got -1.01");
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {type: sta, k1: 0}\n", 2, "controllers[0].k1"), "must be > 0, got 0");
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {type: sta_reset, k2: -0.5}\n", 2, "controllers[0].k2"),
                  "must be >= 0, got -0.5");
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {type: sta, delta: 0}\n", 2, "controllers[0].delta"),
                  "must be > 0, got 0");
}

TEST_F(FamilyFiles, UnknownTypeListsTheFamily) {
  EXPECT_CONTAINS(ErrorAt("controllers:\n  - {name: X, type: super_twisting}\n", 2, "controllers[0].type"),
                  "smc | smc_clegg | smc_reset | sta | sta_reset");
}

}  // namespace
}  // namespace cleggtune
