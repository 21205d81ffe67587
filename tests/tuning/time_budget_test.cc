// budget.seconds bounds every phase of a controller's work (issue 24 item 4):
// the robust search, the nominal comparison search and the sampling of the
// nominal front. The time is a fake clock that the progress callbacks move
// on (so many seconds per progress line of each phase): which phase stops,
// and after how many evaluations, depends only on the observable progress,
// never on the machine's speed or load.
#include <algorithm>
#include <atomic>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {
namespace {

const std::string kSource = CLEGGTUNE_SOURCE_DIR;

enum class Phase { kSearch, kComparison, kSampling };

Phase PhaseOf(const std::string& phase) {
  if (phase.rfind("nominal comparison: the front under", 0) == 0) return Phase::kSampling;
  if (phase.rfind("nominal comparison", 0) == 0) return Phase::kComparison;
  return Phase::kSearch;
}

struct FakeClockRun {
  TuningStudyResult result;
  // Per controller: the fake time of its first and last progress line, and
  // the most evaluations each phase reported.
  std::map<std::string, double> first, last;
  std::map<std::string, std::map<Phase, long>> queries;
};

// robust_ci (2 controllers, 80 evaluations, 4 plant samples) with
// budget.seconds = `seconds`; each progress line of a phase moves the clock
// on by that phase's step.
FakeClockRun RunWithFakeClock(double seconds, double search_step, double comparison_step, double sampling_step) {
  TuningStudy t = LoadTuningStudy(kSource + "/studies/robust_ci.yaml");
  t.recipe.seconds = seconds;
  std::atomic<double> now{1000.0};
  FakeClockRun run;
  TuneOptions options;
  options.threads = 1;
  options.draw_figure = false;
  options.clock = [&now] { return now.load(); };
  options.on_progress = [&](const std::string& controller, const SearchProgress& p) {
    const Phase phase = PhaseOf(p.phase);
    if (!run.first.count(controller)) run.first[controller] = now.load();
    long& q = run.queries[controller][phase];
    // Time passes with work done: a line with more evaluations than the
    // last of its phase, or the start of the sampling (not the line that
    // marks a search's start, nor one after a round that found nothing to do).
    const bool worked = phase == Phase::kSampling || p.queries > q;
    q = std::max(q, p.queries);
    const double step = phase == Phase::kSearch ? search_step : phase == Phase::kComparison ? comparison_step : sampling_step;
    if (worked) now = now.load() + step;
    run.last[controller] = now.load();
  };
  run.result = RunTuning(t, options, TuningSession{});
  return run;
}

bool HasWarning(const TuningStudyResult& r, const std::string& text) {
  for (const std::string& w : r.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(TimeBudget, WithoutTimePressureEveryPhaseRunsToItsEvaluationBudget) {
  const FakeClockRun run = RunWithFakeClock(100, 0.0, 0.0, 0.0);
  EXPECT_EQ(run.result.status, SearchStatus::kCompleted);
  ASSERT_EQ(run.result.controllers.size(), 2u);
  for (const ControllerTuning& c : run.result.controllers) {
    EXPECT_EQ(c.search.queries, 80) << c.configured.name;
    ASSERT_TRUE(c.robust.has_value()) << c.configured.name;
    EXPECT_EQ(c.robust->nominal_search.status, SearchStatus::kCompleted);
    EXPECT_EQ(c.robust->nominal_search.queries, 80);
    EXPECT_EQ(c.robust->nominal_sampled.size(), c.robust->nominal_front.size());
  }
  EXPECT_TRUE(run.result.warnings.empty());
}

TEST(TimeBudget, ARobustSearchThatUsesTheBudgetLeavesNoComparisonAndSaysSo) {
  // 33 s a round: the robust search may use 3/4 of 100 s, so it stops after
  // its third round (99 s); what is left cannot pay for a comparison.
  const FakeClockRun run = RunWithFakeClock(100, 33.0, 1.0, 1.0);
  EXPECT_EQ(run.result.status, SearchStatus::kTimeLimit);
  for (const ControllerTuning& c : run.result.controllers) {
    const std::string& name = c.configured.name;
    EXPECT_EQ(c.search.status, SearchStatus::kTimeLimit) << name;
    EXPECT_LT(c.search.queries, 80) << name;
    EXPECT_FALSE(c.robust.has_value()) << name;
    EXPECT_EQ(run.queries.at(name).count(Phase::kComparison), 0u) << name << ": no comparison line";
    EXPECT_LE(run.last.at(name) - run.first.at(name), 100.0) << name;
    EXPECT_TRUE(HasWarning(run.result, name + ": no nominal comparison: the robust search used the time of "
                                              "budget.seconds (100 s)"))
        << name;
  }
}

TEST(TimeBudget, TheNominalComparisonSearchStopsAtWhatIsLeftOfTheControllersBudget) {
  // The robust search is cheap (1 s a round) and completes; every round of
  // the comparison search costs 30 s, so it cannot reach its 80 evaluations
  // (4 or 5 rounds) within the ~85 s left.
  const FakeClockRun run = RunWithFakeClock(100, 1.0, 30.0, 0.0);
  EXPECT_EQ(run.result.status, SearchStatus::kTimeLimit);
  for (const ControllerTuning& c : run.result.controllers) {
    const std::string& name = c.configured.name;
    EXPECT_EQ(c.search.status, SearchStatus::kCompleted) << name;
    EXPECT_EQ(c.search.queries, 80) << name;
    ASSERT_TRUE(c.robust.has_value()) << name;
    EXPECT_EQ(c.robust->nominal_search.status, SearchStatus::kTimeLimit) << name;
    EXPECT_LT(c.robust->nominal_search.queries, 80) << name;
    EXPECT_LT(run.queries.at(name).at(Phase::kComparison), 80) << name;
    // The points that were found are all run on the samples.
    EXPECT_EQ(c.robust->nominal_sampled.size(), c.robust->nominal_front.size()) << name;
    // One round (30 s) past the budget at most: the budget is checked
    // before each evaluation, and a round's line comes after it.
    EXPECT_LE(run.last.at(name) - run.first.at(name), 100.0 + 30.0) << name;
    EXPECT_TRUE(HasWarning(run.result, name + ": the nominal comparison search was stopped by budget.seconds (100 s)"))
        << name;
  }
}

TEST(TimeBudget, TheSamplingOfTheNominalFrontStopsWhenTheBudgetIsUsed) {
  // Both searches complete; the line that starts the sampling takes the
  // clock past the budget, so no point of the nominal front is run and the
  // comparison is left out (a front with points missing would mislead).
  const FakeClockRun run = RunWithFakeClock(100, 1.0, 1.0, 1000.0);
  EXPECT_EQ(run.result.status, SearchStatus::kTimeLimit);
  for (const ControllerTuning& c : run.result.controllers) {
    const std::string& name = c.configured.name;
    EXPECT_EQ(c.search.queries, 80) << name;
    EXPECT_EQ(run.queries.at(name).at(Phase::kComparison), 80) << name;
    EXPECT_FALSE(c.robust.has_value()) << name;
    EXPECT_TRUE(HasWarning(run.result, name + ": no nominal comparison: budget.seconds (100 s) ran out while the "
                                              "nominal front was run on the plant samples"))
        << name;
  }
}

}  // namespace
}  // namespace cleggtune::tuning
