// The ETA arithmetic of the progress lines: rates over a sliding window,
// time left, and the text, on hand-made clocks.
#include "cleggtune/common/progress.h"

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

TEST(ProgressMeter, ConstantPaceGivesThatRateAndTheRemainderOverIt) {
  ProgressMeter m("runs", 300, /*start_time=*/0.0, /*window=*/10.0);
  for (int t = 1; t <= 20; ++t) m.Update(t, 3.0 * t);
  ASSERT_TRUE(m.Rate().has_value());
  EXPECT_DOUBLE_EQ(*m.Rate(), 3.0);
  ASSERT_TRUE(m.SecondsLeft().has_value());
  EXPECT_DOUBLE_EQ(*m.SecondsLeft(), (300.0 - 60.0) / 3.0);  // 80 s
  EXPECT_EQ(m.Line(), "60/300 runs, 3 runs/s, 1 min 20 s left");
}

TEST(ProgressMeter, TheWindowFollowsAChangeOfPace) {
  // 10 runs/s for 10 s, then 1 run/s: updates once a second.
  ProgressMeter m("runs", 1000, 0.0, 10.0);
  double done = 0;
  for (int t = 1; t <= 20; ++t) {
    done += t <= 10 ? 10 : 1;
    m.Update(t, done);
    if (t == 15) {
      // Anchor: the update at t = 5 (done 50); newest: t = 15 (done 105).
      EXPECT_DOUBLE_EQ(*m.Rate(), (105.0 - 50.0) / 10.0);
    }
  }
  // Anchor at t = 10 (done 100), newest t = 20 (done 110): the new pace only.
  EXPECT_DOUBLE_EQ(*m.Rate(), 1.0);
  EXPECT_DOUBLE_EQ(*m.SecondsLeft(), 890.0);
}

TEST(ProgressMeter, BeforeTheWindowFillsTheSlopeIsFromTheStart) {
  ProgressMeter m("evaluations", 3000, /*start_time=*/100.0, 10.0);
  EXPECT_FALSE(m.Rate().has_value());
  EXPECT_FALSE(m.SecondsLeft().has_value());
  EXPECT_EQ(m.Line(), "0/3000 evaluations");
  m.Update(100.0, 0);  // same instant as the start: still no slope
  EXPECT_FALSE(m.Rate().has_value());
  m.Update(102.0, 90);
  m.Update(104.0, 120);
  EXPECT_DOUBLE_EQ(*m.Rate(), 120.0 / 4.0);
  EXPECT_EQ(m.Line(), "120/3000 evaluations, 30 evaluations/s, 1 min 36 s left");
}

TEST(ProgressMeter, FinishedWorkHasNothingLeftAndStaleUpdatesAreIgnored) {
  ProgressMeter m("figures", 4, 0.0);
  m.Update(2.0, 4);
  m.Update(1.0, 1);  // earlier than the last update: ignored
  EXPECT_DOUBLE_EQ(m.done(), 4.0);
  EXPECT_DOUBLE_EQ(*m.SecondsLeft(), 0.0);
  EXPECT_EQ(m.Line(), "4/4 figures, 2 figures/s, 0.0 s left");
}

TEST(ProgressMeter, ADoneThatGoesDownStartsTheSlopeAfresh) {
  ProgressMeter m("iterations", 100, 0.0);
  m.Update(10.0, 50);
  m.Update(11.0, 2);  // a new pass counting from 2
  EXPECT_FALSE(m.Rate().has_value());
  m.Update(13.0, 8);
  EXPECT_DOUBLE_EQ(*m.Rate(), 3.0);
}

TEST(ProgressMeter, APauseIsLeftOutOfTheRate) {
  ProgressMeter m("runs", 1000, 0.0, 10.0);
  for (int t = 1; t <= 10; ++t) m.Update(t, 10.0 * t);  // 10 runs/s
  m.Pause(10.0);
  // 30 s of other work; then 10 more runs are reported at once, and the
  // pace goes on at 10 runs/s.
  EXPECT_DOUBLE_EQ(*m.Rate(), 10.0);  // kept while paused
  m.Update(41.0, 110);
  EXPECT_DOUBLE_EQ(*m.Rate(), 10.0);  // not (110 - 0) / 41, nor a jump of 10 in no time
  m.Update(42.0, 120);
  EXPECT_DOUBLE_EQ(*m.Rate(), 10.0);
  EXPECT_DOUBLE_EQ(*m.SecondsLeft(), 88.0);
  m.Update(40.0, 130);  // before the last update: ignored
  EXPECT_DOUBLE_EQ(m.done(), 120.0);
}

TEST(ProgressMeter, NoProgressWithinTheWindowGivesNoRate) {
  ProgressMeter m("iterations", 100, 0.0, 10.0);
  m.Update(0.5, 0);  // the first report of a solver: iteration 0
  EXPECT_FALSE(m.Rate().has_value());
  EXPECT_EQ(m.Line(), "0/100 iterations");
  m.Update(1.0, 5);
  EXPECT_DOUBLE_EQ(*m.Rate(), 5.0);
  m.Update(30.0, 5);  // stalled for longer than the window
  EXPECT_FALSE(m.Rate().has_value());
  EXPECT_FALSE(m.SecondsLeft().has_value());
}

TEST(ProgressMeter, FractionalUnitsWithDecimals) {
  ProgressMeter m("MiB", 120.0, 0.0, 10.0, /*decimals=*/1);
  m.Update(0.5, 20.3);
  EXPECT_EQ(m.Count(), "20.3/120.0 MiB");
  EXPECT_EQ(m.CountAndRate(), "20.3/120.0 MiB, 41 MiB/s");
  EXPECT_DOUBLE_EQ(*m.SecondsLeft(), (120.0 - 20.3) / (20.3 / 0.5));
}

TEST(TimeLeftText, SumsTheMetersAndSaysWhenAPartIsUnknown) {
  ProgressMeter runs("runs", 200, 0.0), lins("linearisations", 1000, 0.0);
  lins.Pause(0.0);         // its phase comes later
  runs.Update(10.0, 100);  // 10 runs/s: 10 s left
  EXPECT_EQ(TimeLeftText({&runs, &lins}), "at least 10 s left");
  runs.Pause(10.0);
  lins.Update(15.0, 100);  // the first report of the phase: no time known yet
  EXPECT_FALSE(lins.Rate().has_value());
  lins.Update(19.0, 500);  // 100 linearisations/s: 5 s left
  EXPECT_DOUBLE_EQ(*lins.Rate(), 100.0);
  EXPECT_EQ(TimeLeftText({&runs, &lins}), "15 s left");
  ProgressMeter idle("runs", 10, 0.0);
  EXPECT_EQ(TimeLeftText({&idle}), "");
}

TEST(FormatDuration, SecondsMinutesHours) {
  EXPECT_EQ(FormatDuration(0.44), "0.4 s");
  EXPECT_EQ(FormatDuration(-3.0), "0.0 s");
  EXPECT_EQ(FormatDuration(6.2), "6.2 s");
  EXPECT_EQ(FormatDuration(9.94), "9.9 s");
  EXPECT_EQ(FormatDuration(9.96), "10 s");
  EXPECT_EQ(FormatDuration(59.4), "59 s");
  EXPECT_EQ(FormatDuration(59.6), "1 min 00 s");
  EXPECT_EQ(FormatDuration(125.0), "2 min 05 s");
  EXPECT_EQ(FormatDuration(3599.4), "59 min 59 s");
  EXPECT_EQ(FormatDuration(3599.6), "1 h 00 min");
  EXPECT_EQ(FormatDuration(3725.0), "1 h 02 min");
}

TEST(FormatRate, TwoSignificantDigitsBelowTenWholeNumbersAbove) {
  EXPECT_EQ(FormatRate(45.2, "runs"), "45 runs/s");
  EXPECT_EQ(FormatRate(2.54, "runs"), "2.5 runs/s");
  EXPECT_EQ(FormatRate(0.0312, "runs"), "0.031 runs/s");
  EXPECT_EQ(FormatRate(9.6, "runs"), "10 runs/s");
}

}  // namespace
}  // namespace cleggtune
