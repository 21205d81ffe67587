// The input delay estimated by `identify` (identification.input_delay) and
// the acceptance rule on residuals correlated with the inputs, on the bag
// fixtures of tests/data/bags (make_fixtures.mjs, an independent writer):
// latency_72ms.mcap is a 60-s platform run whose commands act 72 ms after
// their stamps (known B, 20-Hz commands, 50-Hz odometry, the long run's
// noise); long_zstd.mcap and short_plain.mcap have no latency.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/study/study_config.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";
constexpr std::array<double, 6> kTrueB = {0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
constexpr int kMain[4] = {0, 1, 3, 5};  // B1, B2, B4, B6
constexpr double kTrueDelay = 0.072;    // fixtures.json latency.input_delay_ns

double RelativeError(const IdentificationResult& r, int i) { return (r.B[i] - kTrueB[i]) / kTrueB[i]; }

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// The latency bag read once, and its default identification (d estimated).
class LatencyBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log_ = new PlatformLog(ReadBagLog(kData + "latency_72ms.mcap", {}, "logs[0]"));
    estimated_ = new IdentificationResult(IdentifyPlatform({*log_}, IdentificationOptions{}));
  }
  static void TearDownTestSuite() {
    delete estimated_;
    delete log_;
    estimated_ = nullptr;
    log_ = nullptr;
  }
  static PlatformLog* log_;
  static IdentificationResult* estimated_;
};
PlatformLog* LatencyBag::log_ = nullptr;
IdentificationResult* LatencyBag::estimated_ = nullptr;

TEST_F(LatencyBag, TheDelayAndBAreRecoveredJointly) {
  const IdentificationResult& r = *estimated_;
  ASSERT_EQ(log_->command.size(), 1200u);
  ASSERT_EQ(log_->size(), 3000u);
  const IdentificationResult::InputDelay& d = r.input_delay;
  ASSERT_TRUE(d.estimated);
  EXPECT_NEAR(d.value, kTrueDelay, 0.002) << "within a few ms";
  EXPECT_FALSE(d.at_bound);
  ASSERT_TRUE(std::isfinite(d.std_error));
  EXPECT_GT(d.std_error, 0.0);
  EXPECT_LT(d.std_error, 0.001);
  EXPECT_NEAR(d.ci95[0], d.value - 1.959963984540054 * d.std_error, 1e-12);
  EXPECT_NEAR(d.ci95[1], d.value + 1.959963984540054 * d.std_error, 1e-12);
  // The truth within 3 standard errors (the interval is that narrow).
  EXPECT_LE(std::abs(d.value - kTrueDelay), 3 * d.std_error);
  for (int i : kMain) EXPECT_LT(std::abs(RelativeError(r, i)), 0.01) << "B" << i + 1 << ": " << r.B[i];
  // d trades against B1 and B2 (a later input is a slower platform).
  for (int i : kMain) {
    EXPECT_TRUE(std::isfinite(d.correlation[i])) << i;
    EXPECT_LT(std::abs(d.correlation[i]), 1.0) << i;
  }
  EXPECT_LT(d.correlation[0], 0.0);
  EXPECT_LT(d.correlation[1], 0.0);
  EXPECT_NEAR(d.covariance_B[0] / std::sqrt(d.variance * r.covariance[0][0]), d.correlation[0], 1e-9);
  // The profile: a grid over [0, 0.5] s at the 20-ms odometry interval,
  // least at the grid point nearest the truth.
  ASSERT_EQ(d.grid.size(), d.grid_cost.size());
  EXPECT_GE(d.grid.size(), 20u);
  EXPECT_EQ(d.grid.front(), 0.0);
  EXPECT_EQ(d.grid.back(), 0.5);
  std::size_t best = 0;
  for (std::size_t k = 0; k < d.grid.size(); ++k)
    if (d.grid_cost[k] < d.grid_cost[best]) best = k;
  EXPECT_LT(std::abs(d.grid[best] - kTrueDelay), d.grid_step);
  EXPECT_GT(d.fits, static_cast<int>(d.grid.size()));
  // The residuals of the delayed model pass the joint test; the noise is the
  // fixture's (std 0.003 m/s and 0.01 rad/s).
  EXPECT_TRUE(r.residual_analysis.independent_joint) << r.residual_analysis.verdict;
  EXPECT_TRUE(r.usable) << Joined(r.unusable_reasons);
  EXPECT_NEAR(r.residual_std[0], 0.003, 0.0003);
  EXPECT_NEAR(r.residual_std[1], 0.01, 0.001);
}

TEST_F(LatencyBag, AFixedDelayIsHonoured) {
  IdentificationOptions o;
  o.estimate_input_delay = false;
  o.input_delay = kTrueDelay;
  const IdentificationResult at_truth = IdentifyPlatform({*log_}, o);
  EXPECT_FALSE(at_truth.input_delay.estimated);
  EXPECT_EQ(at_truth.input_delay.value, kTrueDelay);
  EXPECT_EQ(at_truth.input_delay.std_error, 0.0);
  EXPECT_TRUE(at_truth.input_delay.grid.empty()) << "no search";
  for (int i : kMain) EXPECT_LT(std::abs(RelativeError(at_truth, i)), 0.01) << "B" << i + 1;
  // Another fixed value gives another B: the value is the one simulated.
  o.input_delay = 0.05;
  const IdentificationResult early = IdentifyPlatform({*log_}, o);
  EXPECT_EQ(early.input_delay.value, 0.05);
  EXPECT_GT(std::abs(early.B[0] - at_truth.B[0]), 10 * at_truth.std_error[0]);
  EXPECT_GT(early.final_cost, at_truth.final_cost);
}

TEST_F(LatencyBag, WithoutTheDelayTheResidualsFollowTheInputsAndTheModelIsRefusedUnlessAccepted) {
  IdentificationOptions o;
  o.estimate_input_delay = false;
  o.input_delay = 0.0;
  const IdentificationResult r = IdentifyPlatform({*log_}, o);
  // The bias the issue measured: B1 and B2 some 30 % high.
  EXPECT_GT(RelativeError(r, 0), 0.2);
  EXPECT_GT(RelativeError(r, 1), 0.2);
  EXPECT_FALSE(r.residual_analysis.independent_joint);
  EXPECT_FALSE(r.usable);
  const std::string reasons = Joined(r.unusable_reasons);
  EXPECT_CONTAINS(reasons, "the residuals are correlated with the inputs");
  EXPECT_CONTAINS(reasons, "e_u x u_ref (joint test S = ");
  EXPECT_CONTAINS(reasons, "accept_correlated_residuals");
  // The fit itself is good enough for the other rules: only this one refuses it.
  EXPECT_EQ(r.unusable_reasons.size(), 1u) << reasons;

  o.accept_correlated_residuals = true;
  const IdentificationResult accepted = IdentifyPlatform({*log_}, o);
  EXPECT_TRUE(accepted.usable) << Joined(accepted.unusable_reasons);
  EXPECT_EQ(accepted.B, r.B);
  EXPECT_CONTAINS(Joined(accepted.notes), "accepted because identification.accept_correlated_residuals is true");
}

TEST(InputDelay, ALatencyFreeBagGivesADelayNearZero) {
  const IdentificationResult r = IdentifyPlatform({ReadBagLog(kData + "long_zstd.mcap", {}, "l")}, {});
  ASSERT_TRUE(r.input_delay.estimated);
  EXPECT_LT(r.input_delay.value, 0.001);
  EXPECT_GE(r.input_delay.value, 0.0);
  EXPECT_LE(r.input_delay.ci95[0], 0.0 + 1e-12) << "the interval reaches 0";
  EXPECT_TRUE(r.usable) << Joined(r.unusable_reasons);
}

TEST(InputDelay, ANoiseFreeBagWithoutLatencyGivesExactlyZeroAndTheExactB) {
  // The minimum is at the bound d = 0, which the refinement compares itself.
  const PlatformLog log = ReadBagLog(kData + "short_plain.mcap", {}, "l");
  IdentificationOptions fixed;
  fixed.estimate_input_delay = false;
  const IdentificationResult estimated = IdentifyPlatform({log}, {});
  const IdentificationResult at_zero = IdentifyPlatform({log}, fixed);
  EXPECT_EQ(estimated.input_delay.value, 0.0);
  EXPECT_TRUE(estimated.input_delay.at_bound);
  for (int i : kMain) EXPECT_NEAR(estimated.B[i], at_zero.B[i], 1e-9 * std::abs(at_zero.B[i])) << i;
}

TEST(InputDelay, TheStudyKeysAreReadAndRefusedWithTheirNames) {
  const std::string head = "name: d\nlogs: [" + kData + "short_plain.mcap]\nidentification:\n";
  const IdentifyStudy deflt = ParseIdentifyStudy(head + "  loss: none\n", "s.yaml");
  EXPECT_TRUE(deflt.options.estimate_input_delay);
  EXPECT_EQ(deflt.options.input_delay_bounds, (std::array<double, 2>{0.0, 0.5}));
  EXPECT_FALSE(deflt.options.accept_correlated_residuals);
  const IdentifyStudy fixed =
      ParseIdentifyStudy(head + "  input_delay: 0.072\n  accept_correlated_residuals: true\n", "s.yaml");
  EXPECT_FALSE(fixed.options.estimate_input_delay);
  EXPECT_EQ(fixed.options.input_delay, 0.072);
  EXPECT_TRUE(fixed.options.accept_correlated_residuals);
  const IdentifyStudy bounded =
      ParseIdentifyStudy(head + "  input_delay: estimate\n  input_delay_bounds: [0.01, 0.2]\n  input_delay_step: 0.005\n",
                         "s.yaml");
  EXPECT_TRUE(bounded.options.estimate_input_delay);
  EXPECT_EQ(bounded.options.input_delay_bounds, (std::array<double, 2>{0.01, 0.2}));
  EXPECT_EQ(bounded.options.input_delay_step, 0.005);
  // The resolved study reads back the same.
  const IdentifyStudy again = ParseIdentifyStudy(IdentifyStudyYaml(fixed, kData), kData + "c.yaml");
  EXPECT_EQ(again.options.input_delay, 0.072);
  EXPECT_FALSE(again.options.estimate_input_delay);

  auto error = [&](const std::string& text) {
    try {
      ParseIdentifyStudy(head + text, "s.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_CONTAINS(error("  input_delay: soon\n"), "s.yaml:4");
  EXPECT_CONTAINS(error("  input_delay: soon\n"), "identification.input_delay");
  EXPECT_CONTAINS(error("  input_delay: -0.01\n"), "identification.input_delay");
  EXPECT_CONTAINS(error("  input_delay_bounds: [0.2, 0.1]\n"), "min must be < max");
  EXPECT_CONTAINS(error("  input_delay_bounds: [-0.1, 0.1]\n"), "identification.input_delay_bounds");
}

TEST_F(LatencyBag, TheOutputsCarryTheDelayItsCovarianceAndTheMeasurementNoise) {
  IdentifyStudy s;
  s.name = "latency";
  const IdentificationResult& r = *estimated_;
  const nlohmann::json j = nlohmann::json::parse(IdentifySummaryJson(s, r));
  EXPECT_EQ(j["input_delay"]["estimated"], true);
  EXPECT_EQ(j["input_delay"]["value"].get<double>(), r.input_delay.value);
  EXPECT_EQ(j["input_delay"]["profile"]["d"].size(), r.input_delay.grid.size());
  EXPECT_EQ(j["covariance"]["matrix"].size(), 7u);
  EXPECT_EQ(j["covariance"]["matrix"][6].size(), 7u);
  EXPECT_EQ(j["covariance"]["matrix"][0][6].get<double>(), r.input_delay.covariance_B[0]);
  EXPECT_EQ(j["covariance"]["parameters"][6], "input_delay");
  EXPECT_EQ(j["measurement_noise"]["u_std"].get<double>(), r.residual_std[0]);
  EXPECT_EQ(j["measurement_noise"]["omega_std"].get<double>(), r.residual_std[1]);

  const YAML::Node y = YAML::Load(IdentifiedYaml(s, r));
  EXPECT_EQ(y["usable"].as<bool>(), r.usable);
  EXPECT_EQ(y["plant"]["input_delay"].as<double>(), r.input_delay.value);
  ASSERT_EQ(y["identification"]["covariance"].size(), 7u);
  for (int i = 0; i < 7; ++i) {
    ASSERT_EQ(y["identification"]["covariance"][i].size(), 7u);
    for (int k = 0; k < 7; ++k)
      EXPECT_EQ(y["identification"]["covariance"][i][k].as<double>(), y["identification"]["covariance"][k][i].as<double>());
  }
  EXPECT_EQ(y["identification"]["covariance"][6][6].as<double>(), r.input_delay.variance);
  EXPECT_EQ(y["identification"]["input_delay"]["std"].as<double>(), r.input_delay.std_error);
  EXPECT_EQ(y["identification"]["measurement_noise"]["u_std"].as<double>(), r.residual_std[0]);
  // A study that includes the plant simulates the identified delay.
  const std::filesystem::path dir = testing_util::FreshTestDirectory("cleggtune-input-delay");
  std::ofstream(dir / "identified.yaml") << IdentifiedYaml(s, r);
  std::ofstream(dir / "s.yaml") << "name: x\nplant: identified.yaml\n";
  const StudyConfig study = LoadStudyConfig((dir / "s.yaml").string());
  EXPECT_EQ(study.scenario.plant.input_delay, r.input_delay.value);
  EXPECT_EQ(study.scenario.plant.B, r.B);
  std::filesystem::remove_all(dir);
  const std::string report = IdentifyReport(s, r, "(no figure)");
  EXPECT_CONTAINS(report, "## Input delay");
  EXPECT_CONTAINS(report, "Estimated jointly with B: **d = 71.");
}

}  // namespace
}  // namespace cleggtune
