// The thinning of long logs for figures, and the figures' contents.
#include "cleggtune/report/simulation_figures.h"

#include <cmath>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

TEST(EnvelopeIndices, KeepsTheExtremesOfEachStretchInTimeOrder) {
  // Two stretches of five: [0, 5, 1, 2, 3] and [9, 0, -4, 2, 1].
  const std::vector<double> v = {0, 5, 1, 2, 3, 9, 0, -4, 2, 1};
  EXPECT_EQ(EnvelopeIndices(v, 2), (std::vector<std::size_t>{0, 1, 5, 7, 9}));
  // Short series are kept whole.
  EXPECT_EQ(EnvelopeIndices(v, 5).size(), v.size());
  EXPECT_TRUE(EnvelopeIndices({}, 3).empty());
}

TEST(EnvelopeIndices, ALongSeriesIsBoundedAndKeepsItsPeak) {
  // 100 000 samples of a slow sine with one spike: at most 2 x 2000 + 2
  // points, and the spike (one sample) is among them.
  std::vector<double> v(100000);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::sin(1e-4 * static_cast<double>(k));
  v[54321] = 7.0;
  const std::vector<std::size_t> keep = EnvelopeIndices(v, kFigureBuckets);
  EXPECT_LE(keep.size(), 2 * kFigureBuckets + 2);
  EXPECT_GE(keep.size(), kFigureBuckets);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), v.size() - 1);
  for (std::size_t i = 1; i < keep.size(); ++i) ASSERT_LT(keep[i - 1], keep[i]);
  EXPECT_NE(std::find(keep.begin(), keep.end(), 54321u), keep.end());
  double lo = 1e9, hi = -1e9;
  for (std::size_t k : keep) {
    lo = std::min(lo, v[k]);
    hi = std::max(hi, v[k]);
  }
  EXPECT_EQ(hi, 7.0);
  EXPECT_EQ(lo, *std::min_element(v.begin(), v.end()));
}

TEST(SimulationFigures, OneCurvePerLoggedRunWithUnitsOnEveryAxis) {
  SimulationResult result;
  result.study.scenario = testing_util::ShortScenario(PlatformMode::kKinematic, 1.0);
  result.study.scenario.name = "fig";
  const ClosedLoop loop(result.study.scenario);
  RunOptions logged;
  logged.record_log = true;
  result.runs.push_back(loop.Run(testing_util::ShortController("smc"), logged));
  result.runs.push_back(loop.Run(testing_util::ShortController("smc_clegg"), logged));
  result.runs.push_back(loop.Run(testing_util::ShortController("smc")));  // no log: left out
  const std::vector<Figure> figs = SimulationFigures(result, "/tmp/x");
  ASSERT_EQ(figs.size(), SimulationFigureNames().size());
  for (std::size_t i = 0; i < figs.size(); ++i) {
    EXPECT_EQ(figs[i].stem, "/tmp/x/" + SimulationFigureNames()[i]);
    EXPECT_NE(figs[i].body.find("set xlabel 't (s)'"), std::string::npos) << figs[i].stem;
    EXPECT_NE(figs[i].body.find("'SMC+Clegg'"), std::string::npos) << figs[i].stem;
    EXPECT_NE(figs[i].body.find("'disturbance'"), std::string::npos) << figs[i].stem;
  }
  // errors: (3 axes + ||e||) x 2 logged runs; norms: 4 by unit x 2; resets: 1 x 2.
  EXPECT_EQ(figs[0].data.size(), 8u);
  EXPECT_EQ(figs[1].data.size(), 8u);
  EXPECT_EQ(figs[2].data.size(), 2u);
  for (const char* label : {"e_x (m)", "e_y (m)", "e_z (m)", "||e|| (m, log)"})
    EXPECT_NE(figs[0].body.find(label), std::string::npos) << label;
  for (const char* label : {"|u| (m/s)", "||(omega, dth1..3)|| (rad/s)", "|u_D| (m/s)", "||(omega_D, dth1..3_D)|| (rad/s)"})
    EXPECT_NE(figs[1].body.find(label), std::string::npos) << label;
  EXPECT_EQ(figs[1].body.find("m/s, rad/s"), std::string::npos) << "no axis mixes the units";
  // The last row of SMC+Clegg's reset file is its total count of resets.
  const std::string& resets = figs[2].data[1].second;
  const std::size_t last = resets.rfind('\n', resets.size() - 2);
  const double total = std::stod(resets.substr(resets.find(' ', last + 1) + 1));
  EXPECT_EQ(total, static_cast<double>(result.runs[1].metrics.resets()));
  EXPECT_GT(total, 0.0);
  // 100 samples: every one is drawn.
  std::size_t rows = 0;
  for (char ch : figs[0].data[0].second) rows += ch == '\n';
  EXPECT_EQ(rows, 100u);
  // Nothing logged: no figures.
  SimulationResult none;
  none.study = result.study;
  none.runs.push_back(result.runs[2]);
  EXPECT_TRUE(SimulationFigures(none, "").empty());
}

TEST(SimulationFigures, AFortySecondRunAtOneMillisecondIsDrawnFromAtMostTwoThousandPointsPerCurve) {
  // A synthetic log of 40 s at Ts = 1 ms (40 001 samples): e_x a 7 Hz
  // oscillation with one spike of 0.5 m at t = 23.457 s; what goes to gnuplot
  // is bounded and still holds the spike, the true maximum.
  SimulationResult result;
  result.study.scenario = testing_util::ShortScenario(PlatformMode::kKinematic, 40.0);
  RunResult r;
  r.controller = "SMC";
  RunLog log;
  const std::size_t n = 40001, spike = 23457;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    log.t.push_back(t);
    TaskVector e = TaskVector::Zero();
    e[0] = k == spike ? 0.5 : 0.05 * std::sin(2 * M_PI * 7 * t);
    log.e.push_back(e);
    log.U.push_back(Input::Constant(std::cos(t)));
    log.U_D.push_back(Input::Zero());
    log.resets.push_back(k % 100 == 0 ? 1 : 0);
  }
  r.log = log;
  result.runs.push_back(r);
  const std::vector<Figure> figs = SimulationFigures(result, "");
  ASSERT_EQ(figs.size(), SimulationFigureNames().size());
  for (const Figure& f : figs)
    for (const auto& [name, text] : f.data) {
      std::size_t rows = 0;
      for (char ch : text) rows += ch == '\n';
      EXPECT_LE(rows, 2 * kFigureBuckets + 2) << name;
      EXPECT_LE(rows, 2002u) << name;
    }
  // e_x's file: "t value" rows; its largest value is the spike, at its time.
  const std::string& ex = figs[0].data[0].second;
  double best = -1, at = -1;
  std::istringstream in(ex);
  for (double t, v; in >> t >> v;)
    if (v > best) best = v, at = t;
  EXPECT_EQ(best, 0.5);
  EXPECT_DOUBLE_EQ(at, 23.457);
}

}  // namespace
}  // namespace cleggtune
