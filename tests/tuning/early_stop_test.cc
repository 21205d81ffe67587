// The early stop (recipe key early_stop): a run that exceeds a `max`
// constraint ends there, and the search must not notice. Checked on an
// analytic problem whose metrics grow along a "run" (so that the fronts and
// archives with and without the stop can be compared in milliseconds), on
// the closed loop's record of the first exceeded sample, and on the CI
// tuning study.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <atomic>
#include <cmath>
#include <numbers>

#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/tuning_study.h"
#include "test_util/short_scenario.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;

// A "run" of N steps over x in [0, 1]^2 whose metrics accumulate step by step:
//   f1 = sum_k (x1 + 0.02) / N                        -> x1 + 0.02 at the end
//   f2 = sum_k ((1 - x1)^2 + 0.3 x2 + 0.05) / N         -> (1 - x1)^2 + 0.3 x2 + 0.05
//   peak = max_k 2 x2 sin(pi k / N)                    -> constrained: peak <= 0.6,
// i.e. feasible iff x2 <= 0.3, first exceeded at the k where sin(pi k / N) >
// 0.3 / x2 (earlier for larger x2). Runs with x1 + x2 > 1.7 "diverge" at
// step N / 2 (a failure of their own).
class GrowingProblem : public Problem {
 public:
  static constexpr long kSteps = 400;
  explicit GrowingProblem(std::atomic<long>* steps = nullptr) : steps_(steps) {}
  int Dimension() const override { return 2; }
  std::vector<std::string> ParameterNames() const override { return {"x1", "x2"}; }
  std::vector<double> Parameters(const std::vector<double>& x) const override { return x; }
  std::vector<std::string> MetricNames() const override { return {"f1", "f2", "peak"}; }
  Evaluation Evaluate(const std::vector<double>& x) const override { return EvaluateWithin(x, {}); }
  Evaluation EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const override {
    ExceedanceWatch watch(limits, kSteps, MetricNames());
    double m[3] = {0, 0, 0};
    Evaluation e;
    long k = 0;
    for (; k < kSteps; ++k) {
      if (steps_) ++*steps_;
      m[0] += (x[0] + 0.02) / kSteps;
      m[1] += ((1 - x[0]) * (1 - x[0]) + 0.3 * x[1] + 0.05) / kSteps;
      m[2] = std::max(m[2], 2 * x[1] * std::sin(std::numbers::pi * static_cast<double>(k) / kSteps));
      const std::string why = watch.Observe(k + 1, [&](int i) { return m[i]; });
      if (!why.empty()) {
        e.completed = false;
        e.status = "constraint";
        e.message = why;
        ++k;
        break;
      }
      if (x[0] + x[1] > 1.7 && k + 1 == kSteps / 2) {
        e.completed = false;
        e.status = "diverged";
        ++k;
        break;
      }
    }
    e.progress = e.completed ? 1.0 : static_cast<double>(k) / kSteps;
    e.metrics = {m[0], m[1], m[2]};
    if (!limits.max_bounds.empty()) e.exceeded = watch.exceeded();
    return e;
  }

 private:
  std::atomic<long>* steps_;
};

FrontSearchOptions Options(SearchKind kind, bool early_stop) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.constraints = {MetricConstraint{"peak", 0.6, std::nullopt}};
  o.search = kind;
  o.max_evaluations = kind == SearchKind::kSurrogate ? 120 : 300;
  o.max_seconds = 600;
  o.threads = 2;
  o.early_stop = early_stop;
  return o;
}

// Everything the search decided from: the same archive (points, order,
// feasibility, penalties' inputs) and the same front. Only a stopped run's
// metrics, status, progress and message may differ.
void ExpectSameSearch(const FrontSearchResult& on, const FrontSearchResult& off) {
  ASSERT_EQ(on.archive.size(), off.archive.size());
  for (std::size_t i = 0; i < on.archive.size(); ++i) {
    const ArchiveEntry& a = on.archive[i];
    const ArchiveEntry& b = off.archive[i];
    EXPECT_EQ(a.x, b.x) << i;
    EXPECT_EQ(a.feasible, b.feasible) << i;
    EXPECT_EQ(a.subproblem, b.subproblem) << i;
    EXPECT_EQ(FailureProgress(a.evaluation), FailureProgress(b.evaluation)) << i;
    ASSERT_EQ(a.evaluation.exceeded.size(), b.evaluation.exceeded.size());
    for (std::size_t k = 0; k < a.evaluation.exceeded.size(); ++k) {
      const double p = a.evaluation.exceeded[k], q = b.evaluation.exceeded[k];
      EXPECT_TRUE((std::isnan(p) && std::isnan(q)) || p == q) << i << ": " << p << " vs " << q;
    }
    if (a.evaluation.status != "constraint") {
      EXPECT_EQ(a.evaluation.metrics, b.evaluation.metrics) << i;
      EXPECT_EQ(a.evaluation.status, b.evaluation.status) << i;
    }
  }
  EXPECT_EQ(on.front, off.front);
  EXPECT_EQ(on.knee, off.knee);
  EXPECT_EQ(on.queries, off.queries);
  EXPECT_EQ(on.exceeded, off.exceeded);
  EXPECT_EQ(on.not_completed, off.not_completed);
  EXPECT_EQ(on.infeasible, off.infeasible);
}

class EarlyStop : public ::testing::TestWithParam<SearchKind> {};

TEST_P(EarlyStop, TheAnalyticFrontAndArchiveAreTheSameWithAndWithoutIt) {
  std::atomic<long> steps_on{0}, steps_off{0};
  const GrowingProblem on_problem(&steps_on), off_problem(&steps_off);
  const FrontSearchResult on = SearchFront(on_problem, Options(GetParam(), true));
  const FrontSearchResult off = SearchFront(off_problem, Options(GetParam(), false));
  ExpectSameSearch(on, off);
  EXPECT_GT(on.stopped_early, 0);
  EXPECT_EQ(off.stopped_early, 0);
  EXPECT_GT(on.exceeded, 0);
  EXPECT_GT(on.front.size(), 10u);
  // The stop saved steps: every stopped run ended at its first exceeded bound.
  EXPECT_LT(steps_on.load(), steps_off.load());
  for (std::size_t i : on.front) EXPECT_LE(on.archive[i].evaluation.metrics[2], 0.6);
}

INSTANTIATE_TEST_SUITE_P(BothSearches, EarlyStop, ::testing::Values(SearchKind::kClassic, SearchKind::kSurrogate),
                         [](const auto& info) { return std::string(ToString(info.param)); });

TEST(EarlyStop, AnExceedanceIsPenalisedByWhenItHappenedOnly) {
  // Two runs exceeding the bound at the same sample look the same to the
  // search whatever their final metrics: their violation is infinite and
  // FailureProgress is the exceeding sample's.
  Evaluation a, b;
  a.metrics = {0.1, 0.2, 0.9};
  b.metrics = {0.1, 0.2, 5.0};
  a.exceeded = b.exceeded = {0.25};
  EXPECT_EQ(FailureProgress(a), 0.25);
  EXPECT_EQ(FailureProgress(b), 0.25);
  // Stopped earlier by a failure of its own: the earlier of the two.
  Evaluation c = a;
  c.completed = false;
  c.progress = 0.1;
  EXPECT_EQ(FailureProgress(c), 0.1);
  // Not watched (an analytic problem without EvaluateWithin): never decided
  // by progress; the search grades its final violation as before.
  Evaluation d;
  d.metrics = {0.1, 0.2, 0.9};
  EXPECT_TRUE(std::isinf(FailureProgress(d)));
}

// The closed loop records the first sample whose running max_error exceeds
// the bound; stopped there, its metrics are those of the full run's first
// samples, bit for bit.
TEST(EarlyStop, TheClosedLoopStopsAtTheFirstSampleAboveTheBound) {
  const Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic);
  const ClosedLoop loop(sc);
  const ControllerConfig c = testing_util::ShortController("smc_clegg");
  RunOptions log_options;
  log_options.record_log = true;
  const RunResult full = loop.Run(c, log_options);
  ASSERT_EQ(full.status, RunStatus::kOk);
  const double bound = 0.5 * full.metrics[Metric::kMaxError];  // exceeded somewhere mid-run
  long first = -1;
  for (std::size_t k = 0; k < full.log->e.size() && first < 0; ++k)
    if (full.log->e[k].norm() > bound) first = static_cast<long>(k);
  ASSERT_GT(first, 0);

  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  const ClosedLoopProblem problem(loop, c, space);
  const std::vector<double> x = problem.ScaledOf(c);
  EvaluationLimits limits;
  limits.max_bounds = {MaxBound{4, bound}};  // max_error
  const double n = static_cast<double>(sc.simulation.NumSamples());
  for (bool stop : {false, true}) {
    limits.early_stop = stop;
    const Evaluation e = problem.EvaluateWithin(x, limits);
    ASSERT_EQ(e.exceeded.size(), 1u);
    EXPECT_EQ(e.exceeded[0], static_cast<double>(first + 1) / n) << "stop " << stop;
    EXPECT_EQ(FailureProgress(e), static_cast<double>(first + 1) / n);
    if (!stop) {
      EXPECT_TRUE(e.completed);
      EXPECT_EQ(e.metrics[0], full.metrics[Metric::kIAE]);
      continue;
    }
    EXPECT_FALSE(e.completed);
    EXPECT_EQ(e.status, "constraint");
    EXPECT_EQ(e.metrics[ClosedLoopProblem::kSamplesIndex], static_cast<double>(first + 1));
    const auto prefix = [&](const auto& v) { return std::vector(v.begin(), v.begin() + first + 1); };
    const Metrics m = ComputeMetrics(sc.simulation.sample_time, prefix(full.log->e), prefix(full.log->U),
                                     prefix(full.log->U_D), prefix(full.log->resets));
    EXPECT_EQ(e.metrics[0], m[Metric::kIAE]);
    EXPECT_EQ(e.metrics[2], m[Metric::kTVu]);
    EXPECT_EQ(e.metrics[4], m[Metric::kMaxError]);
    EXPECT_GT(e.metrics[4], bound);
  }
}

// The CI study (the paper's plant, 10 s) with a cut budget: the same fronts
// and archives with and without the early stop.
TEST(EarlyStop, TheCiStudysFrontsAreTheSameWithAndWithoutIt) {
  TuningStudy t = LoadTuningStudy(std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/pareto_ci.yaml");
  TuneOptions options;
  options.max_evaluations = 150;
  options.threads = 2;
  options.draw_figure = false;
  t.recipe.early_stop = true;
  const TuningStudyResult on = RunTuning(t, options, TuningSession{});
  t.recipe.early_stop = false;
  const TuningStudyResult off = RunTuning(t, options, TuningSession{});
  ASSERT_EQ(on.controllers.size(), off.controllers.size());
  long stopped = 0;
  for (std::size_t c = 0; c < on.controllers.size(); ++c) {
    ExpectSameSearch(on.controllers[c].search, off.controllers[c].search);
    stopped += on.controllers[c].search.stopped_early;
    ASSERT_EQ(on.controllers[c].front.size(), off.controllers[c].front.size());
    for (std::size_t k = 0; k < on.controllers[c].front.size(); ++k)
      EXPECT_EQ(on.controllers[c].front[k].metrics, off.controllers[c].front[k].metrics);
  }
  EXPECT_GT(stopped, 0) << "the budget should reach runs that exceed max_error 0.2";
}

// --resume reads the exceeded columns back; rows recorded against other
// bounds are replayed only where their record is provably complete.
TEST(EarlyStop, ResumedRowsOfOtherBoundsAreKeptOnlyWhenProvablyComplete) {
  const std::vector<std::string> metrics = ClosedLoopProblem::RunMetricNames();
  const fs::path path = fs::temp_directory_path() / ("cleggtune-exceeded-" + std::to_string(::getpid()) + ".csv");
  // Recorded against max_error <= 0.2: a completed run within it, a
  // completed run that exceeded it at 0.3, and a run stopped there.
  std::ofstream(path) << internal::EvaluationsHeader({"lambda1"}, metrics, {"max_error<=0.2"})
                      << "SMC,design,10,ok,1,0.1,0.01,5,2,0.15,0,1.5,1000,9.99,1,,\n"
                      << "SMC,design,11,ok,0,0.1,0.01,5,2,0.25,0,1.5,1000,9.99,1,0.3,\n"
                      << "SMC,design,12,constraint,0,0.05,0.01,2,1,0.21,0,0.2,300,2.99,0.3,0.3,stopped\n";
  internal::RecordedBounds same{{"max_error<=0.2"}, {MaxBound{4, 0.2}}};
  std::vector<internal::EvaluationRow> rows = internal::ReadEvaluationsCsv(path.string(), {"lambda1"}, metrics, same.labels);
  ASSERT_EQ(rows.size(), 3u);
  for (internal::EvaluationRow& r : rows) EXPECT_TRUE(internal::PlausibleRow(r, metrics, 1000, same));
  EXPECT_EQ(rows[1].evaluation.exceeded[0], 0.3);
  EXPECT_EQ(FailureProgress(rows[2].evaluation), 0.3);
  // A tighter bound (max_error <= 0.18): only the first row's record is
  // complete (it ran to the end and never exceeded the old bound), and its
  // final max_error 0.15 is within the new one; the others are evaluated again.
  internal::RecordedBounds tighter{{"max_error<=0.18"}, {MaxBound{4, 0.18}}};
  rows = internal::ReadEvaluationsCsv(path.string(), {"lambda1"}, metrics, tighter.labels);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(internal::PlausibleRow(rows[0], metrics, 1000, tighter));
  EXPECT_TRUE(std::isnan(rows[0].evaluation.exceeded[0]));
  EXPECT_FALSE(internal::PlausibleRow(rows[1], metrics, 1000, tighter));
  EXPECT_FALSE(internal::PlausibleRow(rows[2], metrics, 1000, tighter));
  // A bound the first row's final metric exceeds: when is unknown, so it is evaluated again.
  internal::RecordedBounds tight{{"max_error<=0.1"}, {MaxBound{4, 0.1}}};
  rows = internal::ReadEvaluationsCsv(path.string(), {"lambda1"}, metrics, tight.labels);
  EXPECT_FALSE(internal::PlausibleRow(rows[0], metrics, 1000, tight));
  fs::remove(path);
}

TEST(EarlyStop, TheRecipeKeysAreDocumented) {
  bool early = false, samples = false, from = false;
  for (const KeyDoc& k : RecipeKeysDoc()) {
    early = early || (k.path == "early_stop" && k.default_value == "true");
    samples = samples || (k.path == "robust.samples" && k.default_value == "16" && k.allowed == "in [1, 4096]");
    from = from || k.path == "robust.plant_uncertainty.from";
  }
  EXPECT_TRUE(early);
  EXPECT_TRUE(samples);
  EXPECT_TRUE(from);
}

}  // namespace
}  // namespace cleggtune::tuning
