// The progress of a front search reports the time it spent on its models
// (SearchProgress::model_seconds), which the study's time-left estimate
// separates from the evaluations' (tuning/study_time_left.h): the surrogate
// search's grows from its first model round on and is the same total as
// the result's surrogate_ms; the classic search has none.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/problem.h"

namespace cleggtune::tuning {
namespace {

FunctionProblem Zdt() {
  return FunctionProblem(3, {"f1", "f2"}, [](const std::vector<double>& x) {
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    Evaluation e;
    e.metrics = {x[0], g * (1.0 - std::sqrt(x[0] / g))};
    return e;
  });
}

std::vector<SearchProgress> Progress(SearchKind kind, FrontSearchResult* result) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.search = kind;
  o.max_evaluations = 90;
  o.max_seconds = 600;  // an evaluation budget, never time
  o.threads = 1;
  std::vector<SearchProgress> lines;
  FrontSearchCallbacks callbacks;
  callbacks.on_progress = [&](const SearchProgress& p) { lines.push_back(p); };
  *result = SearchFront(Zdt(), o, nullptr, callbacks);
  return lines;
}

TEST(SearchModelTime, TheSurrogateReportsItsModelTimeAsItGrows) {
  FrontSearchResult r;
  const std::vector<SearchProgress> lines = Progress(SearchKind::kSurrogate, &r);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines.front().model_seconds, 0.0) << "the design has no model";
  for (std::size_t k = 1; k < lines.size(); ++k) EXPECT_GE(lines[k].model_seconds, lines[k - 1].model_seconds);
  EXPECT_GT(lines.back().model_seconds, 0.0);
  // The last line comes after the last round: the search's whole model time.
  EXPECT_NEAR(lines.back().model_seconds, r.surrogate_ms / 1000, 1e-9);
}

TEST(SearchModelTime, TheClassicSearchHasNone) {
  FrontSearchResult r;
  for (const SearchProgress& p : Progress(SearchKind::kClassic, &r)) EXPECT_EQ(p.model_seconds, 0.0) << p.phase;
}

}  // namespace
}  // namespace cleggtune::tuning
