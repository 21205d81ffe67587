// With `erk` every member of a lockstep batch steps on its own
// (sim/plant_integrator.h), so a member's RunResult is a function of its
// own plant, latency, noise seed and controller: bit for bit the same alone
// (ClosedLoop::Run) and in batches of any size with any batch-mates, log
// included. What lets a search batch its candidates without a point's value
// depending on the batch it fell in.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/batched_closed_loop.h"
#include "sim/check_gains.h"

namespace cleggtune {
namespace {

using testing_util::CheckGains;

Scenario ErkScenario() {
  Scenario sc;
  sc.simulation.integrator = {IntegratorMethod::kErk, 1e-8, 1e-10, 100000};
  return sc;
}

PlatformB Scaled(const PlatformB& B, double b1, double b4, double b6) {
  PlatformB out = B;
  out[0] *= b1;
  out[3] *= b4;
  out[5] *= b6;
  return out;
}

template <typename Row>
void ExpectRowsEqual(const std::vector<Row>& a, const std::vector<Row>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_TRUE(a[k] == b[k]) << what << " differs at row " << k;
  }
}

void ExpectSameRun(const RunResult& a, const RunResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.stop_time, b.stop_time);
  EXPECT_EQ(a.damped_samples, b.damped_samples);
  EXPECT_EQ(a.metrics.samples, b.metrics.samples);
  for (std::size_t i = 0; i < kMetricCount; ++i) EXPECT_EQ(a.metrics.values[i], b.metrics.values[i]) << "metric " << i;
  EXPECT_EQ(a.integrator.steps, b.integrator.steps);
  EXPECT_EQ(a.integrator.rhs_evals, b.integrator.rhs_evals);
  EXPECT_EQ(a.integrator.error_test_failures, b.integrator.error_test_failures);
  ASSERT_TRUE(a.log.has_value());
  ASSERT_TRUE(b.log.has_value());
  const RunLog& la = *a.log;
  const RunLog& lb = *b.log;
  ExpectRowsEqual(la.t, lb.t, "t");
  ExpectRowsEqual(la.q, lb.q, "q");
  ExpectRowsEqual(la.e, lb.e, "e");
  ExpectRowsEqual(la.s, lb.s, "s");
  ExpectRowsEqual(la.U, lb.U, "U");
  ExpectRowsEqual(la.U_applied, lb.U_applied, "U_applied");
  ExpectRowsEqual(la.resets, lb.resets, "resets");
}

ControllerConfig Gains(const std::string& type, double lambda1, double k_cl) {
  ControllerConfig c = CheckGains(type, k_cl);
  c.lambda1 = lambda1;
  c.name = type + "/" + std::to_string(lambda1);
  return c;
}

// The member under test (its own B, latency and gains) alone, in a batch of
// 4 in front, and in a batch of 7 at the back with other batch-mates
// (other plants, latencies and controllers, one diverging).
TEST(BatchIndependence, AMemberIsBitIdenticalAloneAndWithAnyBatchMates) {
  const Scenario sc = ErkScenario();
  const PlatformB& B = sc.plant.B;
  const double Ts = sc.simulation.sample_time;
  for (double delay : {0.0, 0.6 * Ts}) {
    const PlatformB mine = Scaled(B, 1.1, 0.9, 1.05);
    const ControllerConfig c = Gains("smc_clegg", 8.0, 0.4);
    BatchRunOptions with_log;
    with_log.record_log = true;

    Scenario alone_sc = sc;
    alone_sc.plant.B = mine;
    alone_sc.plant.input_delay = delay;
    RunOptions log;
    log.record_log = true;
    const RunResult alone = ClosedLoop(alone_sc).Run(c, log);
    ASSERT_EQ(alone.status, RunStatus::kOk) << alone.message;

    const BatchedClosedLoop front(sc, {mine, Scaled(B, 0.7, 1.3, 1.0), B, Scaled(B, 1.4, 0.8, 0.9)},
                                  {delay, 0.0, 1.5 * Ts, 0.3 * Ts});
    const BatchRunResult r1 =
        front.Run({c, Gains("smc", 12.0, 0.5), Gains("smc_clegg", 5.0, 0.2), Gains("smc_clegg", 15.0, 0.7)}, with_log);

    PlatformB speed_unstable = B;
    speed_unstable[3] = -5.0;
    const BatchedClosedLoop back(sc,
                                 {Scaled(B, 0.9, 1.1, 1.2), speed_unstable, B, Scaled(B, 1.2, 1.2, 0.8),
                                  Scaled(B, 0.8, 0.9, 1.1), B, mine},
                                 {0.2 * Ts, 0.0, 0.0, 0.9 * Ts, 2.5 * Ts, 0.0, delay});
    const BatchRunResult r2 = back.Run({Gains("smc", 9.0, 0.5), c, Gains("smc_clegg", 10.0, 0.5),
                                        Gains("smc_clegg", 6.0, 0.3), c, Gains("smc", 14.0, 0.5), c},
                                       with_log);
    EXPECT_EQ(r2.members[1].status, RunStatus::kDiverged);
    const std::string what = "delay " + std::to_string(delay);
    ExpectSameRun(r1.members[0], alone, what + ", batch of 4");
    ExpectSameRun(r2.members[6], alone, what + ", batch of 7");
    EXPECT_EQ(r1.retries, 0);
    EXPECT_EQ(r2.retries, 0);
    // A batch's counters are its members' sums.
    long steps = 0;
    for (const RunResult& m : r1.members) steps += m.integrator.steps;
    EXPECT_EQ(r1.integrator.steps, steps);
  }
}

// A member whose integrator gives up (B6 = -3: its turning rate is
// unstable; max_steps 500 per interval) stops alone with the message of its
// standalone run; the settling members are bit for bit their standalone
// runs, and the same as in a batch without it.
TEST(BatchIndependence, AFailingMemberStopsAloneAndTheOthersAreUnchanged) {
  Scenario sc = ErkScenario();
  sc.simulation.integrator.max_steps = 500;
  const PlatformB& B = sc.plant.B;
  PlatformB turn_unstable = B;
  turn_unstable[5] = -3.0;
  const std::vector<PlatformB> settling = {B, Scaled(B, 1.3, 1.2, 0.9)};
  const ControllerConfig c = CheckGains("smc_clegg");
  BatchRunOptions with_log;
  with_log.record_log = true;
  const BatchedClosedLoop mixed(sc, {settling[0], turn_unstable, settling[1]});
  const BatchRunResult with = mixed.Run(c, with_log);
  const BatchRunResult without = BatchedClosedLoop(sc, settling).Run(c, with_log);
  RunOptions log;
  log.record_log = true;

  const RunResult failing = ClosedLoop(mixed.MemberScenario(1)).Run(c, log);
  ASSERT_EQ(failing.status, RunStatus::kIntegratorFailure);
  EXPECT_NE(failing.message.find("erk step failed: mxstep = 500 steps taken"), std::string::npos) << failing.message;
  EXPECT_GT(failing.samples, 100);
  ExpectSameRun(with.members[1], failing, "the failing member");
  EXPECT_EQ(with.retries, 0);
  for (int i = 0; i < 2; ++i) {
    const RunResult standalone = ClosedLoop(mixed.MemberScenario(2 * i)).Run(c, log);
    ASSERT_EQ(standalone.status, RunStatus::kOk) << standalone.message;
    ExpectSameRun(with.members[static_cast<std::size_t>(2 * i)], standalone, "settling member, standalone");
    ExpectSameRun(with.members[static_cast<std::size_t>(2 * i)], without.members[static_cast<std::size_t>(i)],
                  "settling member, batch without the failing one");
  }
}

// A member stopped by stop_member_after_sample (a search's early stop) gets
// its standalone run's early-stopped result, and with erk its plant really
// stops (nobody depends on it): the batch takes fewer steps than with the
// member run on; the other member is untouched.
TEST(BatchIndependence, AnEarlyStoppedMemberStopsForRealWithErk) {
  const Scenario sc = ErkScenario();
  const ControllerConfig c = CheckGains("smc_clegg");
  auto after_100 = [](const Metrics& m) { return m.samples >= 100 ? std::string("bound exceeded") : std::string(); };
  BatchRunOptions options;
  options.record_log = true;
  options.stop_member_after_sample = [&](int member, const Metrics& m) {
    return member == 0 ? after_100(m) : std::string();
  };
  const BatchedClosedLoop batch(sc, {sc.plant.B, Scaled(sc.plant.B, 1.2, 0.9, 1.1)});
  const BatchRunResult r = batch.Run(c, options);
  RunOptions stopped_alone;
  stopped_alone.record_log = true;
  stopped_alone.stop_after_sample = after_100;
  const RunResult a = ClosedLoop(batch.MemberScenario(0)).Run(c, stopped_alone);
  ASSERT_EQ(a.status, RunStatus::kConstraint);
  EXPECT_EQ(a.samples, 100);
  ExpectSameRun(r.members[0], a, "early-stopped member");
  RunOptions log;
  log.record_log = true;
  const RunResult b = ClosedLoop(batch.MemberScenario(1)).Run(c, log);
  ExpectSameRun(r.members[1], b, "the other member");
  EXPECT_EQ(r.integrator.steps, a.integrator.steps + b.integrator.steps);
}

}  // namespace
}  // namespace cleggtune
