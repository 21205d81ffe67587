// Robust tuning (tuning/robust.h): the plant samples, the statistics, the
// robust closed-loop problem against standalone runs, and the CI robust
// study (studies/robust_ci.yaml) end to end: files, determinism across
// thread counts, the early stop, and the recipe's error messages.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/pick.h"
#include "cleggtune/tuning/robust.h"
#include "cleggtune/app/tune_workflow.h"
#include "test_util/cli_runner.h"
#include "test_util/short_scenario.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadText;
using testing_util::RunCli;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;

RobustOptions WithStd(const std::array<double, 6>& std, int samples, std::uint64_t seed = 1) {
  RobustOptions o;
  o.samples = samples;
  o.seed = seed;
  o.plant_uncertainty.B_std = std;
  return o;
}

// ---- the samples ----

TEST(PlantSamples, IndependentNormalsHaveTheGivenMeanAndStandardDeviation) {
  const PlatformB B{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  const std::array<double, 6> std{0.02, 0.01, 1e-4, 0.05, 5e-4, 0.08};
  const int S = 4000;
  const PlantSamples ps = DrawPlantSamples(WithStd(std, S), B);
  ASSERT_EQ(ps.B.size(), static_cast<std::size_t>(S));
  EXPECT_EQ(ps.redrawn, 0);  // B1, B2 are 13 and 25 std above 0
  for (int i = 0; i < 6; ++i) {
    double mean = 0, var = 0;
    for (const PlatformB& b : ps.B) mean += b[i];
    mean /= S;
    for (const PlatformB& b : ps.B) var += (b[i] - mean) * (b[i] - mean);
    const double sd = std::sqrt(var / (S - 1));
    // The sample mean is within 4 standard errors std / sqrt(S); the sample
    // std within 4 of its standard error std / sqrt(2 (S - 1)).
    EXPECT_NEAR(mean, B[i], 4 * std[i] / std::sqrt(S)) << "B" << i + 1;
    EXPECT_NEAR(sd, std[i], 4 * std[i] / std::sqrt(2.0 * (S - 1))) << "B" << i + 1;
  }
}

TEST(PlantSamples, ACorrelatedCovarianceIsReproducedAndSampleSDoesNotDependOnS) {
  // B1 and B4 correlated with rho = 0.8 (as an identification gives them),
  // B3 fixed (zero row and column: positive semi-definite, not definite).
  const PlatformB B{0.26, 0.25, -5e-4, 1.0, 0.003, 1.08};
  std::vector<double> cov(36, 0.0);
  const double s1 = 0.01, s4 = 0.04, rho = 0.8;
  cov[0] = s1 * s1;
  cov[3] = cov[18] = rho * s1 * s4;
  cov[21] = s4 * s4;
  cov[7] = 0.005 * 0.005;
  cov[28] = 1e-4 * 1e-4;
  cov[35] = 0.02 * 0.02;
  RobustOptions o;
  o.samples = 5000;
  o.plant_uncertainty.covariance = cov;
  o.plant_uncertainty.scale = 2.0;  // every std doubled
  const PlantSamples ps = DrawPlantSamples(o, B);
  double m1 = 0, m4 = 0;
  for (const PlatformB& b : ps.B) {
    m1 += b[0];
    m4 += b[3];
    EXPECT_EQ(b[2], B[2]) << "a zero variance keeps its mean exactly";
  }
  m1 /= o.samples;
  m4 /= o.samples;
  double c11 = 0, c44 = 0, c14 = 0;
  for (const PlatformB& b : ps.B) {
    c11 += (b[0] - m1) * (b[0] - m1);
    c44 += (b[3] - m4) * (b[3] - m4);
    c14 += (b[0] - m1) * (b[3] - m4);
  }
  const double r = c14 / std::sqrt(c11 * c44);
  // Standard error of a sample correlation: (1 - rho^2) / sqrt(S) = 0.005.
  EXPECT_NEAR(r, rho, 4 * (1 - rho * rho) / std::sqrt(o.samples));
  EXPECT_NEAR(std::sqrt(c11 / (o.samples - 1)), 2 * s1, 4 * 2 * s1 / std::sqrt(2.0 * o.samples));
  EXPECT_EQ(ps.std[0], 2 * s1);
  // Common random numbers: sample s is the same whatever S.
  o.samples = 7;
  const PlantSamples few = DrawPlantSamples(o, B);
  for (int s = 0; s < 7; ++s) EXPECT_EQ(few.B[s], ps.B[s]) << s;
}

TEST(PlantSamples, DrawsWithANonPositiveB1AreDrawnAgainAtTheNormalsRate) {
  // B1 ~ N(0.01, 0.01): P(B1 <= 0) = Phi(-1) = 0.1587.
  const PlatformB B{0.01, 0.25, 0, 1, 0, 1};
  const int S = 4000;
  const PlantSamples ps = DrawPlantSamples(WithStd({0.01, 0, 0, 0, 0, 0}, S), B);
  for (const PlatformB& b : ps.B) EXPECT_GT(b[0], 0.0);
  const double share = static_cast<double>(ps.redrawn) / (S + ps.redrawn);
  // Binomial standard error sqrt(p (1 - p) / n) ~ 0.0053.
  EXPECT_NEAR(share, 0.158655, 4 * std::sqrt(0.158655 * (1 - 0.158655) / (S + ps.redrawn)));
}

TEST(PlantSamples, TheCsvReadsBackToTheSameBits) {
  const PlantSamples ps = DrawPlantSamples(WithStd({0.02, 0.01, 1e-4, 0.05, 5e-4, 0.08}, 9), PlatformB{0.26, 0.25, -5e-4, 1, 0.003, 1.08});
  const fs::path p = fs::temp_directory_path() / ("cleggtune-samples-" + std::to_string(::getpid()) + ".csv");
  std::ofstream(p) << PlantSamplesCsv(ps.B);
  EXPECT_EQ(ReadPlantSamplesCsv(p.string()), ps.B);
  EXPECT_EQ(ReadText(p).substr(0, 26), "sample,B1,B2,B3,B4,B5,B6\n0");
  fs::remove(p);
}

// Read with common/csv.h's splitter: a CRLF copy reads the same, and a row
// with an eighth (empty) field is refused at its line.
TEST(PlantSamples, ACrlfCopyReadsTheSameAndAnExtraFieldIsAnError) {
  const fs::path p = fs::temp_directory_path() / ("cleggtune-samples-crlf-" + std::to_string(::getpid()) + ".csv");
  std::ofstream(p) << "sample,B1,B2,B3,B4,B5,B6\r\n0,0.26,0.25,-0.0005,1,0.003,1.08\r\n1,0.27,0.24,0,1.1,0,1\r\n";
  const std::vector<PlatformB> b = ReadPlantSamplesCsv(p.string());
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0], (PlatformB{0.26, 0.25, -0.0005, 1, 0.003, 1.08}));
  EXPECT_EQ(b[1], (PlatformB{0.27, 0.24, 0, 1.1, 0, 1}));
  std::ofstream(p) << "sample,B1,B2,B3,B4,B5,B6\n0,0.26,0.25,-0.0005,1,0.003,1.08,\n";
  try {
    ReadPlantSamplesCsv(p.string());
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":2: not a number: ''"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

// ---- the statistics ----

TEST(RobustStatistic, MeanMaxAndCvarOfAHandComputedList) {
  const std::vector<double> v{3, 1, 4, 1, 5, 9, 2, 6};
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kMean, 0.25), 31.0 / 8);
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kMax, 0.25), 9.0);
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kCvar, 0.25), (9.0 + 6.0) / 2);        // ceil(2) = 2
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kCvar, 0.3), (9.0 + 6.0 + 5.0) / 3);   // ceil(2.4) = 3
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kCvar, 1.0), 31.0 / 8);                // all: the mean
  EXPECT_EQ(RobustStatisticOf(v, RobustStatistic::kCvar, 0.01), 9.0);                    // at least one: the max
  EXPECT_EQ(CvarCount(30, 0.1), 3) << "0.1 * 30 is 3.0000000000000004 in binary: still 3";
  EXPECT_TRUE(std::isnan(RobustStatisticOf({1, std::nan(""), 2}, RobustStatistic::kMax, 0.25)));
  EXPECT_TRUE(std::isnan(RobustStatisticOf({1, std::nan(""), 2}, RobustStatistic::kCvar, 0.25)));
}

// The robust problem's metrics are the statistic of standalone runs on the
// samples, within the batch's integrator tolerance (erk at rtol 1e-9: the
// batched-run tests bound a member's metrics by 1e4 rtol relative).
TEST(RobustProblem, ItsMetricsAreTheStatisticOfStandaloneRunsOnTheSamples) {
  Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic);
  sc.simulation.integrator.rtol = 1e-9;
  sc.simulation.integrator.atol = 1e-11;
  const PlantSamples ps = DrawPlantSamples(WithStd({0.026, 0.025, 5e-5, 0.1, 3e-4, 0.1}, 6, 5), sc.plant.B);
  const ClosedLoop loop(sc);
  const BatchedClosedLoop batch(sc, ps.B);
  const ControllerConfig c = testing_util::ShortController("smc_clegg");
  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  std::vector<RunResult> standalone;
  for (const PlatformB& b : ps.B) {
    Scenario s = sc;
    s.plant.B = b;
    standalone.push_back(ClosedLoop(s).Run(c));
    ASSERT_EQ(standalone.back().status, RunStatus::kOk);
  }
  const auto metric = [](const RunResult& r, int i) { return ClosedLoopProblem::RunMetric(r.metrics, i, 0.01); };
  for (RobustStatistic stat : {RobustStatistic::kMean, RobustStatistic::kMax, RobustStatistic::kCvar}) {
    const RobustClosedLoopProblem problem(loop, batch, stat, 0.4, c, space);
    const Evaluation e = problem.Evaluate(problem.ScaledOf(c));
    ASSERT_TRUE(e.completed) << e.message;
    for (int i : {0, 1, 2, 3, 4}) {  // IAE, ISE, TVu, TVu_D, max_error
      std::vector<double> v;
      for (const RunResult& r : standalone) v.push_back(metric(r, i));
      double expected = 0;
      if (stat == RobustStatistic::kMean) {
        expected = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
      } else if (stat == RobustStatistic::kMax) {
        expected = *std::max_element(v.begin(), v.end());
      } else {  // ceil(0.4 * 6) = 3 worst
        std::sort(v.rbegin(), v.rend());
        expected = (v[0] + v[1] + v[2]) / 3;
      }
      EXPECT_NEAR(e.metrics[i], expected, 1e4 * 1e-9 * std::abs(expected))
          << ToString(stat) << " " << ClosedLoopProblem::RunMetricNames()[i];
    }
    EXPECT_EQ(e.metrics[ClosedLoopProblem::kSamplesIndex], static_cast<double>(sc.simulation.NumSamples()));
  }
}

TEST(RobustProblem, ASampleThatDivergesMakesTheCandidateInfeasibleAndStopsTheBatch) {
  Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic);
  // Sample 1 is a far slower platform (B1, B2 x 60); the divergence limit is
  // put between the two samples' largest errors, so that it diverges there.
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
  const BatchedClosedLoop batch(sc, {sc.plant.B, slow});
  const ClosedLoop loop(sc);
  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  const RobustClosedLoopProblem problem(loop, batch, RobustStatistic::kMean, 0.25, c, space);
  BatchRunResult runs;
  const Evaluation off = problem.EvaluateController(c, {}, &runs);
  ASSERT_EQ(runs.members[0].status, RunStatus::kOk);
  ASSERT_EQ(runs.members[1].status, RunStatus::kDiverged);
  EXPECT_FALSE(off.completed);
  EXPECT_EQ(off.status, "diverged");
  EXPECT_EQ(off.progress, static_cast<double>(runs.members[1].samples) / sc.simulation.NumSamples());
  EvaluationLimits stop;
  stop.early_stop = true;
  const Evaluation on = problem.EvaluateController(c, stop, &runs);
  EXPECT_EQ(runs.members[0].status, RunStatus::kConstraint) << "stopped with the failed sample";
  EXPECT_EQ(runs.members[0].samples, runs.members[1].samples);
  EXPECT_EQ(on.status, "diverged");
  EXPECT_EQ(FailureProgress(on), FailureProgress(off));
}

// ---- the CI robust study ----

class RobustStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-robust-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Run(int threads, const std::string& name, bool early_stop = true) {
    const fs::path out = *dir_ / name;
    if (!fs::exists(out / "summary.json")) {
      TuningStudy t = LoadTuningStudy(kSource + "/studies/robust_ci.yaml");
      t.recipe.early_stop = early_stop;
      TuneOptions options;
      options.out_dir = out.string();
      options.threads = threads;
      options.draw_figure = false;
      RunTuningStudy(t, options);
    }
    return out;
  }
  static fs::path* dir_;
};
fs::path* RobustStudy::dir_ = nullptr;

TEST_F(RobustStudy, TheFrontsStatisticIsTheMaxOfStandaloneRunsOnTheWrittenSamples) {
  const fs::path out = Run(2, "two");
  const std::vector<PlatformB> samples = ReadPlantSamplesCsv((out / "plant_samples.csv").string());
  ASSERT_EQ(samples.size(), 4u);
  const StudyConfig study = LoadStudyConfig((out / "study.yaml").string());
  const double rtol = study.scenario.simulation.integrator.rtol;
  for (const std::string controller : {"SMC", "SMC+Clegg"}) {
    const FrontTable front = ReadFrontTable((out / ("front_" + std::string(controller == "SMC" ? "SMC" : "SMC_Clegg") + ".csv")).string());
    ASSERT_GE(front.rows.size(), 3u);
    for (int rank : {1, static_cast<int>(front.rows.size() / 2), static_cast<int>(front.rows.size())}) {
      PickRule rule;
      rule.kind = PickRule::Kind::kRank;
      rule.rank = rank;
      const Pick pick = PickFromResults(out.string(), controller, rule);
      // What `cleggtune simulate` runs: the picked study with plant.B = each sample.
      for (const char* m : {"IAE", "TVu", "max_error"}) {
        double worst = -1;
        for (const PlatformB& b : samples) {
          Scenario s = study.scenario;
          s.plant.B = b;
          const RunResult r = ClosedLoop(s).Run(pick.controller);
          ASSERT_EQ(r.status, RunStatus::kOk);
          double v = 0;
          ASSERT_TRUE(MetricByName(r.metrics, m, &v));
          worst = std::max(worst, v);
        }
        const double got = front.Metric(pick.row, m);
        EXPECT_NEAR(got, worst, 1e4 * rtol * worst) << controller << " rank " << rank << " " << m;
      }
    }
  }
}

TEST_F(RobustStudy, OneAndTwoThreadsWriteIdenticalFrontsAndArchives) {
  const fs::path two = Run(2, "two"), one = Run(1, "one");
  for (const char* f : {"front_SMC.csv", "front_SMC_Clegg.csv", "front_SMC_nominal.csv", "front_SMC_Clegg_nominal.csv",
                        "evaluations.csv", "evaluations_nominal.csv", "plant_samples.csv", "knee.yaml"}) {
    if (std::string(f) == "knee.yaml") continue;  // names its own directory
    EXPECT_EQ(ReadText(one / f), ReadText(two / f)) << f;
  }
}

TEST_F(RobustStudy, TheEarlyStopLeavesTheRobustFrontsUnchanged) {
  const fs::path on = Run(2, "two"), off = Run(2, "off", false);
  for (const char* f : {"front_SMC.csv", "front_SMC_Clegg.csv", "front_SMC_nominal.csv", "front_SMC_Clegg_nominal.csv"})
    EXPECT_EQ(ReadText(on / f), ReadText(off / f)) << f;
  const auto j_on = nlohmann::json::parse(ReadText(on / "summary.json"));
  const auto j_off = nlohmann::json::parse(ReadText(off / "summary.json"));
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(j_on["controllers"][c]["knee"], j_off["controllers"][c]["knee"]);
    EXPECT_EQ(j_on["controllers"][c]["exceeded"], j_off["controllers"][c]["exceeded"]);
    EXPECT_EQ(j_off["controllers"][c]["stopped_early"], 0);
  }
}

TEST_F(RobustStudy, SummaryJsonAndReportSayWhatTheStatisticIs) {
  const fs::path out = Run(2, "two");
  const auto j = nlohmann::json::parse(ReadText(out / "summary.json"));
  EXPECT_EQ(j["robust"]["samples"], 4);
  EXPECT_EQ(j["robust"]["statistic"], "max");
  EXPECT_EQ(j["robust"]["redrawn"], 0);
  for (const auto& c : j["controllers"]) {
    EXPECT_EQ(c["robust"]["samples"], 4);
    EXPECT_EQ(c["robust"]["statistic"], "max");
    EXPECT_EQ(c["robust"]["alpha"], 0.25);
    EXPECT_TRUE(c["knee"].contains("IAE"));
    ASSERT_TRUE(c.contains("nominal"));
    for (const auto& p : c["nominal"]["front"]) EXPECT_TRUE(p["sampled"].contains("max_error"));
  }
  const std::string md = ReadText(out / "report.md");
  EXPECT_NE(md.find("## Robust objectives"), std::string::npos);
  EXPECT_NE(md.find("the robust front beside the nominal front under the same samples"), std::string::npos);
  EXPECT_NE(md.find("drawn again: 0 were"), std::string::npos);
  // The recipe as written reads back (with its robust block).
  const TuningRecipe again = LoadTuningRecipe((out / "recipe.yaml").string());
  ASSERT_TRUE(again.robust);
  EXPECT_EQ(again.robust->samples, 4);
  EXPECT_EQ(again.robust->seed, 3u);
  EXPECT_EQ(*again.robust->plant_uncertainty.B_std, (std::array<double, 6>{0.026, 0.025, 5e-5, 0.1, 3e-4, 0.1}));
}

TEST_F(RobustStudy, PickRankReturnsThatFrontRowAndTheRos2FileRoundTrips) {
  const fs::path out = Run(2, "two");
  const fs::path study = *dir_ / "picked.yaml";
  const testing_util::Output o =
      RunCli("pick '" + out.string() + "' --controller SMC+Clegg --rank 2 --out '" + study.string() +
                 "' --ros2-params clegg_controller",
             *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("front row 2 of"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("robust statistics (max over 4 plant samples)"), std::string::npos) << o.out;
  const FrontTable front = ReadFrontTable((out / "front_SMC_Clegg.csv").string());
  const FrontRow& row = front.rows[1];
  ASSERT_EQ(row.rank, 2);
  const StudyConfig picked = LoadStudyConfig(study.string());
  ASSERT_EQ(picked.controllers.size(), 1u);
  const ControllerConfig& c = picked.controllers[0];
  for (std::size_t g = 0; g < front.gain_names.size(); ++g)
    EXPECT_EQ(c.Get(front.gain_names[g]), row.gains[g]) << front.gain_names[g];
  // The picked study simulates what the front row says (nominal plant: the
  // robust front's metrics are the max over samples, so at least as large).
  const RunResult r = ClosedLoop(picked.scenario).Run(c);
  EXPECT_LE(r.metrics[Metric::kIAE], front.Metric(row, "IAE") * (1 + 1e-6));

  const fs::path ros = *dir_ / "picked_ros2_params.yaml";
  const std::string text = ReadText(ros);
  const YAML::Node y = YAML::Load(text);
  const YAML::Node p = y["clegg_controller"]["ros__parameters"];
  ASSERT_TRUE(p.IsMap()) << text;
  EXPECT_EQ(p["controller_type"].as<std::string>(), "smc_clegg");
  for (const char* key : {"lambda1", "kD", "delta", "K_Cl", "sigma_min", "damping"})
    EXPECT_EQ(p[key].as<double>(), c.Get(key)) << key;
  EXPECT_EQ(p["reset_filter_window"].as<int>(), 5);
  EXPECT_EQ(p["sample_time"].as<double>(), 0.01);
  // Doubles are typed as doubles by ROS 2: a '.' or an exponent in each literal.
  for (const char* key : {"lambda1", "kD", "delta", "K_Cl", "sample_time"}) {
    const std::string lit = p[key].Scalar();
    EXPECT_NE(lit.find_first_of(".e"), std::string::npos) << key << ": " << lit;
  }
  EXPECT_EQ(p["reset_filter_window"].Scalar().find('.'), std::string::npos);
}

TEST_F(RobustStudy, PickWhereMinimisesAmongTheRowsThatSatisfyTheCondition) {
  const fs::path out = Run(2, "two");
  const FrontTable front = ReadFrontTable((out / "front_SMC.csv").string());
  const double median_iae = front.Metric(front.rows[front.rows.size() / 2], "IAE");
  PickRule rule;
  rule.kind = PickRule::Kind::kWhere;
  rule.where = ParsePickCondition("IAE <= " + std::to_string(median_iae));
  rule.minimise = "TVu";
  const Pick pick = PickFromResults(out.string(), "SMC", rule);
  double best = 1e300;
  int best_rank = 0;
  for (const FrontRow& r : front.rows) {
    if (front.Metric(r, "IAE") <= rule.where->value && front.Metric(r, "TVu") < best) {
      best = front.Metric(r, "TVu");
      best_rank = r.rank;
    }
  }
  EXPECT_EQ(pick.row.rank, best_rank);
  ASSERT_TRUE(pick.nominal_row) << "the robust study has a nominal front: the same rule picks there too";
  const std::string text = PickSummaryText(pick);
  EXPECT_NE(text.find("the same rule on the nominal front"), std::string::npos) << text;
}

TEST_F(RobustStudy, PickRefusesBadConditionsAndRanksWithExitCode2) {
  const fs::path out = Run(2, "two");
  const std::string base = "pick '" + out.string() + "' --controller SMC --out '" + (*dir_ / "x.yaml").string() + "' ";
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--where 'IAE<=abc' --minimise TVu", "--where: 'IAE<=abc': 'abc' is not a finite number"},
      {"--where 'IAE=0.1' --minimise TVu", "--where: 'IAE=0.1': no comparison"},
      {"--where 'FOO<1' --minimise TVu", "unknown metric 'FOO'"},
      {"--where 'IAE<0.1<0.2' --minimise TVu", "more than one comparison"},
      {"--where 'IAE<=0.02'", "needs --minimise"},
      {"--where 'IAE<=1e-9' --minimise TVu", "no front row has IAE <= 1e-09"},
      {"--rank 100000", "--rank: must be in 1.."},
      {"--knee --rank 1", "give exactly one of"},
      {"--knee --ros2-params 9node", "is not a ROS 2 node name"},
  };
  for (const Case& c : cases) {
    const testing_util::Output o = RunCli(base + c.args, *dir_);
    EXPECT_EQ(o.code, 2) << c.args << ": " << o.err;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << c.args << ": " << o.err;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "x.yaml")) << "nothing is written for a refused pick";
}

TEST_F(RobustStudy, SensitivityOfAPickWritesTheTableAndTheBoxPlotData) {
  const fs::path out = Run(2, "two");
  const fs::path study = *dir_ / "knee.yaml";
  const testing_util::Output o = RunCli("pick '" + out.string() + "' --controller SMC+Clegg --knee --out '" +
                                            study.string() + "' --sensitivity --threads 2",
                                        *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const fs::path sens = *dir_ / "knee_sensitivity";
  const auto j = nlohmann::json::parse(ReadText(sens / "sensitivity.json"));
  ASSERT_EQ(j["gains"].size(), 4u);  // lambda1, kD, delta, K_Cl of smc_clegg
  for (const auto& g : j["gains"]) {
    // E from the +-5 % runs, recomputed from the values written beside it.
    const auto& runs = g["runs"];
    if (!runs[1]["in_domain"].get<bool>() || !runs[2]["in_domain"].get<bool>()) continue;
    const double lo = runs[1]["IAE"].get<double>(), hi = runs[2]["IAE"].get<double>();
    EXPECT_NEAR(g["elasticity"]["IAE"].get<double>(), (std::log(hi) - std::log(lo)) / (std::log(1.05) - std::log(0.95)),
                1e-12)
        << g["gain"];
  }
  ASSERT_EQ(j["sampled"].size(), 2u) << "box plots of the nominal and the robust pick";
  EXPECT_EQ(j["sampled"][0]["runs"].size(), 4u);
  const std::string md = ReadText(sens / "report.md");
  EXPECT_NE(md.find("| gain | value | -10 % | -5 % | +5 % | +10 % | E | E10 |"), std::string::npos) << md;
}

// ---- bad recipe keys ----

TEST(RobustRecipe, BadKeysExitWithCode2AndFileLine) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-robust-keys-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // An identified.yaml as written before the covariance was added: std only.
  std::ofstream(dir / "old_identified.yaml") << "usable: true\nplant:\n  B: [0.26, 0.25, -5.0e-4, 1.0, 0.003, 1.08]\n"
                                                "identification:\n  std: [0.001, 0.001, 0.0001, 0.001, 0.0001, 0.001]\n";
  const std::string head = "name: bad\nscenario: " + kSource + "/studies/paper.yaml\ntune: [SMC]\ntuning:\n";
  struct Case {
    std::string robust, message;
  } cases[] = {
      {"  robust: {samples: 0, plant_uncertainty: {B_std: [0.01, 0.01, 0, 0, 0, 0]}}",
       "study.yaml:5: tuning.robust.samples: must be in [1, 4096], got 0"},
      {"  robust: {alpha: 1.5, plant_uncertainty: {B_std: [0.01, 0.01, 0, 0, 0, 0]}}",
       "study.yaml:5: tuning.robust.alpha: must be in (0, 1], got 1.5"},
      {"  robust: {plant_uncertainty: {from: old_identified.yaml}}",
       "study.yaml:5: tuning.robust.plant_uncertainty.from: '" + (dir / "old_identified.yaml").string() +
           "' has no identification.covariance"},
      {"  robust: {plant_uncertainty: {scale: 2}}", "give the uncertainty of B"},
      {"  robust: {plant_uncertainty: {B_std: [0.01, 0.01, 0, 0, 0, 0], covariance: [1]}}", "expected a list of 36"},
      {"  robust: {statistc: max, plant_uncertainty: {B_std: [0.01, 0.01, 0, 0, 0, 0]}}", "did you mean 'statistic'"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir / "study.yaml") << head << c.robust << "\n";
    const testing_util::Output o = RunCli("tune '" + (dir / "study.yaml").string() + "' --out '" +
                                              (dir / "out").string() + "'",
                                          dir);
    EXPECT_EQ(o.code, 2) << c.robust << ": " << o.err;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << c.robust << "\n" << o.err;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
