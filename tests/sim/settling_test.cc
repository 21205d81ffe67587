// The settling evidence of a run from the tail it keeps without a log
// (RunOptions::tail_seconds) is the evidence from its full log.
#include "cleggtune/sim/settling.h"

#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ShortController;
using testing_util::ShortScenario;

TEST(RunTail, HoldsExactlyTheLogsSamplesOfTheLastWindow) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 4.0);
  const ClosedLoop loop(s);
  RunOptions logged;
  logged.record_log = true;
  RunOptions tailed;
  tailed.tail_seconds = 1.5;
  const RunResult a = loop.Run(ShortController("smc_clegg"), logged);
  const RunResult b = loop.Run(ShortController("smc_clegg"), tailed);
  ASSERT_TRUE(a.log.has_value());
  ASSERT_FALSE(b.log.has_value());
  ASSERT_TRUE(b.tail.has_value());
  // t_k >= t_{N-1} - 1.5 s = 3.99 - 1.5 = 2.49 s: samples 249 .. 399.
  ASSERT_EQ(b.tail->t.size(), 151u);
  for (std::size_t i = 0; i < b.tail->t.size(); ++i) {
    EXPECT_EQ(b.tail->t[i], a.log->t[249 + i]);
    EXPECT_EQ(b.tail->e[i], a.log->e[249 + i]);
  }
  EXPECT_EQ(a.metrics[Metric::kIAE], b.metrics[Metric::kIAE]);  // keeping the tail changes nothing of the run
}

TEST(ComputeEvidence, TheTailGivesTheNumbersOfTheLog) {
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kKinematic}) {
    Scenario s = ShortScenario(mode, 4.0);
    const ClosedLoop loop(s);
    RunOptions logged;
    logged.record_log = true;
    RunOptions tailed;
    tailed.tail_seconds = 1.0;
    ControllerConfig c = ShortController("smc");
    c.lambda1 = 28;  // the paper's gains: an oscillating tail to examine
    c.k_d = 11.5;
    c.delta = 0.8;
    const RunEvidence from_log = ComputeEvidence(loop.Run(c, logged), 1.0, 0.05);
    const RunEvidence from_tail = ComputeEvidence(loop.Run(c, tailed), 1.0, 0.05);
    ASSERT_TRUE(from_log.available);
    ASSERT_TRUE(from_tail.available);
    EXPECT_EQ(from_tail.tail_start, from_log.tail_start);
    EXPECT_EQ(from_tail.tail_max_error, from_log.tail_max_error);
    EXPECT_EQ(from_tail.tail_rms_error, from_log.tail_rms_error);
    EXPECT_NEAR(from_tail.dominant_hz, from_log.dominant_hz, 1e-9);
    EXPECT_NEAR(from_tail.dominant_amplitude, from_log.dominant_amplitude, 1e-12);
    EXPECT_EQ(from_tail.tracks, from_log.tracks);
  }
}

TEST(ComputeEvidence, SimulateSearchesTheOscillationOnlyOfRunsThatDoNotSettle) {
  const ClosedLoop loop(ShortScenario(PlatformMode::kKinematic, 4.0));
  RunOptions tailed;
  tailed.tail_seconds = 1.0;
  SettleCriterion criterion;
  criterion.tail_window = 1.0;
  const RunResult settled = loop.Run(ShortController("smc"), tailed);  // the check gains settle
  const RunEvidence always = ComputeEvidence(settled, 1.0, 0.05);
  const RunEvidence lazy = ComputeEvidence(settled, criterion);
  ASSERT_TRUE(always.tracks);
  EXPECT_GT(always.dominant_hz, 0.0);  // a small residual oscillation is still there
  EXPECT_EQ(lazy.dominant_hz, 0.0);    // not searched: the run settles
  EXPECT_EQ(lazy.tail_max_error, always.tail_max_error);
  EXPECT_EQ(lazy.tracks, always.tracks);
  // A bound below the tail's error: the run does not settle and the search runs.
  criterion.tracking_bound = always.tail_max_error / 2;
  const RunEvidence unsettled = ComputeEvidence(settled, criterion);
  EXPECT_FALSE(unsettled.tracks);
  EXPECT_EQ(unsettled.dominant_hz, always.dominant_hz);
  EXPECT_EQ(unsettled.dominant_amplitude, always.dominant_amplitude);
  // Above the sample cap it is skipped even then.
  criterion.max_oscillation_samples = 50;  // the tail has 101
  EXPECT_EQ(ComputeEvidence(settled, criterion).dominant_hz, 0.0);
}

TEST(ComputeEvidence, ARunWithNeitherLogNorTailHasNone) {
  const RunResult r = ClosedLoop(ShortScenario(PlatformMode::kKinematic, 1.0)).Run(ShortController("smc"));
  const RunEvidence ev = ComputeEvidence(r, 1.0, 0.05);
  EXPECT_FALSE(ev.available);
  EXPECT_FALSE(ev.tracks);
}

TEST(ComputeEvidence, AboveTheCapTheOscillationIsSkippedNotTheBound) {
  RunResult r;
  r.tail.emplace();
  const std::size_t n = kMaxOscillationSamples + 1;
  for (std::size_t k = 0; k < n; ++k) {
    r.tail->t.push_back(1e-4 * static_cast<double>(k));
    r.tail->e.push_back(TaskVector(0.01 * ((k % 2) ? 1.0 : -1.0), 0.0, 0.0));
  }
  const RunEvidence ev = ComputeEvidence(r, 10.0, 0.05);
  EXPECT_TRUE(ev.available);
  EXPECT_DOUBLE_EQ(ev.tail_max_error, 0.01);
  // A sum of n squares: rounding of up to n eps, relative.
  EXPECT_NEAR(ev.tail_rms_error, 0.01, 0.01 * static_cast<double>(n) * 2.3e-16);
  EXPECT_EQ(ev.dominant_hz, 0.0);
  EXPECT_TRUE(ev.tracks);
}

}  // namespace
}  // namespace cleggtune
