// The sweeps: each point is the run of the scenario with that parameter,
// K_Cl = 0 is SMC, the limits of a saturation level apply exactly, and the
// result does not depend on the thread count or on sharing a task list.
#include "cleggtune/analysis/sweeps.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"
#include "test_util/short_scenario.h"

namespace cleggtune {
namespace {

using testing_util::ExpectSameMetrics;
using testing_util::ShortController;
using testing_util::ShortScenario;

TEST(KclSweep, KclZeroPointEqualsTheSmcRun) {
  for (PlatformMode mode : {PlatformMode::kDynamic, PlatformMode::kCompensated}) {
    const Scenario s = ShortScenario(mode);
    const Sweep sweep = RunKclSweep(s, ShortController("smc_clegg"), {0.0, 0.5, 1.0}, 2);
    EXPECT_EQ(sweep.name, "k_cl");
    EXPECT_EQ(sweep.parameter, "K_Cl");
    ASSERT_EQ(sweep.points.size(), 3u);
    const RunResult smc = ClosedLoop(s).Run(ShortController("smc"));
    ASSERT_EQ(sweep.points[0].run.status, RunStatus::kOk);
    EXPECT_EQ(sweep.points[0].value, 0.0);
    EXPECT_EQ(sweep.points[0].run.platform, ToString(mode));
    // K_Cl = 0 weights the reset integral by exactly zero.
    ExpectSameMetrics(sweep.points[0].run.metrics, smc.metrics);
    // ... and K_Cl = 0.5 is a different law.
    EXPECT_NE(sweep.points[1].run.metrics[Metric::kIAE], smc.metrics[Metric::kIAE]);
    // Point 1 is the controller at K_Cl = 0.5, the study's own.
    ExpectSameMetrics(sweep.points[1].run.metrics,
                      ClosedLoop(s).Run(ShortController("smc_clegg")).metrics);
  }
}

TEST(KclSweep, IndependentOfTheThreadCount) {
  const Scenario s = ShortScenario(PlatformMode::kDynamic, 2.0);
  const std::vector<double> values = {0.0, 0.25, 0.5, 0.75, 1.0};
  const Sweep one = RunKclSweep(s, ShortController("smc_clegg"), values, 1);
  const Sweep three = RunKclSweep(s, ShortController("smc_clegg"), values, 3);
  ASSERT_EQ(one.points.size(), values.size());
  for (std::size_t v = 0; v < values.size(); ++v) {
    EXPECT_EQ(one.points[v].value, values[v]);
    ExpectSameMetrics(one.points[v].run.metrics, three.points[v].run.metrics);
    EXPECT_EQ(one.points[v].run.metrics.resets(), three.points[v].run.metrics.resets());
  }
}

TEST(SampleTimeSweep, EachPointIsTheRunAtThatSampleTime) {
  const Scenario s = ShortScenario(PlatformMode::kKinematic, 2.0);
  const ControllerConfig c = ShortController("smc_clegg");
  const Sweep sweep = RunSampleTimeSweep(s, c, {0.005, 0.01, 0.02}, 2);
  EXPECT_EQ(sweep.name, "sample_time");
  EXPECT_EQ(sweep.parameter, "Ts (s)");
  ASSERT_EQ(sweep.points.size(), 3u);
  // Ts = 0.01 is the scenario's own.
  ExpectSameMetrics(sweep.points[1].run.metrics, ClosedLoop(s).Run(c).metrics);
  Scenario fine = s;
  fine.simulation.sample_time = 0.005;
  const RunResult direct = ClosedLoop(fine).Run(c);
  ExpectSameMetrics(sweep.points[0].run.metrics, direct.metrics);
  EXPECT_EQ(sweep.points[0].run.metrics.resets(), direct.metrics.resets());
  // Another Ts is another discretisation.
  EXPECT_NE(sweep.points[0].run.metrics[Metric::kIAE], sweep.points[2].run.metrics[Metric::kIAE]);
  for (const SweepPoint& p : sweep.points) EXPECT_EQ(p.run.status, RunStatus::kOk) << p.value;
}

TEST(NoiseSweep, ZeroNoiseIsTheNoiselessRunAndNoiseChangesTheLoop) {
  Scenario s = ShortScenario(PlatformMode::kDynamic, 2.0);
  s.noise.position_std = 5e-3;  // replaced by each level
  const ControllerConfig c = ShortController("smc");
  const Sweep sweep = RunNoiseSweep(s, c, {0.0, 1e-3}, 2);
  EXPECT_EQ(sweep.name, "noise");
  EXPECT_EQ(sweep.parameter, "position noise std (m)");
  Scenario quiet = s;
  quiet.noise.position_std = 0.0;
  ExpectSameMetrics(sweep.points[0].run.metrics, ClosedLoop(quiet).Run(c).metrics);
  EXPECT_NE(sweep.points[1].run.metrics[Metric::kTVu], sweep.points[0].run.metrics[Metric::kTVu]);
  Scenario noisy = s;
  noisy.noise.position_std = 1e-3;
  ExpectSameMetrics(sweep.points[1].run.metrics, ClosedLoop(noisy).Run(c).metrics);
}

TEST(SaturationSweep, LevelZeroRemovesTheLimitsAndALimitThatNeverBindsChangesNothing) {
  Scenario s = ShortScenario(PlatformMode::kKinematic, 2.0);
  s.limits = Input::Constant(0.05);  // the scenario's own limits: replaced by each level
  const ControllerConfig c = ShortController("smc");
  Scenario free = s;
  free.limits.reset();
  const RunResult unsaturated = ClosedLoop(free).Run(c);
  // |U| of this loop stays far below 1e3 on every input.
  const Sweep sweep = RunSaturationSweep(s, c, {0.0, 1e3, 0.1}, {1, 1, 1, 1, 1}, 2);
  EXPECT_EQ(sweep.name, "saturation");
  EXPECT_EQ(sweep.parameter, "saturation level");
  ExpectSameMetrics(sweep.points[0].run.metrics, unsaturated.metrics);
  ExpectSameMetrics(sweep.points[1].run.metrics, unsaturated.metrics);
  // Level 0.1 with base [1, 2, 1, 1, 1]: |u| <= 0.1, |omega| <= 0.2, ...
  const Sweep tight = RunSaturationSweep(s, c, {0.1}, {1, 2, 1, 1, 1}, 1);
  Scenario limited = s;
  limited.limits = (Input() << 0.1, 0.2, 0.1, 0.1, 0.1).finished();
  ExpectSameMetrics(tight.points[0].run.metrics, ClosedLoop(limited).Run(c).metrics);
  EXPECT_NE(tight.points[0].run.metrics[Metric::kIAE], unsaturated.metrics[Metric::kIAE]);
}

TEST(Sweeps, OnASharedTaskListTheyEqualTheSweepsRunAlone) {
  const Scenario s = ShortScenario(PlatformMode::kCompensated, 2.0);
  const ControllerConfig smc = ShortController("smc");
  const ControllerConfig clegg = ShortController("smc_clegg");
  TaskList tasks;
  Sweep k_cl, ts, noise;
  AddKclSweep(s, clegg, {0.0, 1.0}, &k_cl, &tasks);
  AddSampleTimeSweep(s, smc, {0.01, 0.02}, &ts, &tasks);
  AddNoiseSweep(s, clegg, {1e-3}, &noise, &tasks);
  EXPECT_EQ(tasks.size(), 5u);
  EXPECT_EQ(tasks.Count("K_Cl sweep"), 2u);
  EXPECT_EQ(tasks.Count("sample_time sweep"), 2u);
  EXPECT_EQ(tasks.Count("noise sweep"), 1u);
  tasks.Run(2);
  const Sweep k_alone = RunKclSweep(s, clegg, {0.0, 1.0}, 1);
  const Sweep ts_alone = RunSampleTimeSweep(s, smc, {0.01, 0.02}, 1);
  const Sweep noise_alone = RunNoiseSweep(s, clegg, {1e-3}, 1);
  for (std::size_t v = 0; v < 2; ++v) {
    ExpectSameMetrics(k_cl.points[v].run.metrics, k_alone.points[v].run.metrics);
    ExpectSameMetrics(ts.points[v].run.metrics, ts_alone.points[v].run.metrics);
  }
  ExpectSameMetrics(noise.points[0].run.metrics, noise_alone.points[0].run.metrics);
}

}  // namespace
}  // namespace cleggtune
