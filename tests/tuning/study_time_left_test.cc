// The time left of a tuning study (tuning/study_time_left.h) on synthetic
// progress with known answers: a fake clock (the times are computed from a
// cost model), never wall time.
#include "cleggtune/tuning/study_time_left.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace cleggtune::tuning {
namespace {

struct Line {
  double t;
  int index;
  StudyStep step;
  long queries;
  std::size_t front;
  double model = 0.0;  // the search's model seconds so far
};

// A study whose searches cost T(q) = a q + m (q - every) (the comparison
// search a kNominalRunsPerRobust / S q + the same model time): the first
// round, `every` evaluations, is the design (no model time), each later
// evaluation costs its run and m of model time. The sampling costs a per
// point of the nominal front, which has kNominalFrontShare of the robust
// front's `front` points. Reported as `tune` reports it: a line at each
// step's start, one every `every` evaluations, each front growing in
// proportion to the evaluations. Returns the lines; *end is when the study
// ends.
std::vector<Line> Synthetic(const StudyShape& s, double a, double m, std::size_t front, long every, double* end) {
  std::vector<Line> lines;
  double t = 0.0;
  const auto nominal = static_cast<std::size_t>(std::round(kNominalFrontShare * static_cast<double>(front)));
  const auto search = [&](int i, StudyStep step, double cost, std::size_t size) {
    const double t0 = t;
    lines.push_back({t0, i, step, 0, 0});
    for (long q = every; q <= s.evaluations; q += every) {
      const double model = m * static_cast<double>(q - every);
      t = t0 + cost * static_cast<double>(q) + model;
      lines.push_back(
          {t, i, step, q, size * static_cast<std::size_t>(q) / static_cast<std::size_t>(s.evaluations), model});
    }
  };
  for (int i = 0; i < s.controllers; ++i) {
    search(i, StudyStep::kSearch, a, front);
    if (s.comparison) {
      search(i, StudyStep::kComparison, a * kNominalRunsPerRobust / s.samples, nominal);
      lines.push_back({t, i, StudyStep::kSampling, 0, nominal});
      t += a * static_cast<double>(nominal);
    }
  }
  *end = t;
  return lines;
}

TEST(StudyTimeLeft, UnknownUntilTheFirstSearchHasAMeasuredCost) {
  StudyShape s;
  s.controllers = 2;
  s.evaluations = 100;
  StudyTimeLeft left(s, 0.0);
  EXPECT_FALSE(left.SecondsLeft().has_value());
  left.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  EXPECT_FALSE(left.SecondsLeft().has_value());
  left.Update(2.0, 0, StudyStep::kSearch, 20, 3);
  ASSERT_TRUE(left.SecondsLeft().has_value());
  // Classic-like history (no model time): 0.1 s an evaluation, 80 + 100 left.
  EXPECT_NEAR(*left.SecondsLeft(), 18.0, 1e-9);
}

TEST(StudyTimeLeft, ARobustSurrogateStudyIsPredictedExactlyFromItsSecondRound) {
  // Two controllers, 100 evaluations, 16 plant samples, the comparison:
  // search 0.1 * 100 + 0.01 * 90 = 10.9 s, comparison 0.75 + 0.9 = 1.65 s,
  // sampling 20 points (of a robust front of 30) x 0.1 s: 14.55 s a
  // controller, 29.1 s in all.
  StudyShape s;
  s.controllers = 2;
  s.evaluations = 100;
  s.samples = 16;
  s.comparison = true;
  double end = 0.0;
  const std::vector<Line> lines = Synthetic(s, 0.1, 0.01, 30, 10, &end);
  ASSERT_NEAR(end, 29.1, 1e-9);
  StudyTimeLeft left(s, 0.0);
  int checked = 0;
  for (const Line& l : lines) {
    left.Update(l.t, l.index, l.step, l.queries, l.front, l.model);
    // Once the model's rate is measured (the second round, after the
    // design) every estimate is the truth.
    if (l.index == 0 && l.step == StudyStep::kSearch && l.queries < 20) continue;
    ASSERT_TRUE(left.SecondsLeft().has_value()) << "t " << l.t;
    EXPECT_NEAR(*left.SecondsLeft(), end - l.t, 1e-6) << "t " << l.t << " controller " << l.index << " step "
                                                      << static_cast<int>(l.step) << " q " << l.queries;
    ++checked;
  }
  EXPECT_GT(checked, 40);
  // After the design alone: its rate, no model time yet, so short by the
  // model's 0.9 s per search (3.6 s in all).
  StudyTimeLeft early(s, 0.0);
  for (std::size_t k = 0; k < 2; ++k) early.Update(lines[k].t, 0, StudyStep::kSearch, lines[k].queries, lines[k].front);
  ASSERT_EQ(lines[1].queries, 10);
  EXPECT_NEAR(*early.SecondsLeft(), end - lines[1].t - 3.6, 1e-9);
}

TEST(StudyTimeLeft, TheModelTimeIsMeasuredNotInferredFromTheWallTime) {
  // The evaluations' cost falls from 0.1 to 0.05 s while the model time
  // grows (0.02 s per evaluation after the design): the wall time's rate
  // (0.07 s an evaluation after the design) says nothing of which part
  // will go on; the measured model time does. At q = 40 of 100 (a nominal
  // study, one controller): evaluations 10 x 0.1 + 30 x 0.05, model
  // 30 x 0.02; left 60 x (0.05 + 0.02) = 4.2 s.
  StudyShape s;
  s.controllers = 1;
  s.evaluations = 100;
  StudyTimeLeft left(s, 0.0);
  left.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  left.Update(1.0, 0, StudyStep::kSearch, 10, 1);
  left.Update(1.0 + 10 * 0.05 + 0.2, 0, StudyStep::kSearch, 20, 2, 0.2);
  left.Update(1.0 + 30 * 0.05 + 0.6, 0, StudyStep::kSearch, 40, 4, 0.6);
  ASSERT_TRUE(left.SecondsLeft().has_value());
  EXPECT_NEAR(*left.SecondsLeft(), 60 * (0.05 + 0.02), 1e-9);
}

TEST(StudyTimeLeft, AModelTimeRampIsExtrapolatedAtItsRecentRate) {
  // The model's cost per evaluation grows while its training set does and
  // then stays (0.01 s per evaluation beyond q = 100): from q = 200 on, the
  // rate since half the queries is the one that goes on, and the estimate
  // is exact; a power law fitted to the ramp would say far more.
  StudyShape s;
  s.controllers = 1;
  s.evaluations = 1000;
  const auto model = [](double q) { return q <= 100 ? 0.01 * q * q / 200 : 0.5 + 0.01 * (q - 100); };
  StudyTimeLeft left(s, 0.0);
  left.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  for (long q = 50; q <= 400; q += 50) {
    const double t = 0.02 * static_cast<double>(q) + model(static_cast<double>(q));
    left.Update(t, 0, StudyStep::kSearch, q, 1, model(static_cast<double>(q)));
    ASSERT_TRUE(left.SecondsLeft().has_value());
    const double truth = 0.02 * 1000 + model(1000) - t;
    if (q >= 200) {
      EXPECT_NEAR(*left.SecondsLeft(), truth, 1e-9) << q;
    }
  }
}

TEST(StudyTimeLeft, AClassicNominalStudyOfThreeControllers) {
  StudyShape s;
  s.controllers = 3;
  s.evaluations = 200;
  double end = 0.0;
  const std::vector<Line> lines = Synthetic(s, 0.05, 0.0, 12, 25, &end);
  ASSERT_NEAR(end, 30.0, 1e-9);
  StudyTimeLeft left(s, 0.0);
  for (const Line& l : lines) {
    left.Update(l.t, l.index, l.step, l.queries, l.front);
    if (l.index == 0 && l.queries == 0) continue;
    ASSERT_TRUE(left.SecondsLeft().has_value());
    EXPECT_NEAR(*left.SecondsLeft(), end - l.t, 1e-9) << l.t;
  }
}

TEST(StudyTimeLeft, BudgetSecondsCapsEachControllersWholeWork) {
  // budget.seconds 8: the robust search may use 6 s (kRobustSearchShare),
  // the comparison and the sampling what is left of the 8.
  StudyShape s;
  s.controllers = 2;
  s.evaluations = 100;
  s.seconds = 8.0;
  s.samples = 2;  // a nominal run costs 0.6 of a robust evaluation
  s.comparison = true;
  StudyTimeLeft left(s, 0.0);
  left.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  left.Update(0.1 * 10 + 1e-4 * 100, 0, StudyStep::kSearch, 10, 1);
  left.Update(0.1 * 20 + 1e-4 * 400, 0, StudyStep::kSearch, 20, 2);
  const double t = 0.1 * 30 + 1e-4 * 900;  // 3.09 s
  left.Update(t, 0, StudyStep::kSearch, 30, 3);
  ASSERT_TRUE(left.SecondsLeft().has_value());
  // At 0.104 s an evaluation (no model time reported: the searches' growth
  // shows as their rate), this controller: min(search 7.28, 6 - t) +
  // comparison 6.24 + sampling 7 x 0.104 = 9.9, capped at 8 - t = 4.91; the
  // next: min(6 + 6.24 + 0.73, 8) = 8.
  EXPECT_NEAR(*left.SecondsLeft(), (8.0 - t) + 8.0, 1e-9);
  // Without the comparison the search may use all of the 8 s.
  s.comparison = false;
  StudyTimeLeft nominal(s, 0.0);
  nominal.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  nominal.Update(0.1 * 10 + 1e-4 * 100, 0, StudyStep::kSearch, 10, 1);
  nominal.Update(0.1 * 20 + 1e-4 * 400, 0, StudyStep::kSearch, 20, 2);
  nominal.Update(t, 0, StudyStep::kSearch, 30, 3);
  EXPECT_NEAR(*nominal.SecondsLeft(), (8.0 - t) + 8.0, 1e-9);
}

TEST(StudyTimeLeft, TheLaterControllersCostWhatTheMeasuredOnesDid) {
  // The first controller's steps took 5, 1 and 0.5 s (measured, whatever
  // the model said); the second is at its start: 6.5 s left.
  StudyShape s;
  s.controllers = 2;
  s.evaluations = 100;
  s.samples = 16;
  s.comparison = true;
  StudyTimeLeft left(s, 0.0);
  left.Update(0.0, 0, StudyStep::kSearch, 0, 10);
  left.Update(2.0, 0, StudyStep::kSearch, 50, 10);
  left.Update(5.0, 0, StudyStep::kComparison, 0, 10);
  left.Update(5.5, 0, StudyStep::kComparison, 50, 10);
  left.Update(6.0, 0, StudyStep::kSampling, 0, 10);
  left.Update(6.5, 1, StudyStep::kSearch, 0, 10);
  ASSERT_TRUE(left.SecondsLeft().has_value());
  EXPECT_NEAR(*left.SecondsLeft(), 6.5, 1e-9);
  // 20 evaluations in 1 s, where the first one took 0.8 s (its profile:
  // 50 in 2 s, done after 5): (5 - 0.8) x 1 / 0.8 = 5.25 s of search left,
  // then the comparison and the sampling as measured.
  left.Update(7.5, 1, StudyStep::kSearch, 20, 10);
  EXPECT_NEAR(*left.SecondsLeft(), 5.25 + 1.0 + 0.5, 1e-9);
}

TEST(StudyTimeLeft, TheNominalFrontFollowsThePreviousControllersShare) {
  // The first controller's robust front had 30 points and its nominal one
  // 15, sampled in 1.5 s (0.1 s a point). The second one's robust front is
  // heading for 20 points (10 at half its evaluations): its nominal front
  // is taken as 10, its sampling 1 s. Its search has 1 s left (at its
  // pace), its comparison takes what the first one's did (0.5 s).
  StudyShape s;
  s.controllers = 2;
  s.evaluations = 100;
  s.samples = 16;
  s.comparison = true;
  StudyTimeLeft left(s, 0.0);
  left.Update(0.0, 0, StudyStep::kSearch, 0, 0);
  left.Update(1.0, 0, StudyStep::kSearch, 50, 15);
  left.Update(2.0, 0, StudyStep::kSearch, 100, 30);
  left.Update(2.0, 0, StudyStep::kComparison, 0, 0);
  left.Update(2.5, 0, StudyStep::kComparison, 100, 15);
  left.Update(2.5, 0, StudyStep::kSampling, 0, 15);
  left.Update(4.0, 1, StudyStep::kSearch, 0, 0);
  left.Update(5.0, 1, StudyStep::kSearch, 50, 10);
  ASSERT_TRUE(left.SecondsLeft().has_value());
  EXPECT_NEAR(*left.SecondsLeft(), 1.0 + 0.5 + 1.0, 1e-9);
}

}  // namespace
}  // namespace cleggtune::tuning
