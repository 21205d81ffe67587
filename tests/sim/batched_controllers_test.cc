// One controller config per member (BatchedClosedLoop::Run's overload for a
// search round's candidates on one plant): each member against its
// standalone ClosedLoop::Run, diverging candidates frozen without changing
// the others, mixed controller types, and a member-only constraint stop.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/batched_closed_loop.h"
#include "sim/check_gains.h"

namespace cleggtune {
namespace {

using testing_util::CheckGains;

constexpr double kRtol = 1e-9;

Scenario TightScenario(IntegratorMethod method) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = kRtol;
  sc.simulation.integrator.atol = kRtol * 1e-2;
  return sc;
}

// The bound of tests/sim/batched_closed_loop_test.cc: 1e4 n rtol relative,
// n the standalone run's steps per sample.
double MetricsRelTol(const RunResult& standalone) {
  const double steps_per_sample = static_cast<double>(standalone.integrator.steps) /
                                  static_cast<double>(std::max(1L, standalone.samples));
  return 1e4 * std::max(1.0, steps_per_sample) * kRtol;
}

void ExpectMatchesStandalone(const RunResult& batch, const RunResult& standalone, const std::string& what) {
  EXPECT_EQ(batch.status, standalone.status) << what << ": " << batch.message << " / " << standalone.message;
  EXPECT_EQ(batch.samples, standalone.samples) << what;
  EXPECT_EQ(batch.stop_time, standalone.stop_time) << what;
  EXPECT_EQ(batch.controller, standalone.controller) << what;
  const double rel = MetricsRelTol(standalone);
  for (Metric m : {Metric::kIAE, Metric::kISE, Metric::kTVu, Metric::kTVuD, Metric::kMaxError}) {
    EXPECT_NEAR(batch.metrics[m], standalone.metrics[m], rel * std::abs(standalone.metrics[m]))
        << what << " metric " << static_cast<int>(m);
  }
  EXPECT_EQ(batch.metrics.resets(), standalone.metrics.resets()) << what;
  EXPECT_EQ(batch.damped_samples, standalone.damped_samples) << what;
}

ControllerConfig Gains(const std::string& type, double lambda1, double k_d, double delta, double k_cl) {
  ControllerConfig c = CheckGains(type, k_cl);
  c.name = type + " " + std::to_string(lambda1);
  c.lambda1 = lambda1;
  c.k_d = k_d;
  c.delta = delta;
  return c;
}

// Candidates of a search round on the one plant: different gains and types.
std::vector<ControllerConfig> Candidates() {
  return {Gains("smc", 10, 1, 0.2, 0.5), Gains("smc_clegg", 10, 1, 0.2, 0.5), Gains("smc_clegg", 20, 2, 0.5, 0.8),
          Gains("smc", 5, 0.5, 0.1, 0.0), Gains("smc_clegg", 14, 1.5, 0.3, 0.2)};
}

class PerMemberControllers : public ::testing::TestWithParam<IntegratorMethod> {};

TEST_P(PerMemberControllers, EachMemberIsItsControllersStandaloneRun) {
  const Scenario sc = TightScenario(GetParam());
  const std::vector<ControllerConfig> cs = Candidates();
  const BatchedClosedLoop batch(sc, std::vector<PlatformB>(cs.size(), sc.plant.B));
  const BatchRunResult r = batch.Run(cs);
  ASSERT_EQ(r.members.size(), cs.size());
  for (std::size_t m = 0; m < cs.size(); ++m) {
    const RunResult standalone = ClosedLoop(sc).Run(cs[m]);
    ASSERT_EQ(standalone.status, RunStatus::kOk) << standalone.message;
    ExpectMatchesStandalone(r.members[m], standalone, cs[m].name + " member " + std::to_string(m));
  }
  // The candidates really differ (each member ran its own controller).
  EXPECT_GT(std::abs(r.members[2].metrics[Metric::kIAE] / r.members[1].metrics[Metric::kIAE] - 1), 1e-2);
  EXPECT_GT(r.members[1].metrics.resets(), 0);
  EXPECT_EQ(r.members[0].metrics.resets(), 0);
}

INSTANTIATE_TEST_SUITE_P(Methods, PerMemberControllers,
                         ::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf, IntegratorMethod::kErk),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// The one-config Run is the overload with that config for every member.
TEST(PerMemberControllers, TheSameConfigForAllIsTheOneConfigRunBitForBit) {
  const Scenario sc = TightScenario(IntegratorMethod::kErk);
  const ControllerConfig c = CheckGains("smc_clegg");
  const BatchedClosedLoop batch(sc, {sc.plant.B, sc.plant.B, sc.plant.B});
  const BatchRunResult one = batch.Run(c);
  const BatchRunResult each = batch.Run(std::vector<ControllerConfig>(3, c));
  for (std::size_t m = 0; m < 3; ++m) {
    EXPECT_EQ(one.members[m].samples, each.members[m].samples);
    EXPECT_EQ(one.members[m].metrics[Metric::kIAE], each.members[m].metrics[Metric::kIAE]);
    EXPECT_EQ(one.members[m].metrics[Metric::kTVu], each.members[m].metrics[Metric::kTVu]);
  }
}

// A candidate that diverges stops where its standalone run stops; the
// others are what they are in a batch without it. The weakest gains (member
// 3) have the largest tracking error: divergence_error between its
// max_error and the others' makes it diverge alone, mid-run.
TEST(PerMemberControllers, ADivergingCandidateIsFrozenAndTheOthersUnchanged) {
  Scenario sc = TightScenario(IntegratorMethod::kErk);
  const std::vector<ControllerConfig> cs = Candidates();
  const BatchedClosedLoop all(sc, std::vector<PlatformB>(cs.size(), sc.plant.B));
  const BatchRunResult free_run = all.Run(cs);
  double others = 0.0;
  for (std::size_t m = 0; m < cs.size(); ++m)
    if (m != 3) others = std::max(others, free_run.members[m].metrics[Metric::kMaxError]);
  const double weak = free_run.members[3].metrics[Metric::kMaxError];
  ASSERT_GT(weak, 1.1 * others) << "member 3 must track worst for this test";
  sc.simulation.divergence_error = 0.5 * (weak + others);

  const RunResult weak_alone = ClosedLoop(sc).Run(cs[3]);
  ASSERT_EQ(weak_alone.status, RunStatus::kDiverged);
  const BatchedClosedLoop with_batch(sc, std::vector<PlatformB>(cs.size(), sc.plant.B));
  const BatchedClosedLoop without_batch(sc, std::vector<PlatformB>(cs.size() - 1, sc.plant.B));
  const BatchRunResult with = with_batch.Run(cs);
  std::vector<ControllerConfig> rest = cs;
  rest.erase(rest.begin() + 3);
  const BatchRunResult without = without_batch.Run(rest);
  EXPECT_EQ(with.members[3].status, RunStatus::kDiverged) << with.members[3].message;
  EXPECT_EQ(with.members[3].samples, weak_alone.samples);
  EXPECT_EQ(with.members[3].stop_time, weak_alone.stop_time);
  EXPECT_EQ(with.members[3].message, weak_alone.message);
  EXPECT_LT(with.members[3].samples, sc.simulation.NumSamples());
  for (std::size_t m = 0, i = 0; m < cs.size(); ++m) {
    if (m == 3) continue;
    const RunResult& a = with.members[m];
    ASSERT_EQ(a.status, RunStatus::kOk) << a.message;
    ExpectMatchesStandalone(a, without.members[i++], "member " + std::to_string(m) + " against the clean batch");
    ExpectMatchesStandalone(a, ClosedLoop(sc).Run(cs[m]), "member " + std::to_string(m) + " standalone");
  }
}

// stop_member_after_sample stops that member alone, at the sample where its
// standalone run with the same RunOptions::stop_after_sample stops, with
// the same status and reason; the others run on to the end.
TEST(PerMemberControllers, AConstraintStopEndsOnlyThatMember) {
  const Scenario sc = TightScenario(IntegratorMethod::kErk);
  const std::vector<ControllerConfig> cs = Candidates();
  const BatchedClosedLoop batch(sc, std::vector<PlatformB>(cs.size(), sc.plant.B));
  const BatchRunResult free_run = batch.Run(cs);
  // A TVu bound between the largest final TVu (member `top`) and the others'.
  std::size_t top = 0;
  for (std::size_t m = 1; m < cs.size(); ++m)
    if (free_run.members[m].metrics[Metric::kTVu] > free_run.members[top].metrics[Metric::kTVu]) top = m;
  double others = 0.0;
  for (std::size_t m = 0; m < cs.size(); ++m)
    if (m != top) others = std::max(others, free_run.members[m].metrics[Metric::kTVu]);
  const double tvu_top = free_run.members[top].metrics[Metric::kTVu];
  ASSERT_GT(tvu_top, others * 1.05) << "one member must have clearly the largest TVu for this test";
  const double bound = 0.5 * (tvu_top + others);
  auto over = [bound](const Metrics& m) { return m[Metric::kTVu] > bound ? std::string("TVu over") : std::string(); };

  BatchRunOptions options;
  options.cancel = nullptr;
  std::vector<int> asked(cs.size(), 0);
  options.stop_member_after_sample = [&](int m, const Metrics& running) {
    ++asked[static_cast<std::size_t>(m)];
    return over(running);
  };
  const BatchRunResult r = batch.Run(cs, options);
  RunOptions solo;
  solo.cancel = nullptr;
  solo.stop_after_sample = over;
  const RunResult standalone = ClosedLoop(sc).Run(cs[top], solo);
  ASSERT_EQ(standalone.status, RunStatus::kConstraint);
  EXPECT_EQ(r.members[top].status, RunStatus::kConstraint);
  EXPECT_EQ(r.members[top].samples, standalone.samples);
  EXPECT_EQ(r.members[top].message, standalone.message);
  EXPECT_LT(r.members[top].samples, sc.simulation.NumSamples());
  EXPECT_EQ(asked[top], standalone.samples);
  for (std::size_t m = 0; m < cs.size(); ++m) {
    if (m == top) continue;
    EXPECT_EQ(r.members[m].status, RunStatus::kOk) << m << ": " << r.members[m].message;
    EXPECT_EQ(r.members[m].samples, sc.simulation.NumSamples());
    EXPECT_EQ(asked[m], sc.simulation.NumSamples());
    ExpectMatchesStandalone(r.members[m], free_run.members[m], "member " + std::to_string(m) + " unstopped");
  }
}

TEST(PerMemberControllers, OneConfigPerMemberOrAnError) {
  const Scenario sc;
  const BatchedClosedLoop batch(sc, {sc.plant.B, sc.plant.B});
  EXPECT_THROW(batch.Run(std::vector<ControllerConfig>{CheckGains("smc")}), std::invalid_argument);
  ControllerConfig bad = CheckGains("smc");
  bad.type = "no_such_type";
  EXPECT_THROW(batch.Run(std::vector<ControllerConfig>{CheckGains("smc"), bad}), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
