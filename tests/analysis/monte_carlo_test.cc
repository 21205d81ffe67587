// The Monte-Carlo over B: reproducible for a seed whatever the thread count,
// draws within the band, the summary statistics, and the same result on a
// shared task list as alone.
#include "cleggtune/analysis/monte_carlo.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ExpectSameMetrics;
using testing_util::ShortController;
using testing_util::ShortScenario;

TEST(MonteCarlo, ReproducibleForASeedAndIndependentOfThreads) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 3.0);
  MonteCarloOptions o;
  o.runs = 6;
  o.band = 0.2;
  o.seed = 42;
  const auto smc = ShortController("smc"), clegg = ShortController("smc_clegg");
  const MonteCarloResult one = RunMonteCarlo(s, smc, clegg, o, 1);
  const MonteCarloResult three = RunMonteCarlo(s, smc, clegg, o, 3);
  const MonteCarloResult again = RunMonteCarlo(s, smc, clegg, o, 2);
  ASSERT_EQ(one.draws.size(), 6u);
  for (std::size_t i = 0; i < one.draws.size(); ++i) {
    EXPECT_EQ(one.draws[i].B, three.draws[i].B);
    EXPECT_EQ(one.draws[i].B, again.draws[i].B);
    ExpectSameMetrics(one.draws[i].smc.metrics, three.draws[i].smc.metrics);
    ExpectSameMetrics(one.draws[i].smc_clegg.metrics, three.draws[i].smc_clegg.metrics);
    ExpectSameMetrics(one.draws[i].smc_clegg.metrics, again.draws[i].smc_clegg.metrics);
  }
  EXPECT_EQ(one.share_clegg_better_IAE, three.share_clegg_better_IAE);
  EXPECT_EQ(one.smc_IAE.median, three.smc_IAE.median);
  // The draws differ from each other and the plant's B changes the result.
  EXPECT_NE(one.draws[0].B, one.draws[1].B);
  EXPECT_NE(one.draws[0].smc.metrics[Metric::kIAE], one.draws[1].smc.metrics[Metric::kIAE]);
  // Another seed, other draws.
  o.seed = 43;
  EXPECT_NE(RunMonteCarlo(s, smc, clegg, o, 2).draws[0].B, one.draws[0].B);
}

TEST(MonteCarlo, EachDrawIsTheRunOnThePlantWithThatBAndTheSummaryCountsThem) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 2.0);
  MonteCarloOptions o;
  o.runs = 3;
  o.seed = 5;
  const auto smc = ShortController("smc"), clegg = ShortController("smc_clegg");
  const MonteCarloResult mc = RunMonteCarlo(s, smc, clegg, o, 2);
  EXPECT_EQ(mc.platform, "dynamic");
  int better_iae = 0;
  for (const MonteCarloDraw& d : mc.draws) {
    EXPECT_EQ(d.B, DrawB(s.plant.B, o.band, o.seed, d.index));
    Scenario drawn = s;
    drawn.plant.B = d.B;
    ExpectSameMetrics(d.smc_clegg.metrics, ClosedLoop(drawn).Run(clegg).metrics);
    ASSERT_EQ(d.smc.status, RunStatus::kOk);
    ASSERT_EQ(d.smc_clegg.status, RunStatus::kOk);
    better_iae += d.smc_clegg.metrics[Metric::kIAE] < d.smc.metrics[Metric::kIAE];
  }
  EXPECT_EQ(mc.diverged_smc, 0);
  EXPECT_EQ(mc.diverged_clegg, 0);
  EXPECT_EQ(mc.smc_IAE.count, 3);
  EXPECT_DOUBLE_EQ(mc.share_clegg_better_IAE, better_iae / 3.0);
  EXPECT_DOUBLE_EQ(mc.smc_IAE.mean,
                   (mc.draws[0].smc.metrics[Metric::kIAE] + mc.draws[1].smc.metrics[Metric::kIAE] + mc.draws[2].smc.metrics[Metric::kIAE]) / 3);
}

// On `compensated` the inner loop keeps the scenario's B (plant.nominal_B)
// while the plant's B is drawn: each draw is the run on the plant with the
// drawn B and the nominal inner loop, and the draws differ (with the plant's
// own B in the inner loop every draw would give the same run).
TEST(MonteCarlo, OnCompensatedTheInnerLoopKeepsTheNominalBAndTheDrawsDiffer) {
  const Scenario s = ShortScenario(PlatformMode::kCompensated, 2.0);
  MonteCarloOptions o;
  o.runs = 3;
  o.seed = 9;
  o.band = 0.3;
  const auto smc = ShortController("smc"), clegg = ShortController("smc_clegg");
  const MonteCarloResult mc = RunMonteCarlo(s, smc, clegg, o, 2);
  EXPECT_EQ(mc.platform, "compensated");
  for (const MonteCarloDraw& d : mc.draws) {
    Scenario drawn = s;
    drawn.plant.B = d.B;
    drawn.plant.nominal_B = s.plant.B;
    ExpectSameMetrics(d.smc.metrics, ClosedLoop(drawn).Run(smc).metrics);
    Scenario own = s;
    own.plant.B = d.B;  // the inner loop with the drawn B: cancels it exactly
    EXPECT_NE(d.smc.metrics[Metric::kIAE], ClosedLoop(own).Run(smc).metrics[Metric::kIAE]);
  }
  EXPECT_NE(mc.draws[0].smc.metrics[Metric::kIAE], mc.draws[1].smc.metrics[Metric::kIAE]);
  // With the plant's own B the compensated loop does not see B: two plants,
  // one run (to the rounding of the cancellation).
  Scenario a = s, b = s;
  b.plant.B = mc.draws[0].B;
  EXPECT_NEAR(ClosedLoop(a).Run(smc).metrics[Metric::kIAE], ClosedLoop(b).Run(smc).metrics[Metric::kIAE],
              1e-6 * ClosedLoop(a).Run(smc).metrics[Metric::kIAE]);
}

TEST(MonteCarlo, OnASharedTaskListItEqualsTheMonteCarloRunAlone) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 2.0);
  MonteCarloOptions o;
  o.runs = 3;
  const auto smc = ShortController("smc"), clegg = ShortController("smc_clegg");
  TaskList tasks;
  RunResult other;
  tasks.Add("other", [&] { other = ClosedLoop(s).Run(smc); });
  MonteCarloResult shared;
  AddMonteCarlo(s, smc, clegg, o, &shared, &tasks);
  EXPECT_EQ(tasks.Count("monte carlo dynamic"), 6u);
  tasks.Run(2);
  const MonteCarloResult alone = RunMonteCarlo(s, smc, clegg, o, 1);
  ASSERT_EQ(shared.draws.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) ExpectSameMetrics(shared.draws[i].smc.metrics, alone.draws[i].smc.metrics);
  // The summary ran after the runs (a step of the list).
  EXPECT_EQ(shared.smc_IAE.count, 3);
  EXPECT_EQ(shared.smc_IAE.median, alone.smc_IAE.median);
  EXPECT_EQ(shared.share_clegg_better_both, alone.share_clegg_better_both);
}

TEST(MonteCarlo, RejectsInvalidOptions) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 1.0);
  MonteCarloOptions o;
  o.band = 1.0;  // B1, B2 would reach 0
  TaskList tasks;
  MonteCarloResult mc;
  EXPECT_THROW(AddMonteCarlo(s, ShortController("smc"), ShortController("smc_clegg"),
                             o, &mc, &tasks),
               std::invalid_argument);
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("monte_carlo.band"), std::string::npos) << error;
  o.band = 0.2;
  o.runs = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("monte_carlo.runs"), std::string::npos) << error;
}

TEST(MonteCarlo, DrawsStayInTheBandAndDependOnlyOnSeedAndIndex) {
  const Scenario defaults;
  const std::array<double, 6> B = defaults.plant.B;
  std::set<double> seen;
  for (int n = 0; n < 200; ++n) {
    const auto d = DrawB(B, 0.2, 7, n);
    EXPECT_EQ(d, DrawB(B, 0.2, 7, n));
    for (int i = 0; i < 6; ++i) {
      const double ratio = d[static_cast<std::size_t>(i)] / B[static_cast<std::size_t>(i)];
      EXPECT_GE(ratio, 0.8);
      EXPECT_LT(ratio, 1.2);
      seen.insert(ratio);
    }
  }
  EXPECT_EQ(seen.size(), 1200u);
  EXPECT_EQ(DrawB(B, 0.0, 7, 3), B);
}

TEST(Summarise, QuantilesInterpolateBetweenOrderStatistics) {
  const Distribution d = Summarise({4, 1, 3, 2, 5});
  EXPECT_EQ(d.count, 5);
  EXPECT_DOUBLE_EQ(d.mean, 3.0);
  EXPECT_DOUBLE_EQ(d.median, 3.0);
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.max, 5.0);
  EXPECT_DOUBLE_EQ(d.p05, 1.2);
  EXPECT_DOUBLE_EQ(d.p95, 4.8);
  EXPECT_DOUBLE_EQ(d.std, std::sqrt(2.5));
}

}  // namespace
}  // namespace cleggtune
