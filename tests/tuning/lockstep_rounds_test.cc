// A search round's candidates in lockstep batches (Problem::BatchSize > 1):
// a problem whose values depend, like a batched closed loop's, on the batch
// each point was evaluated in must still give byte-identical archives on 1,
// 2 and 3 threads, stop one candidate without the others, and resume to the
// uninterrupted archive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "cleggtune/tuning/front_search.h"

namespace cleggtune::tuning {
namespace {

// ZDT-type (front f2 = 1 - f1^2) in d = 3, whose every value carries a
// perturbation of relative size 1e-12 that depends on the whole batch it was
// evaluated in (its size and the sum of its points), as a batched run's step
// sequence does. The batches asked are logged.
class BatchDependentProblem : public Problem {
 public:
  explicit BatchDependentProblem(int batch) : batch_(batch) {}
  int Dimension() const override { return 3; }
  std::vector<std::string> ParameterNames() const override { return {"x1", "x2", "x3"}; }
  std::vector<double> Parameters(const std::vector<double>& x) const override { return x; }
  std::vector<std::string> MetricNames() const override { return {"f1", "f2"}; }
  Evaluation Evaluate(const std::vector<double>& x) const override { return EvaluateBatchWithin({x}, {})[0]; }
  int BatchSize() const override { return batch_; }
  std::vector<Evaluation> EvaluateBatchWithin(const std::vector<std::vector<double>>& xs,
                                              const EvaluationLimits&) const override {
    double sum = 0.0;
    for (const auto& x : xs) sum += x[0] + 2 * x[1] + 3 * x[2];
    const double wobble = 1.0 + 1e-12 * (static_cast<double>(xs.size()) + std::sin(sum));
    std::vector<Evaluation> out;
    for (const auto& x : xs) {
      const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
      const double r = x[0] / g;
      Evaluation e;
      e.metrics = {x[0] * wobble, g * (1.0 - r * r) * wobble};
      out.push_back(e);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    batches_.push_back(xs.size());
    evaluated_ += static_cast<long>(xs.size());
    return out;
  }
  std::vector<std::size_t> batches() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return batches_;
  }
  long evaluated() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return evaluated_;
  }

 private:
  int batch_;
  mutable std::mutex mutex_;
  mutable std::vector<std::size_t> batches_;
  mutable long evaluated_ = 0;
};

FrontSearchOptions Options(SearchKind search, int threads) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.search = search;
  // The surrogate's model fits grow with the archive: a smaller budget.
  o.max_evaluations = search == SearchKind::kClassic ? 400 : 120;
  o.max_seconds = 600;  // budgets in evaluations, never time
  o.threads = threads;
  o.points = 6;
  o.starts = 2;
  return o;
}

// Every entry bit for bit: parameters, metrics, and where it came from.
void ExpectIdenticalArchives(const FrontSearchResult& a, const FrontSearchResult& b, const std::string& what) {
  ASSERT_EQ(a.archive.size(), b.archive.size()) << what;
  for (std::size_t i = 0; i < a.archive.size(); ++i) {
    ASSERT_EQ(a.archive[i].parameters, b.archive[i].parameters) << what << " entry " << i;
    ASSERT_EQ(a.archive[i].subproblem, b.archive[i].subproblem) << what << " entry " << i;
    const auto& ma = a.archive[i].evaluation.metrics;
    const auto& mb = b.archive[i].evaluation.metrics;
    ASSERT_EQ(ma.size(), mb.size());
    ASSERT_EQ(0, std::memcmp(ma.data(), mb.data(), ma.size() * sizeof(double))) << what << " entry " << i;
  }
  EXPECT_EQ(a.front, b.front) << what;
  EXPECT_EQ(a.queries, b.queries) << what;
}

class Lockstep : public ::testing::TestWithParam<SearchKind> {};

TEST_P(Lockstep, BatchDependentValuesGiveTheSameArchiveOnOneTwoAndThreeThreads) {
  const BatchDependentProblem one_p(16), two_p(16), three_p(16);
  const FrontSearchResult one = SearchFront(one_p, Options(GetParam(), 1));
  const FrontSearchResult two = SearchFront(two_p, Options(GetParam(), 2));
  const FrontSearchResult three = SearchFront(three_p, Options(GetParam(), 3));
  ASSERT_EQ(one.status, SearchStatus::kCompleted) << one.message;
  ExpectIdenticalArchives(one, two, "1 and 2 threads");
  ExpectIdenticalArchives(one, three, "1 and 3 threads");
  // The same batches were asked (in whatever order the threads took them).
  std::vector<std::size_t> b1 = one_p.batches(), b2 = two_p.batches();
  std::sort(b1.begin(), b1.end());
  std::sort(b2.begin(), b2.end());
  EXPECT_EQ(b1, b2);
  // Candidates were really batched, never more than BatchSize at once.
  EXPECT_GT(*std::max_element(b1.begin(), b1.end()), 1u);
  EXPECT_LE(*std::max_element(b1.begin(), b1.end()), 16u);
  EXPECT_LT(b1.size(), static_cast<std::size_t>(one.simulations));
  // A point two groups of one round asked for is evaluated by each (their
  // batches are their own); that is rare.
  EXPECT_GE(one_p.evaluated(), one.simulations);
  EXPECT_LE(one_p.evaluated(), one.simulations + one.simulations / 20);
}

TEST_P(Lockstep, AnInterruptedSearchResumedFromItsArchiveEndsWithTheSameArchive) {
  const BatchDependentProblem whole_p(16);
  FrontSearchOptions o = Options(GetParam(), 2);
  const FrontSearchResult whole = SearchFront(whole_p, o);

  for (long cut_at : {37L, GetParam() == SearchKind::kClassic ? 150L : 75L}) {
    const BatchDependentProblem cut_p(16);
    FrontSearchOptions oc = o;
    oc.max_new_evaluations = cut_at;
    const FrontSearchResult cut = SearchFront(cut_p, oc);
    EXPECT_EQ(cut.status, SearchStatus::kInterrupted);
    EXPECT_EQ(cut.simulations, cut_at);

    EvaluationCache cache;
    for (const ArchiveEntry& e : cut.archive) cache.Preload(EvaluationCache::MakeKey(e.parameters), e.evaluation);
    const BatchDependentProblem rest_p(16);
    const FrontSearchResult rest = SearchFront(rest_p, o, &cache);
    EXPECT_EQ(rest.status, SearchStatus::kCompleted);
    ExpectIdenticalArchives(whole, rest, "resumed after " + std::to_string(cut_at));
    EXPECT_EQ(rest.replayed, cut_at);
    EXPECT_EQ(rest.simulations + rest.replayed, static_cast<long>(rest.archive.size()));
    // Rounds the interrupted session finished (at least the design's) replay
    // without running; only batches mixing replayed and new points run again.
    // (Which points the interruption cut off depends on the threads' timing.)
    EXPECT_LE(rest_p.evaluated() + (cut_at > 37 ? 30 : 0), static_cast<long>(rest.archive.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(Searches, Lockstep, ::testing::Values(SearchKind::kClassic, SearchKind::kSurrogate),
                         [](const auto& info) { return std::string(info.param.name()); });

// A problem that cannot batch (BatchSize 1) is evaluated one point at a
// time, as before batching existed.
TEST(Lockstep, BatchSizeOneEvaluatesOnePointAtATime) {
  const BatchDependentProblem p(1);
  const FrontSearchResult r = SearchFront(p, Options(SearchKind::kClassic, 2));
  const std::vector<std::size_t> b = p.batches();
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(*std::max_element(b.begin(), b.end()), 1u);
  EXPECT_EQ(static_cast<long>(b.size()), r.simulations);
}

}  // namespace
}  // namespace cleggtune::tuning
