// Tuning under measurement noise by common random numbers (robust.noise_seeds:
// every plant sample under each of N noise sequences, the same for every
// candidate), the warning when the robust samples cannot matter, and the
// reset rule's regularisation as opt-in gains of a recipe.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/app/tune_workflow.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/tuning/robust.h"
#include "cleggtune/tuning/tuning_study.h"
#include "test_util/cli_runner.h"
#include "test_util/short_scenario.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadText;
using testing_util::RunCli;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;

TEST(NoiseSeeds, TheSeedsFollowTheScenarioSeedAndTheMembersAreTheirProductWithThePlants) {
  RobustOptions o;
  EXPECT_TRUE(RobustNoiseSeeds(o, 7).empty()) << "noise_seeds 0: the scenario's sequence only";
  o.samples = 3;
  o.noise_seeds = 2;
  EXPECT_EQ(o.Members(), 6);
  EXPECT_EQ(RobustNoiseSeeds(o, 7), (std::vector<std::uint64_t>{7, 8}));
  const std::vector<PlatformB> plants = {PlatformB{1, 1, 0, 1, 0, 1}, PlatformB{2, 2, 0, 1, 0, 1},
                                         PlatformB{3, 3, 0, 1, 0, 1}};
  const RobustMembers m = RobustMembersOf(plants, {7, 8});
  ASSERT_EQ(m.B.size(), 6u);
  ASSERT_EQ(m.noise_seeds.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(m.B[i], plants[i % 3]) << i;
    EXPECT_EQ(m.noise_seeds[i], i < 3 ? 7u : 8u) << i;
  }
  const RobustMembers none = RobustMembersOf(plants, {});
  EXPECT_EQ(none.B, plants);
  EXPECT_TRUE(none.noise_seeds.empty());
}

// A candidate's metrics under noise seed s are those of the standalone run
// (what `simulate` does) with noise.seed s and that plant sample's B.
TEST(NoiseSeeds, EachSampleIsTheStandaloneRunWithItsSeed) {
  Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic);
  sc.simulation.integrator.rtol = 1e-9;
  sc.simulation.integrator.atol = 1e-11;
  sc.noise.position_std = 2e-4;
  sc.noise.seed = 11;
  RobustOptions o;
  o.samples = 2;
  o.seed = 4;
  o.noise_seeds = 3;
  o.plant_uncertainty.B_std = std::array<double, 6>{0.013, 0.0125, 0, 0.05, 0, 0.05};
  const PlantSamples ps = DrawPlantSamples(o, sc.plant.B);
  const std::vector<std::uint64_t> seeds = RobustNoiseSeeds(o, sc.noise.seed);
  ASSERT_EQ(seeds, (std::vector<std::uint64_t>{11, 12, 13}));
  RobustMembers members = RobustMembersOf(ps.B, seeds);
  const BatchedClosedLoop batch(sc, members.B, members.input_delay, members.noise_seeds);
  const ClosedLoop loop(sc);
  const ControllerConfig c = testing_util::ShortController("smc_clegg");
  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  const RobustClosedLoopProblem problem(loop, batch, RobustStatistic::kMax, 0.25, c, space);
  BatchRunResult runs;
  const Evaluation e = problem.EvaluateController(c, {}, &runs);
  ASSERT_TRUE(e.completed) << e.message;
  ASSERT_EQ(runs.members.size(), 6u);
  std::vector<double> tvu;
  for (int m = 0; m < 6; ++m) {
    const Scenario ms = batch.MemberScenario(m);
    EXPECT_EQ(ms.noise.seed, seeds[static_cast<std::size_t>(m / 2)]) << m;
    EXPECT_EQ(ms.plant.B, ps.B[static_cast<std::size_t>(m % 2)]) << m;
    Scenario standalone_sc = sc;  // as a study file with that noise.seed and B would give it
    standalone_sc.noise.seed = seeds[static_cast<std::size_t>(m / 2)];
    standalone_sc.plant.B = ps.B[static_cast<std::size_t>(m % 2)];
    const RunResult alone = ClosedLoop(standalone_sc).Run(c);
    ASSERT_EQ(alone.status, RunStatus::kOk);
    for (int i : {0, 1, 2, 3, 4}) {  // IAE, ISE, TVu, TVu_D, max_error
      const double want = ClosedLoopProblem::RunMetric(alone.metrics, i, 0.01);
      const double got = ClosedLoopProblem::RunMetric(runs.members[static_cast<std::size_t>(m)].metrics, i, 0.01);
      EXPECT_NEAR(got, want, 1e4 * 1e-9 * std::abs(want)) << "member " << m << " metric " << i;
    }
    tvu.push_back(ClosedLoopProblem::RunMetric(runs.members[static_cast<std::size_t>(m)].metrics, 2, 0.01));
  }
  // The seeds matter: the same plant under seeds 11 and 12 differs (TVu).
  EXPECT_GT(std::abs(tvu[0] - tvu[2]), 1e-4 * tvu[0]);
  // The statistic is the max over all six.
  EXPECT_NEAR(e.metrics[2], *std::max_element(tvu.begin(), tvu.end()), 1e-12 * tvu[0]);
}

TEST(NoiseSeeds, AFailedSampleIsNamedByItsPlantSampleAndNoiseSeed) {
  // Plant 1 is a far slower platform (B1, B2 x 60) that diverges (the limit
  // between the two plants' largest errors, as in robust_test.cc).
  Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic);
  sc.noise.position_std = 1e-4;
  PlatformB slow = sc.plant.B;
  slow[0] *= 60;
  slow[1] *= 60;
  const ControllerConfig c = testing_util::ShortController("smc");
  Scenario slow_sc = sc;
  slow_sc.plant.B = slow;
  const double e_nominal = ClosedLoop(sc).Run(c).metrics[Metric::kMaxError];
  const double e_slow = ClosedLoop(slow_sc).Run(c).metrics[Metric::kMaxError];
  ASSERT_GT(e_slow, 1.5 * e_nominal);
  sc.simulation.divergence_error = 0.5 * (e_nominal + e_slow);
  const RobustMembers members = RobustMembersOf({sc.plant.B, slow}, {5, 6});
  const BatchedClosedLoop batch(sc, members.B, members.input_delay, members.noise_seeds);
  const ClosedLoop loop(sc);
  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  const RobustClosedLoopProblem problem(loop, batch, RobustStatistic::kMean, 0.25, c, space);
  BatchRunResult runs;
  const Evaluation e = problem.EvaluateController(c, {}, &runs);
  EXPECT_FALSE(e.completed);
  EXPECT_EQ(runs.members[1].status, RunStatus::kDiverged);
  EXPECT_EQ(runs.members[3].status, RunStatus::kDiverged);
  const bool named = e.message.rfind("plant sample 1 under noise.seed 5: ", 0) == 0 ||
                     e.message.rfind("plant sample 1 under noise.seed 6: ", 0) == 0;
  EXPECT_TRUE(named) << e.message;
}

TEST(NoiseSeeds, TheRecipeKeyIsReadAndBoundedByTheBatchSize) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-noise-recipe-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto write = [&](const std::string& robust) {
    std::ofstream(dir / "r.yaml") << "name: r\nrobust:\n" << robust;
    return (dir / "r.yaml").string();
  };
  const TuningRecipe r = LoadTuningRecipe(write("  samples: 2\n  noise_seeds: 3\n  plant_uncertainty: {B_std: [0, 0, 0, 0, 0, 0]}\n"));
  ASSERT_TRUE(r.robust);
  EXPECT_EQ(r.robust->noise_seeds, 3);
  const testing_util::Output bad = RunCli("keys recipe", dir);  // the key is documented
  EXPECT_NE(bad.out.find("robust.noise_seeds"), std::string::npos);
  try {
    LoadTuningRecipe(write("  samples: 2048\n  noise_seeds: 3\n  plant_uncertainty: {B_std: [0, 0, 0, 0, 0, 0]}\n"));
    ADD_FAILURE() << "6144 samples accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("r.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find("noise_seeds"), std::string::npos) << what;
    EXPECT_NE(what.find("6144"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

// ---- small studies, run through the workflow ----

class NoisyStudy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cleggtune-noisy-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The paper's scenario cut to 2 s (disturbance inside), SMC+Clegg only, a
  // classic search of 20 evaluations, and the given `robust:` block.
  fs::path Write(const std::string& noise, const std::string& robust) const {
    const fs::path p = dir_ / "study.yaml";
    std::ofstream(p) << "name: noisy\n"
                     << "scenario: " << kSource << "/studies/paper.yaml\n"
                     << "simulation: {duration: 2}\n"
                     << "disturbances:\n  - {start: 1.0, end: 1.2, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                     << noise << "tuning:\n"
                     << "  include: " << kSource << "/tuning/ci_small.yaml\n"
                     << "  front: {search: classic, method: epsilon_constraint, points: 2}\n"
                     << "  budget: {evaluations: 20, seconds: 60, starts: 1}\n"
                     << "  robust:\n"
                     << robust << "tune: [SMC+Clegg]\n";
    return p;
  }
  TuningStudyResult Tune(const fs::path& study, const std::string& out, int threads = 2) const {
    const TuningStudy t = LoadTuningStudy(study.string());
    TuneOptions options;
    options.out_dir = (dir_ / out).string();
    options.threads = threads;
    options.draw_figure = false;
    return RunTuningStudy(t, options);
  }
  fs::path dir_;
};

TEST_F(NoisyStudy, TwoTunesOfTheSameNoisyStudyGiveIdenticalFronts) {
  const fs::path study = Write("noise: {position_std: 2.0e-4, seed: 3}\n",
                               "    samples: 2\n    seed: 1\n    noise_seeds: 2\n"
                               "    plant_uncertainty: {B_std: [0.026, 0.025, 5.0e-5, 0.1, 0.0003, 0.1]}\n");
  const TuningStudyResult a = Tune(study, "a", 2);
  const TuningStudyResult b = Tune(study, "b", 1);
  EXPECT_EQ(a.noise_seeds, (std::vector<std::uint64_t>{3, 4}));
  for (const char* f : {"front_SMC_Clegg.csv", "front_SMC_Clegg_nominal.csv", "evaluations.csv", "plant_samples.csv"}) {
    const std::string fa = ReadText(dir_ / "a" / f), fb = ReadText(dir_ / "b" / f);
    EXPECT_FALSE(fa.empty()) << f;
    EXPECT_EQ(fa, fb) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir_ / "a" / "summary.json"));
  EXPECT_EQ(j["robust"]["noise_seeds"], nlohmann::json::array({3, 4}));
  // The knee's robust metrics are the max over the 2 x 2 standalone runs.
  ASSERT_TRUE(a.controllers[0].knee);
  const ControllerConfig knee = a.controllers[0].knee->controller;
  double tvu = 0;
  for (std::uint64_t seed : {3u, 4u}) {
    for (const PlatformB& B : a.plant_samples->B) {
      Scenario s = a.study.study.scenario;
      s.noise.seed = seed;
      s.plant.B = B;
      const RunResult r = ClosedLoop(s).Run(knee);
      tvu = std::max(tvu, r.metrics[Metric::kTVu]);
    }
  }
  const double got = a.controllers[0].knee->objectives[1];
  EXPECT_NEAR(got, tvu, 1e-3 * tvu) << "the batch's and the standalone runs agree to the integrator tolerance";
  // Samples whose spread matters: no warning.
  EXPECT_TRUE(a.warnings.empty()) << a.warnings.front();
  ASSERT_TRUE(a.controllers[0].robust);
  EXPECT_FALSE(a.controllers[0].robust->samples_cannot_matter);
  EXPECT_GT(std::max(a.controllers[0].robust->largest_spread[0], a.controllers[0].robust->largest_spread[1]),
            RobustComparison::kSpreadThreshold);
}

TEST_F(NoisyStudy, RobustSamplesThatCannotMatterAreWarnedAboutInTheCliAndSummaryJson) {
  // B_std 1e-8 relative: the samples move no metric beyond the integrator's tolerance.
  const fs::path study = Write("", "    samples: 3\n    seed: 1\n"
                                   "    plant_uncertainty: {B_std: [2.6e-9, 2.5e-9, 5.0e-12, 1.0e-8, 3.0e-11, 1.0e-8]}\n");
  const testing_util::Output o = RunCli("tune '" + study.string() + "' --out '" + (dir_ / "out").string() + "' --no-figure", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("warning: SMC+Clegg: the 3 robust samples move no objective of the nominal front by more than 1 %"),
            std::string::npos)
      << o.err;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir_ / "out" / "summary.json"));
  ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"];
  EXPECT_NE(j["warnings"][0].get<std::string>().find("robust samples move no objective"), std::string::npos);
  const nlohmann::json& nominal = j["controllers"][0]["nominal"];
  EXPECT_TRUE(nominal["samples_cannot_matter"].get<bool>());
  EXPECT_LE(nominal["largest_spread"]["IAE"].get<double>(), 1e-2);
  EXPECT_LE(nominal["largest_spread"]["TVu"].get<double>(), 1e-2);
  EXPECT_EQ(nominal["spread_threshold"].get<double>(), 1e-2);
  EXPECT_NE(ReadText(dir_ / "out" / "report.md").find("**Warning:** SMC+Clegg: the 3 robust samples move no objective"),
            std::string::npos);
  // Nothing was written outside the output directory (the study file, stderr.txt and out/).
  std::vector<std::string> entries;
  for (const auto& e : fs::directory_iterator(dir_)) entries.push_back(e.path().filename().string());
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"out", "stderr.txt", "study.yaml"}));
}

TEST_F(NoisyStudy, NoiseSeedsWithoutNoiseAreWarnedAbout) {
  const fs::path study = Write("", "    samples: 1\n    noise_seeds: 2\n    nominal_front: false\n"
                                   "    plant_uncertainty: {B_std: [0, 0, 0, 0, 0, 0]}\n");
  const TuningStudyResult r = Tune(study, "out");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("robust.noise_seeds = 2 but noise.position_std is 0"), std::string::npos) << r.warnings[0];
}

// ---- the reset rule's regularisation as gains ----

TEST(ResetRegularisationGains, OptInTheyAreSearchedOnlyWhenARecipeNamesThem) {
  ControllerConfig c;
  c.name = "SMC+Clegg";
  c.type = "smc_clegg";
  const TuningRecipe defaults;
  const auto names = [](const SearchSpace& s) {
    std::vector<std::string> n;
    for (const GainRange& g : s.gains) n.push_back(g.name);
    return n;
  };
  EXPECT_EQ(names(defaults.SearchSpaceFor(c)), (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl"}));
  for (const GainRange& g : TuningRecipe::DefaultGains()) EXPECT_NE(g.name.rfind("reset_", 0), 0u) << g.name;
  EXPECT_EQ(StudyParameterNames({c}), (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl"}));
  EXPECT_EQ(StudyParameterNames({c}, &defaults), (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl"}));

  const fs::path dir = fs::temp_directory_path() / ("cleggtune-regularisation-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "r.yaml") << "name: r\ngains_by_controller:\n  SMC+Clegg: [reset_deadband, reset_dwell]\n";
  const TuningRecipe by = LoadTuningRecipe((dir / "r.yaml").string());
  const SearchSpace space = by.SearchSpaceFor(c);
  ASSERT_EQ(names(space), (std::vector<std::string>{"reset_dwell", "reset_deadband"}));
  EXPECT_EQ(space.gains[0].min, 0.02);
  EXPECT_EQ(space.gains[0].max, 0.5);
  EXPECT_TRUE(space.gains[0].zero);
  EXPECT_EQ(space.gains[1].min, 1e-4);
  EXPECT_EQ(space.gains[1].max, 0.1);
  EXPECT_EQ(StudyParameterNames({c}, &by),
            (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl", "reset_dwell", "reset_deadband"}));
  std::ofstream(dir / "g.yaml") << "name: g\ngains:\n  reset_dwell: {max: 0.2}\n";
  const TuningRecipe g = LoadTuningRecipe((dir / "g.yaml").string());
  ASSERT_EQ(names(g.SearchSpaceFor(c)), (std::vector<std::string>{"reset_dwell"}));
  EXPECT_EQ(g.SearchSpaceFor(c).gains[0].max, 0.2);
  EXPECT_EQ(g.SearchSpaceFor(c).gains[0].min, 0.02) << "the other bounds from the type's info";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
