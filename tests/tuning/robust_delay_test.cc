// The robust sampler drawing plant.input_delay jointly with B
// (tuning/robust.h): an identified.yaml whose covariance is 7 x 7 (the
// delay estimated by `identify`) gives every plant sample its own delay,
// from the normal conditional on the sample's B, truncated at 0.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/tuning/robust.h"
#include "test_util/expect_contains.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;

const PlatformB kB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
const std::array<double, 6> kStd{0.003, 0.002, 1e-4, 0.004, 5e-4, 0.008};

// B with independent std kStd, the delay with mean `d`, std `sd_d` and
// correlation `rho` with B1.
RobustOptions WithDelay(int samples, double d, double sd_d, double rho) {
  RobustOptions o;
  o.samples = samples;
  o.seed = 3;
  std::vector<double> cov(36, 0.0);
  for (int i = 0; i < 6; ++i) cov[static_cast<std::size_t>(7 * i)] = kStd[static_cast<std::size_t>(i)] * kStd[static_cast<std::size_t>(i)];
  o.plant_uncertainty.covariance = cov;
  o.plant_uncertainty.mean = kB;
  o.plant_uncertainty.input_delay_mean = d;
  o.plant_uncertainty.input_delay_covariance = std::vector<double>{rho * kStd[0] * sd_d, 0, 0, 0, 0, 0, sd_d * sd_d};
  return o;
}

TEST(PlantSamplesWithDelay, BIsWhatTheSixBySixCovarianceGivesAndTheDelayIsJointlyNormal) {
  const int S = 4000;
  RobustOptions with = WithDelay(S, 0.072, 0.002, -0.6);
  RobustOptions without = with;
  without.plant_uncertainty.input_delay_mean.reset();
  without.plant_uncertainty.input_delay_covariance.reset();
  const PlantSamples a = DrawPlantSamples(with, kB);
  const PlantSamples b = DrawPlantSamples(without, kB);
  EXPECT_EQ(a.B, b.B) << "the delay is drawn after B: the B samples do not change";
  EXPECT_TRUE(b.input_delay.empty());
  ASSERT_EQ(a.input_delay.size(), static_cast<std::size_t>(S));
  double md = 0, mb = 0;
  for (int s = 0; s < S; ++s) {
    md += a.input_delay[static_cast<std::size_t>(s)];
    mb += a.B[static_cast<std::size_t>(s)][0];
  }
  md /= S;
  mb /= S;
  double vd = 0, vb = 0, cdb = 0;
  for (int s = 0; s < S; ++s) {
    const double x = a.input_delay[static_cast<std::size_t>(s)] - md, y = a.B[static_cast<std::size_t>(s)][0] - mb;
    vd += x * x;
    vb += y * y;
    cdb += x * y;
  }
  const double sd = std::sqrt(vd / (S - 1));
  EXPECT_NEAR(md, 0.072, 4 * 0.002 / std::sqrt(S));
  EXPECT_NEAR(sd, 0.002, 0.002 * 0.05);
  EXPECT_NEAR(cdb / std::sqrt(vd * vb), -0.6, 0.04);
  EXPECT_EQ(a.delay_redrawn, 0) << "36 std above 0";
  // Sample s does not depend on S.
  RobustOptions few = with;
  few.samples = 5;
  const PlantSamples f = DrawPlantSamples(few, kB);
  for (int s = 0; s < 5; ++s) EXPECT_EQ(f.input_delay[static_cast<std::size_t>(s)], a.input_delay[static_cast<std::size_t>(s)]);
}

TEST(PlantSamplesWithDelay, DelaysBelowZeroAreDrawnAgain) {
  const PlantSamples p = DrawPlantSamples(WithDelay(400, 0.0, 0.01, 0.0), kB);
  for (double d : p.input_delay) EXPECT_GE(d, 0.0);
  EXPECT_GT(p.delay_redrawn, 100) << "about half of the draws of a normal at 0";
  EXPECT_LT(p.delay_redrawn, 700);
}

TEST(PlantSamplesWithDelay, TheCsvCarriesTheDelayAndReadsBack) {
  const PlantSamples p = DrawPlantSamples(WithDelay(4, 0.05, 0.001, 0.3), kB);
  const std::string csv = PlantSamplesCsv(p.B, p.input_delay);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "sample,B1,B2,B3,B4,B5,B6,input_delay");
  EXPECT_EQ(PlantSamplesCsv(p.B), PlantSamplesCsv(p.B, {})) << "no delays: the old file";
  const fs::path path = fs::temp_directory_path() / ("cleggtune-delay-samples-" + std::to_string(::getpid()) + ".csv");
  std::ofstream(path) << csv;
  EXPECT_EQ(ReadPlantSamplesCsv(path.string()), p.B);
  fs::remove(path);
}

// An identified.yaml with a 7 x 7 covariance, as `identify` writes it when it
// estimated the delay.
std::string Identified(const std::string& delay_line, const std::string& last_row, double c16) {
  std::string y = "usable: true\nplant:\n  B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]\n" + delay_line +
                  "identification:\n  covariance:\n";
  for (int i = 0; i < 6; ++i) {
    y += "    - [";
    for (int k = 0; k < 7; ++k) {
      double v = i == k ? kStd[static_cast<std::size_t>(i)] * kStd[static_cast<std::size_t>(i)] : 0.0;
      if (k == 6) v = i == 0 ? c16 : 0.0;
      y += (k ? ", " : "") + std::to_string(v);
    }
    y += "]\n";
  }
  return y + "    - " + last_row + "\n";
}

class RecipeFrom : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cleggtune-robust-delay-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "recipe.yaml") << "robust: {samples: 8, plant_uncertainty: {from: identified.yaml}}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Load(const std::string& identified) {
    std::ofstream(dir_ / "identified.yaml") << identified;
    try {
      const TuningRecipe r = LoadTuningRecipe((dir_ / "recipe.yaml").string());
      const PlantUncertainty& u = r.robust->plant_uncertainty;
      if (!u.input_delay_mean) return "no delay";
      return "mean " + std::to_string(*u.input_delay_mean) + " var " + std::to_string((*u.input_delay_covariance)[6]) +
             " c1 " + std::to_string((*u.input_delay_covariance)[0]);
    } catch (const ConfigError& e) {
      return e.what();
    }
  }
  fs::path dir_;
};

TEST_F(RecipeFrom, ASevenBySevenCovarianceBringsTheDelay) {
  EXPECT_EQ(Load(Identified("  input_delay: 0.072\n", "[0.000002, 0, 0, 0, 0, 0, 0.000004]", 0.000002)),
            "mean 0.072000 var 0.000004 c1 0.000002");
  // The recipe written into a results directory holds them and reads back.
  const TuningRecipe r = LoadTuningRecipe((dir_ / "recipe.yaml").string());
  const TuningRecipe again = ParseTuningRecipe(ToYaml(r), (dir_ / "again.yaml").string());
  ASSERT_TRUE(again.robust && again.robust->plant_uncertainty.input_delay_mean);
  EXPECT_EQ(*again.robust->plant_uncertainty.input_delay_mean, 0.072);
  EXPECT_EQ(*again.robust->plant_uncertainty.input_delay_covariance, *r.robust->plant_uncertainty.input_delay_covariance);
  const PlantSamples p = DrawPlantSamples(*again.robust, kB);
  EXPECT_EQ(p.input_delay.size(), 8u);
}

TEST_F(RecipeFrom, ABrokenSeventhRowIsRefusedWithTheFileAndKey) {
  EXPECT_CONTAINS(Load(Identified("", "[0.000002, 0, 0, 0, 0, 0, 0.000004]", 0.000002)), "needs plant.input_delay");
  EXPECT_CONTAINS(Load(Identified("  input_delay: 0.072\n", "[0.000009, 0, 0, 0, 0, 0, 0.000004]", 0.000002)),
                  "not symmetric (row 7, column 1)");
  EXPECT_CONTAINS(Load(Identified("  input_delay: 0.072\n", "[0.000002, 0, 0, 0, 0, 0, -0.000004]", 0.000002)),
                  "identified.yaml:");
}

// The drawn delays reach the batch that robust tuning runs: member m of
// S plant samples x N noise seeds (seed-major) keeps its plant sample's B
// and delay, and its scenario alone is the one `simulate` would run.
TEST(PlantSamplesWithDelay, EveryBatchMemberRunsItsSamplesDelay) {
  const PlantSamples p = DrawPlantSamples(WithDelay(3, 0.03, 0.004, 0.5), kB);
  ASSERT_EQ(p.input_delay.size(), 3u);
  const RobustMembers m = RobustMembersOf(p.B, {7, 8}, p.input_delay);
  ASSERT_EQ(m.B.size(), 6u);
  ASSERT_EQ(m.input_delay.size(), 6u);
  Scenario sc;
  sc.simulation.duration = 0.1;
  const BatchedClosedLoop batch(sc, m.B, m.input_delay, m.noise_seeds);
  for (int j = 0; j < 2; ++j) {
    for (int s = 0; s < 3; ++s) {
      const int member = 3 * j + s;
      const Scenario alone = batch.MemberScenario(member);
      EXPECT_EQ(alone.plant.B, p.B[static_cast<std::size_t>(s)]);
      EXPECT_EQ(alone.plant.input_delay, p.input_delay[static_cast<std::size_t>(s)]);
      EXPECT_EQ(alone.noise.seed, static_cast<std::uint64_t>(7 + j));
    }
  }
  EXPECT_THROW(RobustMembersOf(p.B, {}, {0.01}), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune::tuning
