// A tune evaluation sees plant.input_delay: the nominal problem's metrics are
// the delayed loop's, and a robust problem's batch carries the delay to every
// member (and one delay per member when given).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/robust.h"

namespace cleggtune {
namespace {

Scenario DelayedScenario(double delay) {
  Scenario sc;
  sc.simulation.duration = 3.0;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  sc.plant.input_delay = delay;
  return sc;
}

ControllerConfig CheckGains() {
  ControllerConfig c;
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  return c;
}

tuning::SearchSpace Lambda1Space() {
  tuning::SearchSpace space;
  space.gains = {tuning::GainRange{"lambda1", 1, 40, tuning::GainScale::kLog}};
  return space;
}

TEST(TuneEvaluation, NominalProblemRunsTheDelayedLoop) {
  const ControllerConfig c = CheckGains();
  const ClosedLoop delayed(DelayedScenario(0.015)), undelayed(DelayedScenario(0.0));
  const tuning::ClosedLoopProblem p(delayed, c, Lambda1Space()), q(undelayed, c, Lambda1Space());
  const tuning::Evaluation e = p.Evaluate(p.ScaledOf(c));
  const tuning::Evaluation f = q.Evaluate(q.ScaledOf(c));
  const RunResult r = delayed.Run(c);
  const int iae = static_cast<int>(Metric::kIAE);
  EXPECT_EQ(e.metrics[static_cast<std::size_t>(iae)], r.metrics[Metric::kIAE]);
  EXPECT_GT(e.metrics[static_cast<std::size_t>(iae)], 1.1 * f.metrics[static_cast<std::size_t>(iae)]);
}

TEST(TuneEvaluation, RobustProblemMembersSeeTheDelay) {
  const Scenario sc = DelayedScenario(0.015);
  const ControllerConfig c = CheckGains();
  const ClosedLoop loop(sc);
  PlatformB B2 = sc.plant.B;
  B2[0] *= 1.2;
  const BatchedClosedLoop batch(sc, {sc.plant.B, B2});
  const tuning::RobustClosedLoopProblem p(loop, batch, tuning::RobustStatistic::kMax, 0.25, c, Lambda1Space());
  const tuning::Evaluation e = p.Evaluate(p.ScaledOf(c));
  // The max over members of IAE: each member is its delayed standalone run.
  double worst = 0;
  for (int m = 0; m < batch.size(); ++m) {
    EXPECT_EQ(batch.MemberScenario(m).plant.input_delay, 0.015);
    worst = std::max(worst, ClosedLoop(batch.MemberScenario(m)).Run(c).metrics[Metric::kIAE]);
  }
  EXPECT_NEAR(e.metrics[static_cast<std::size_t>(Metric::kIAE)], worst, 1e-5 * worst);
}

}  // namespace
}  // namespace cleggtune
