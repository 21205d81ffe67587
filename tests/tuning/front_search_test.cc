// The front search on analytic bi-objective problems with known fronts, so
// that convergence, determinism, budgets and resumption are checked in
// milliseconds, without a plant.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "cleggtune/tuning/front_search.h"

namespace cleggtune::tuning {
namespace {

// ZDT-type problems in d = 3: f1 = x1, g = 1 + 9 mean(x2, x3) >= 1, and
//   convex:     f2 = g (1 - sqrt(f1 / g))  -> front f2 = 1 - sqrt(f1)
//   non-convex: f2 = g (1 - (f1 / g)^2)    -> front f2 = 1 - f1^2
// With reference point (1.1, 1.1) the true hypervolumes are
//   convex:     0.1 + 2/3 + 0.11 = 0.876667 (int_0^1 (1.1 - 1 + sqrt f) df + 0.1 * 1.1)
//   non-convex: 0.1 + 1/3 + 0.11 = 0.543333
enum class Shape { kConvex, kNonConvex };

FunctionProblem Zdt(Shape shape, std::atomic<long>* calls = nullptr) {
  return FunctionProblem(3, {"f1", "f2"}, [shape, calls](const std::vector<double>& x) {
    if (calls) ++*calls;
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    const double f1 = x[0];
    const double r = f1 / g;
    Evaluation e;
    e.metrics = {f1, shape == Shape::kConvex ? g * (1.0 - std::sqrt(r)) : g * (1.0 - r * r)};
    return e;
  });
}

double TrueHypervolume(Shape shape) { return shape == Shape::kConvex ? 0.1 + 2.0 / 3.0 + 0.11 : 0.1 + 1.0 / 3.0 + 0.11; }

FrontSearchOptions AnalyticOptions(long evaluations, FrontMethod method) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.search = SearchKind::kClassic;  // the surrogate search has its own tests below
  o.method = method;
  o.max_evaluations = evaluations;
  o.max_seconds = 600;  // tests use evaluation budgets, never time
  o.threads = 2;
  return o;
}

struct Case {
  Shape shape;
  FrontMethod method;
};

class AnalyticFront : public ::testing::TestWithParam<Case> {};

TEST_P(AnalyticFront, ReachesNinetyNinePercentOfTheTrueHypervolumeWithinTheBudget) {
  const Case c = GetParam();
  std::atomic<long> calls{0};
  const FunctionProblem problem = Zdt(c.shape, &calls);
  const long budget = 4000;
  const FrontSearchResult r = SearchFront(problem, AnalyticOptions(budget, c.method));
  const double hv = Hypervolume2D(FrontPoints(r), {1.1, 1.1});
  EXPECT_GE(hv, 0.99 * TrueHypervolume(c.shape)) << "HV " << hv << " of " << TrueHypervolume(c.shape);
  EXPECT_LE(hv, TrueHypervolume(c.shape) + 1e-9);  // a sanity bound: no point beyond the true front
  EXPECT_LE(r.queries, budget);
  // Every evaluation is archived once; nothing is computed twice.
  EXPECT_EQ(static_cast<long>(r.archive.size()), calls.load());
  EXPECT_EQ(r.simulations, calls.load());
  EXPECT_EQ(r.status, SearchStatus::kCompleted);
  // The front is sorted by f1 with f2 strictly decreasing, all feasible.
  for (std::size_t k = 1; k < r.front.size(); ++k) {
    EXPECT_LT(r.archive[r.front[k - 1]].objectives[0], r.archive[r.front[k]].objectives[0]);
    EXPECT_GT(r.archive[r.front[k - 1]].objectives[1], r.archive[r.front[k]].objectives[1]);
  }
  EXPECT_GT(r.nlopt_results.size(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Problems, AnalyticFront,
    ::testing::Values(Case{Shape::kConvex, FrontMethod::kEpsilonConstraint},
                      Case{Shape::kNonConvex, FrontMethod::kEpsilonConstraint},
                      Case{Shape::kConvex, FrontMethod::kTchebycheff},
                      Case{Shape::kNonConvex, FrontMethod::kTchebycheff}),
    [](const auto& info) {
      return std::string(info.param.shape == Shape::kConvex ? "Convex" : "NonConvex") +
             (info.param.method == FrontMethod::kEpsilonConstraint ? "EpsilonConstraint" : "Tchebycheff");
    });

void ExpectSameArchive(const FrontSearchResult& a, const FrontSearchResult& b) {
  ASSERT_EQ(a.archive.size(), b.archive.size());
  for (std::size_t i = 0; i < a.archive.size(); ++i) {
    ASSERT_EQ(a.archive[i].parameters, b.archive[i].parameters) << "entry " << i;
    ASSERT_EQ(a.archive[i].subproblem, b.archive[i].subproblem) << "entry " << i;
  }
  EXPECT_EQ(a.front, b.front);
  EXPECT_EQ(a.knee, b.knee);
  EXPECT_EQ(a.queries, b.queries);
}

TEST(FrontSearch, SameSeedGivesTheSameArchiveOnOneTwoAndFourThreads) {
  const FunctionProblem problem = Zdt(Shape::kNonConvex);
  FrontSearchOptions o = AnalyticOptions(800, FrontMethod::kEpsilonConstraint);
  o.threads = 1;
  const FrontSearchResult one = SearchFront(problem, o);
  o.threads = 2;
  const FrontSearchResult two = SearchFront(problem, o);
  o.threads = 4;
  const FrontSearchResult four = SearchFront(problem, o);
  ExpectSameArchive(one, two);
  ExpectSameArchive(one, four);
  o.seed = 2;
  const FrontSearchResult other = SearchFront(problem, o);
  EXPECT_NE(other.archive[5].parameters, one.archive[5].parameters);  // a design point
}

TEST(FrontSearch, ConstraintsAreCheckedOnEveryEvaluationAndBoundTheFront) {
  const FunctionProblem problem = Zdt(Shape::kConvex);
  FrontSearchOptions o = AnalyticOptions(1500, FrontMethod::kEpsilonConstraint);
  o.constraints = {{"f1", std::nullopt, 0.3}, {"f2", 0.5, std::nullopt}};  // f1 >= 0.3, f2 <= 0.5
  const FrontSearchResult r = SearchFront(problem, o);
  ASSERT_FALSE(r.front.empty());
  for (std::size_t i : r.front) {
    EXPECT_GE(r.archive[i].objectives[0], 0.3);
    EXPECT_LE(r.archive[i].objectives[1], 0.5);
  }
  long infeasible = 0;
  for (const ArchiveEntry& e : r.archive) {
    const bool ok = e.objectives[0] >= 0.3 && e.objectives[1] <= 0.5;
    EXPECT_EQ(e.feasible, ok);
    infeasible += ok ? 0 : 1;
  }
  EXPECT_EQ(r.infeasible, infeasible);
  // The constrained front runs from f1 = 0.3 (f2 = 1 - sqrt 0.3) to f1 = 1.
  EXPECT_NEAR(r.archive[r.front.front()].objectives[0], 0.3, 0.01);
  EXPECT_NEAR(r.archive[r.front.back()].objectives[0], 1.0, 0.01);
}

TEST(FrontSearch, RunsThatStopEarlyAreInfeasibleHoweverGoodTheirPartialMetrics) {
  // Where x1 < 0.5 the "run" stops early with tiny partial metrics: they
  // would dominate everything if they were trusted.
  const FunctionProblem problem(3, {"f1", "f2"}, [](const std::vector<double>& x) {
    Evaluation e;
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    if (x[0] < 0.5) {
      e.completed = false;
      e.progress = x[0];
      e.metrics = {0.0, 0.0};
      e.message = "diverged";
      return e;
    }
    e.metrics = {x[0], g * (1.0 - std::sqrt(x[0] / g))};
    return e;
  });
  const FrontSearchResult r = SearchFront(problem, AnalyticOptions(800, FrontMethod::kEpsilonConstraint));
  ASSERT_FALSE(r.front.empty());
  for (std::size_t i : r.front) {
    EXPECT_TRUE(r.archive[i].evaluation.completed);
    EXPECT_GE(r.archive[i].objectives[0], 0.5);
  }
  EXPECT_GT(r.not_completed, 0);
  long counted = 0;
  for (const ArchiveEntry& e : r.archive) counted += e.evaluation.completed ? 0 : 1;
  EXPECT_EQ(r.not_completed, counted);
}

TEST(FrontSearch, APreloadedCacheReplaysTheSearchWithoutEvaluating) {
  std::atomic<long> calls{0};
  const FunctionProblem problem = Zdt(Shape::kConvex, &calls);
  const FrontSearchOptions o = AnalyticOptions(600, FrontMethod::kEpsilonConstraint);
  // First session: record every new evaluation as evaluations.csv would.
  std::vector<ArchiveEntry> log;
  FrontSearchCallbacks callbacks;
  callbacks.on_new_evaluation = [&](const ArchiveEntry& e) { log.push_back(e); };
  const FrontSearchResult first = SearchFront(problem, o, nullptr, callbacks);
  EXPECT_EQ(static_cast<long>(log.size()), calls.load());

  EvaluationCache cache;
  for (const ArchiveEntry& e : log) cache.Preload(EvaluationCache::MakeKey(e.parameters), e.evaluation);
  calls = 0;
  const FrontSearchResult replay = SearchFront(problem, o, &cache);
  EXPECT_EQ(calls.load(), 0);
  EXPECT_EQ(replay.simulations, 0);
  EXPECT_EQ(replay.replayed, static_cast<long>(replay.archive.size()));
  ExpectSameArchive(first, replay);
}

TEST(FrontSearch, AnInterruptedSearchResumedFromItsEvaluationsEndsWithTheSameFront) {
  std::atomic<long> calls{0};
  const FunctionProblem problem = Zdt(Shape::kNonConvex, &calls);
  FrontSearchOptions o = AnalyticOptions(700, FrontMethod::kEpsilonConstraint);
  const FrontSearchResult whole = SearchFront(problem, o);
  const long total = calls.exchange(0);

  EvaluationCache cache;
  o.max_new_evaluations = 250;
  const FrontSearchResult cut = SearchFront(problem, o, &cache);
  EXPECT_EQ(cut.status, SearchStatus::kInterrupted);
  EXPECT_EQ(calls.load(), 250);
  const long before = calls.exchange(0);

  // Resume: the cache now holds what the interrupted session computed.
  EvaluationCache resumed;
  for (const ArchiveEntry& e : cut.archive) resumed.Preload(EvaluationCache::MakeKey(e.parameters), e.evaluation);
  o.max_new_evaluations = -1;
  const FrontSearchResult rest = SearchFront(problem, o, &resumed);
  EXPECT_EQ(rest.status, SearchStatus::kCompleted);
  ExpectSameArchive(whole, rest);
  // Nothing was evaluated twice: the two sessions together did the work once.
  EXPECT_EQ(before + calls.load(), total);
}

TEST(FrontSearch, TheStopFlagInterrupts) {
  const FunctionProblem problem = Zdt(Shape::kConvex);
  FrontSearchOptions o = AnalyticOptions(500, FrontMethod::kEpsilonConstraint);
  std::atomic<bool> stop{true};
  o.stop = &stop;
  const FrontSearchResult r = SearchFront(problem, o);
  EXPECT_EQ(r.status, SearchStatus::kInterrupted);
  EXPECT_TRUE(r.archive.empty());
}

TEST(FrontSearch, TheTimeBudgetStopsTheSearchAndSaysSo) {
  const FunctionProblem slow(2, {"f1", "f2"}, [](const std::vector<double>& x) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    Evaluation e;
    e.metrics = {x[0], 1.0 - x[0] + x[1]};
    return e;
  });
  FrontSearchOptions o = AnalyticOptions(100000, FrontMethod::kEpsilonConstraint);
  o.objectives = {"f1", "f2"};
  o.max_seconds = 0.2;
  const FrontSearchResult r = SearchFront(slow, o);
  EXPECT_EQ(r.status, SearchStatus::kTimeLimit);
  EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
  EXPECT_LT(r.queries, 100000);
  EXPECT_LT(r.wall_ms, 5000.0);
}

// ---- the surrogate search at small budgets ----

// ZDT3 in d = 3: f2 = g (1 - sqrt(f1 / g) - (f1 / g) sin(10 pi f1)), a front of
// five disconnected pieces on x2 = x3 = 0.
FunctionProblem Zdt3() {
  return FunctionProblem(3, {"f1", "f2"}, [](const std::vector<double>& x) {
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    const double f1 = x[0], r = f1 / g;
    Evaluation e;
    e.metrics = {f1, g * (1.0 - std::sqrt(r) - r * std::sin(10.0 * std::numbers::pi * f1))};
    return e;
  });
}

// The true hypervolume of ZDT3 at reference (1.1, 1.1): the non-dominated
// part of the curve f2 = 1 - sqrt(f1) - f1 sin(10 pi f1), sampled at 2e5 + 1
// points (a discretisation error below 1e-5).
double Zdt3Hypervolume() {
  std::vector<ObjectivePoint> curve;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double f1 = static_cast<double>(i) / n;
    curve.push_back({f1, 1.0 - std::sqrt(f1) - f1 * std::sin(10.0 * std::numbers::pi * f1)});
  }
  return Hypervolume2D(curve, {1.1, 1.1});
}

FrontSearchOptions SurrogateOptions(long evaluations) {
  FrontSearchOptions o = AnalyticOptions(evaluations, FrontMethod::kEpsilonConstraint);
  o.search = SearchKind::kSurrogate;
  return o;
}

TEST(SurrogateSearch, ConvexFrontAtTwoHundredEvaluations) {
  std::atomic<long> calls{0};
  const FrontSearchResult r = SearchFront(Zdt(Shape::kConvex, &calls), SurrogateOptions(200));
  const double hv = Hypervolume2D(FrontPoints(r), {1.1, 1.1});
  EXPECT_GE(hv, 0.99 * TrueHypervolume(Shape::kConvex)) << "HV " << hv;
  EXPECT_LE(hv, TrueHypervolume(Shape::kConvex) + 1e-9);
  EXPECT_EQ(r.queries, 200);
  EXPECT_EQ(calls.load(), 200);  // every query a new point: candidates skip the archive
  EXPECT_EQ(r.status, SearchStatus::kCompleted);
}

TEST(SurrogateSearch, NonConvexFrontAtTwoHundredEvaluations) {
  const FrontSearchResult r = SearchFront(Zdt(Shape::kNonConvex), SurrogateOptions(200));
  const double hv = Hypervolume2D(FrontPoints(r), {1.1, 1.1});
  EXPECT_GE(hv, 0.99 * TrueHypervolume(Shape::kNonConvex)) << "HV " << hv;
  EXPECT_LE(hv, TrueHypervolume(Shape::kNonConvex) + 1e-9);
}

TEST(SurrogateSearch, DisconnectedFrontAtTwoHundredEvaluations) {
  const double truth = Zdt3Hypervolume();
  const FrontSearchResult r = SearchFront(Zdt3(), SurrogateOptions(200));
  const double hv = Hypervolume2D(FrontPoints(r), {1.1, 1.1});
  EXPECT_GE(hv, 0.99 * truth) << "HV " << hv << " of " << truth;
  EXPECT_LE(hv, truth + 1e-4);
  // Every one of the five pieces of the front is reached.
  const std::vector<std::pair<double, double>> pieces = {{0.0, 0.0831}, {0.1822, 0.2578}, {0.4093, 0.4539},
                                                         {0.6183, 0.6525}, {0.8233, 0.8518}};
  for (const auto& [lo, hi] : pieces) {
    bool reached = false;
    for (const ObjectivePoint& p : FrontPoints(r)) reached = reached || (p[0] >= lo - 0.01 && p[0] <= hi + 0.01);
    EXPECT_TRUE(reached) << "piece [" << lo << ", " << hi << "]";
  }
}

TEST(SurrogateSearch, SameArchiveOnOneAndTwoThreadsAndAfterAResume) {
  std::atomic<long> calls{0};
  const FunctionProblem problem = Zdt(Shape::kNonConvex, &calls);
  FrontSearchOptions o = SurrogateOptions(120);
  o.threads = 1;
  const FrontSearchResult one = SearchFront(problem, o);
  const long total = calls.exchange(0);
  o.threads = 2;
  const FrontSearchResult two = SearchFront(problem, o);
  ExpectSameArchive(one, two);
  calls = 0;
  // Interrupted after 70 new evaluations, resumed from what it computed:
  // the surrogate is a function of the archive, so the same path.
  EvaluationCache cache;
  o.max_new_evaluations = 70;
  const FrontSearchResult cut = SearchFront(problem, o, &cache);
  EXPECT_EQ(cut.status, SearchStatus::kInterrupted);
  EvaluationCache resumed;
  for (const ArchiveEntry& e : cut.archive) resumed.Preload(EvaluationCache::MakeKey(e.parameters), e.evaluation);
  o.max_new_evaluations = -1;
  calls = 0;
  const FrontSearchResult rest = SearchFront(problem, o, &resumed);
  ExpectSameArchive(one, rest);
  EXPECT_EQ(calls.load() + static_cast<long>(cut.archive.size()), total);
  EXPECT_GT(one.surrogate_ms, 0.0);
}

TEST(SurrogateSearch, RunsThatStopEarlyAreModelledAndNeverReachTheFront) {
  // As above: where x1 < 0.5 the run stops early with tiny partial metrics.
  const FunctionProblem problem(3, {"f1", "f2"}, [](const std::vector<double>& x) {
    Evaluation e;
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    if (x[0] < 0.5) {
      e.completed = false;
      e.progress = x[0];
      e.metrics = {0.0, 0.0};
      return e;
    }
    e.metrics = {x[0], g * (1.0 - std::sqrt(x[0] / g))};
    return e;
  });
  const FrontSearchResult r = SearchFront(problem, SurrogateOptions(150));
  ASSERT_FALSE(r.front.empty());
  for (std::size_t i : r.front) EXPECT_GE(r.archive[i].objectives[0], 0.5);
  // The front left is f2 = 1 - sqrt(f1) on [0.5, 1]; its hypervolume at
  // (1.1, 1.1): int_0.5^1 (1.1 - 1 + sqrt f) df + (1.1 - 1) 1.1
  //           = 0.05 + (2/3)(1 - 0.5^1.5) + 0.11.
  const double truth = 0.05 + (2.0 / 3.0) * (1.0 - std::pow(0.5, 1.5)) + 0.11;
  const double hv = Hypervolume2D(FrontPoints(r), {1.1, 1.1});
  EXPECT_GE(hv, 0.99 * truth) << hv << " of " << truth;
  EXPECT_LE(hv, truth + 1e-9);
  // Most of the budget is spent where runs complete: the model learns where they fail.
  EXPECT_LT(r.not_completed, 150 / 3) << r.not_completed;
}

TEST(SurrogateSearch, TheTimeBudgetAndTheStopFlagStopItAndSayWhy) {
  const FunctionProblem slow(2, {"f1", "f2"}, [](const std::vector<double>& x) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    Evaluation e;
    e.metrics = {x[0], 1.0 - x[0] + x[1]};
    return e;
  });
  FrontSearchOptions o = SurrogateOptions(100000);
  o.max_seconds = 0.3;
  const FrontSearchResult r = SearchFront(slow, o);
  EXPECT_EQ(r.status, SearchStatus::kTimeLimit);
  EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
  EXPECT_GT(r.queries, 0);
  EXPECT_LT(r.wall_ms, 5000.0);
  std::atomic<bool> stop{true};
  o.stop = &stop;
  const FrontSearchResult stopped = SearchFront(slow, o);
  EXPECT_EQ(stopped.status, SearchStatus::kInterrupted);
  EXPECT_TRUE(stopped.archive.empty());
}

TEST(FrontSearch, InvalidOptionsAreRejectedWithTheReason) {
  const FunctionProblem problem = Zdt(Shape::kConvex);
  FrontSearchOptions o = AnalyticOptions(100, FrontMethod::kEpsilonConstraint);
  std::string error;
  o.objectives = {"f1", "f3"};
  EXPECT_FALSE(o.IsValid(problem, &error));
  EXPECT_NE(error.find("unknown objective metric 'f3'"), std::string::npos) << error;
  EXPECT_THROW(SearchFront(problem, o), std::invalid_argument);
  o.objectives = {"f1", "f2"};
  o.max_evaluations = 0;
  EXPECT_FALSE(o.IsValid(problem, &error));
  EXPECT_NE(error.find("max_evaluations"), std::string::npos) << error;
}

}  // namespace
}  // namespace cleggtune::tuning
