// The time-response figures stay readable when one run oscillates: the
// per-axis error panels are fitted to the runs that settle (the others
// clipped, said in the key), ||e|| and the control norms are on log axes
// (values <= 0 become gaps, not a log of 0), and the control is split by
// unit (u in m/s; omega and the joints in rad/s), never one norm of both.
#include "cleggtune/report/simulation_figures.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/number_format.h"
#include "test_util/expect_contains.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

// A synthetic logged run: e_x = amplitude sin(t), U = (u, w, w, w, w).
RunResult Run(const std::string& name, double amplitude, double u, double w) {
  RunResult r;
  r.controller = name;
  RunLog log;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    log.t.push_back(t);
    TaskVector e = TaskVector::Zero();
    e[0] = amplitude * std::sin(t);
    log.e.push_back(e);
    Input in = Input::Constant(w);
    in[0] = u;
    log.U.push_back(in);
    log.U_D.push_back(0.5 * in);
    log.resets.push_back(0);
  }
  r.log = log;
  return r;
}

const std::string& DataOf(const Figure& f, const std::string& name) {
  for (const auto& [n, text] : f.data)
    if (n == name) return text;
  static const std::string none;
  ADD_FAILURE() << "no data block " << name;
  return none;
}

SimulationResult TwoRuns(bool first_settles) {
  SimulationResult result;
  result.study.scenario = testing_util::ShortScenario(PlatformMode::kKinematic, 10.0);
  result.study.scenario.name = "scale";
  result.runs = {Run("SMC", 1.0, 0.3, 2.0), Run("SMC knee", 0.002, 0.1, 0.5)};
  RunEvidence oscillates, settles;
  oscillates.available = settles.available = true;
  oscillates.tracks = first_settles;
  settles.tracks = true;
  result.evidence = {oscillates, settles};
  return result;
}

TEST(SimulationFigureScale, AnOscillatingRunIsClippedOnTheAxisPanelsAndShownOnTheLogNorm) {
  const std::vector<Figure> figs = SimulationFigures(TwoRuns(false), "");
  const Figure& errors = figs[0];
  // Each axis panel is fitted to the settling run's peak x 1.15 (e_x: 0.002 |sin| at
  // t = 4.7 s, the largest |sin| of the samples; e_y, e_z are 0 there: autoscaled).
  const double peak = 1.15 * 0.002 * std::abs(std::sin(0.1 * 47));
  EXPECT_CONTAINS(errors.body, "set yrange [" + Significant(-peak, 7) + ":" + Significant(peak, 7) + "]");
  EXPECT_CONTAINS(errors.body, "'SMC (does not settle; clipped)'");
  EXPECT_CONTAINS(errors.body, "'SMC knee'");
  EXPECT_EQ(errors.body.find("'SMC knee (does not settle"), std::string::npos);
  // The ||e|| panel: a log axis; sin(0) = 0 at t = 0 is a gap (NaN), not log 0.
  EXPECT_CONTAINS(errors.body, "set logscale y\nset format y '%g'\nset ylabel '||e|| (m, log)'");
  const std::string& norm = DataOf(errors, "c0_enorm.dat");
  EXPECT_EQ(norm.substr(0, norm.find('\n')), "0 NaN");
  EXPECT_CONTAINS(norm, "\n0.1 0.09983342\n");  // |sin(0.1)|, both runs drawn in full
}

TEST(SimulationFigureScale, RunsThatAllSettleOrAllOscillateKeepAutoscaledAxes) {
  SimulationResult all_oscillate = TwoRuns(false);
  all_oscillate.evidence[1].tracks = false;
  for (const SimulationResult& r : {TwoRuns(true), all_oscillate}) {
    const std::vector<Figure> figs = SimulationFigures(r, "");
    EXPECT_EQ(figs[0].body.find("clipped"), std::string::npos);
    EXPECT_EQ(figs[0].body.find("set yrange [-"), std::string::npos);
  }
  SimulationResult none = TwoRuns(false);
  none.evidence.clear();  // no evidence (a result built in code): nothing is clipped
  EXPECT_EQ(SimulationFigures(none, "")[0].body.find("clipped"), std::string::npos);
}

TEST(SimulationFigureScale, TheControlIsSplitByUnitOnLogAxes) {
  const std::vector<Figure> figs = SimulationFigures(TwoRuns(true), "");
  const Figure& norms = figs[1];
  EXPECT_CONTAINS(norms.body, "set logscale y");
  // u in m/s alone; the four angular rates (2 rad/s each) as one norm: 4.
  EXPECT_EQ(DataOf(norms, "c0_U_u.dat").substr(0, 6), "0 0.3\n");
  EXPECT_EQ(DataOf(norms, "c0_U_rad.dat").substr(0, 4), "0 4\n");
  EXPECT_EQ(DataOf(norms, "c0_UD_u.dat").substr(0, 7), "0 0.15\n");
  EXPECT_EQ(DataOf(norms, "c0_UD_rad.dat").substr(0, 4), "0 2\n");
  EXPECT_EQ(DataOf(norms, "c1_U_rad.dat").substr(0, 4), "0 1\n");
}

}  // namespace
}  // namespace cleggtune
