// The reset family in the closed loop (default scenario, dynamic platform):
// SPEC §2b's two check values, smc_reset with pole = gamma = 0 against
// smc_clegg bit for bit, and the laws of the new types reconstructed from a
// run's log (the reset element's recurrence with its partial reset, and
// super-twisting's w and v), independently of the controller code.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

void ExpectWithin(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, 0.005 * std::abs(expected)) << what;
}

ControllerConfig ForeCheckGains() {
  ControllerConfig c;
  c.name = "SMC+FORE";
  c.type = "smc_reset";
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = 0.5;
  c.pole = 2;
  c.gamma = 0;
  return c;
}

ControllerConfig StaResetCheckGains() {
  ControllerConfig c;
  c.name = "STA+reset";
  c.type = "sta_reset";
  c.lambda1 = 10;
  c.k1 = 1;
  c.k2 = 0.5;
  c.delta = 0.5;
  c.k_cl = 0.5;
  c.pole = 0;
  c.gamma = 0;
  return c;
}

class FamilyCheckValue : public ::testing::TestWithParam<IntegratorMethod> {};

// SPEC's "integrator converged": rtol 1e-10, atol 1e-12. At the default
// 1e-8 the metrics already agree within 0.005 % with every method, but BDF's
// FORE run counts 277 resets (Adams and erk 274): a reset decision taken
// where the filtered derivative is near 0 follows the integrator's error.
// At 1e-10 all three count 274 (and 88 for super-twisting).
Scenario Converged(IntegratorMethod method) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = 1e-10;
  sc.simulation.integrator.atol = 1e-12;
  return sc;
}

TEST_P(FamilyCheckValue, ResetElementMatchesSpecWithinHalfPercent) {
  const Scenario sc = Converged(GetParam());
  const RunResult r = ClosedLoop(sc).Run(ForeCheckGains());
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  EXPECT_EQ(r.samples, 4000);
  ExpectWithin(r.metrics[Metric::kIAE], 0.13506, "IAE");
  ExpectWithin(r.metrics[Metric::kISE], 0.0014505, "ISE");
  ExpectWithin(r.metrics[Metric::kTVu], 21.378, "TVu");
  ExpectWithin(r.metrics[Metric::kTVuD], 10.150, "TVu_D");
  EXPECT_NEAR(static_cast<double>(r.metrics.resets()), 274.0, 3.0);
}

TEST_P(FamilyCheckValue, SuperTwistingOnTheResetSurfaceMatchesSpecWithinHalfPercent) {
  const Scenario sc = Converged(GetParam());
  const RunResult r = ClosedLoop(sc).Run(StaResetCheckGains());
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  ExpectWithin(r.metrics[Metric::kIAE], 0.16219, "IAE");
  ExpectWithin(r.metrics[Metric::kISE], 0.0019899, "ISE");
  ExpectWithin(r.metrics[Metric::kTVu], 10.022, "TVu");
  ExpectWithin(r.metrics[Metric::kTVuD], 2.8893, "TVu_D");
  EXPECT_NEAR(static_cast<double>(r.metrics.resets()), 88.0, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, FamilyCheckValue,
                         ::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                           IntegratorMethod::kErk),
                         [](const auto& info) { return std::string(ToString(info.param)); });

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

void ExpectSameRun(const RunResult& a, const RunResult& b) {
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.metrics[Metric::kIAE], b.metrics[Metric::kIAE]);
  EXPECT_EQ(a.metrics[Metric::kISE], b.metrics[Metric::kISE]);
  EXPECT_EQ(a.metrics[Metric::kTVu], b.metrics[Metric::kTVu]);
  EXPECT_EQ(a.metrics[Metric::kTVuD], b.metrics[Metric::kTVuD]);
  EXPECT_EQ(a.metrics[Metric::kMaxError], b.metrics[Metric::kMaxError]);
  EXPECT_EQ(a.metrics.resets(), b.metrics.resets());
  EXPECT_EQ(a.damped_samples, b.damped_samples);
  ASSERT_TRUE(a.log && b.log);
  ASSERT_EQ(a.log->U.size(), b.log->U.size());
  for (std::size_t k = 0; k < a.log->U.size(); ++k) {
    for (int i = 0; i < kInputSize; ++i) ASSERT_TRUE(SameBits(a.log->U[k][i], b.log->U[k][i])) << k << " " << i;
  }
}

TEST(ResetFamily, SmcResetWithPoleAndGammaZeroIsSmcCleggBitForBit) {
  // The check gains (which settle) and the paper's (which oscillate on the
  // dynamic platform, where a reset decision flips on the last bit).
  const Scenario scenario;
  const ClosedLoop loop(scenario);
  RunOptions log;
  log.record_log = true;
  for (const bool paper : {false, true}) {
    ControllerConfig clegg;
    clegg.name = "SMC+Clegg";
    clegg.type = "smc_clegg";
    if (!paper) {
      clegg.lambda1 = 10;
      clegg.k_d = 1;
      clegg.delta = 0.2;
    }
    ControllerConfig reset = clegg;
    reset.name = "smc_reset";
    reset.type = "smc_reset";
    reset.pole = 0;
    reset.gamma = 0;
    SCOPED_TRACE(paper ? "paper gains" : "check gains");
    const RunResult a = loop.Run(clegg, log), b = loop.Run(reset, log);
    ExpectSameRun(a, b);
    EXPECT_GT(a.metrics.resets(), 100);
  }
}

TEST(ResetFamily, StaResetWithoutResetWeightIsStaUpToTheResetCount) {
  // K_Cl = 0: the reset element has weight 0, the surface is SMC's and
  // sta_reset computes sta's command bit for bit; only sta_reset counts the
  // reset instants it detects.
  const Scenario scenario;
  const ClosedLoop loop(scenario);
  RunOptions log;
  log.record_log = true;
  ControllerConfig sta = StaResetCheckGains();
  sta.type = "sta";
  ControllerConfig sr = StaResetCheckGains();
  sr.k_cl = 0;
  sr.pole = 5;
  sr.gamma = 0.5;
  const RunResult a = loop.Run(sta, log), b = loop.Run(sr, log);
  ASSERT_EQ(a.status, RunStatus::kOk);
  EXPECT_EQ(a.metrics[Metric::kIAE], b.metrics[Metric::kIAE]);
  EXPECT_EQ(a.metrics[Metric::kTVu], b.metrics[Metric::kTVu]);
  EXPECT_EQ(a.metrics[Metric::kTVuD], b.metrics[Metric::kTVuD]);
  for (std::size_t k = 0; k < a.log->U.size(); ++k)
    for (int i = 0; i < kInputSize; ++i) ASSERT_TRUE(SameBits(a.log->U[k][i], b.log->U[k][i])) << k;
  EXPECT_EQ(a.metrics.resets(), 0);
  EXPECT_GT(b.metrics.resets(), 20);
}

// The run's logged surface against the reset element rebuilt from the
// logged errors: R_k = a R_{k-1} + b e_{k-1}, at a reset instant R_i <-
// gamma R_i, the instants from the logged filtered derivative's sign.
void ExpectSurfaceFromTheLog(const ControllerConfig& c, const RunResult& r, double Ts) {
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const RunLog& log = *r.log;
  const double a = std::exp(-c.pole * Ts);
  const double b = c.pole == 0 ? Ts : (1.0 - a) / c.pole;
  TaskVector I = TaskVector::Zero(), R = TaskVector::Zero();
  long partial = 0;
  for (std::size_t k = 0; k < log.e.size(); ++k) {
    if (k >= 1) R = a * R + b * log.e[k - 1];
    int fired = 0;
    if (k >= 2) {
      for (int i = 0; i < kTaskSize; ++i) {
        if ((log.dbar[k - 1][i] > 0) != (log.dbar[k][i] > 0)) {
          R[i] *= c.gamma;
          ++fired;
          partial += R[i] != 0.0;
        }
      }
    }
    ASSERT_EQ(log.resets[k], fired) << k;
    const TaskVector s = log.e[k] + c.lambda1 * ((1.0 - c.k_cl) * I + c.k_cl * R);
    for (int i = 0; i < kTaskSize; ++i) ASSERT_NEAR(log.s[k][i], s[i], 1e-12 * (1.0 + std::abs(s[i]))) << k << " " << i;
    I += Ts * log.e[k];
  }
  EXPECT_GT(partial, 20) << "the run must exercise partial resets";
}

TEST(ResetFamily, FirstOrderResetElementWithPartialResetInTheLoop) {
  const Scenario sc;
  RunOptions log;
  log.record_log = true;
  ControllerConfig c = ForeCheckGains();
  c.gamma = 0.5;
  ExpectSurfaceFromTheLog(c, ClosedLoop(sc).Run(c, log), sc.simulation.sample_time);
  ControllerConfig sr = StaResetCheckGains();
  sr.pole = 1.5;
  sr.gamma = -0.25;
  ExpectSurfaceFromTheLog(sr, ClosedLoop(sc).Run(sr, log), sc.simulation.sample_time);
}

TEST(ResetFamily, SuperTwistingTermInTheLoopFollowsItsLaw) {
  // J U_D = J J+ w = w wherever the pseudoinverse is not damped (J J+ = I),
  // so w_k is recovered from the logged state and U_D, and checked against
  // w_k = k1 sqrt|s_k| sat(s_k / delta) + v_k with v_k rebuilt from the
  // logged s: v_{k+1} = v_k + Ts k2 sat(s_k / delta), v_0 = 0, never reset.
  const Scenario sc;
  const ClosedLoop loop(sc);
  RunOptions log;
  log.record_log = true;
  for (const char* type : {"sta", "sta_reset"}) {
    ControllerConfig c = StaResetCheckGains();
    c.type = type;
    c.k1 = 2.0;
    c.k2 = 3.0;
    c.delta = 0.02;  // a narrow linear zone: sat saturates through much of the run
    const RunResult r = loop.Run(c, log);
    ASSERT_EQ(r.status, RunStatus::kOk) << type << ": " << r.message;
    const RunLog& l = *r.log;
    TaskVector v = TaskVector::Zero();
    const double Ts = sc.simulation.sample_time;
    long saturated = 0;
    for (std::size_t k = 0; k < l.s.size(); ++k) {
      ASSERT_EQ(l.damped[k], 0) << "a damped sample would break J J+ = I";
      const TaskVector w = loop.model().Jacobian(l.q[k]) * l.U_D[k];
      for (int i = 0; i < kTaskSize; ++i) {
        const double sat = std::clamp(l.s[k][i] / c.delta, -1.0, 1.0);
        saturated += std::abs(sat) == 1.0;
        const double expected = c.k1 * std::sqrt(std::abs(l.s[k][i])) * sat + v[i];
        ASSERT_NEAR(w[i], expected, 1e-9 * (1.0 + std::abs(expected))) << type << " k " << k << " axis " << i;
        v[i] += Ts * c.k2 * sat;
      }
    }
    EXPECT_GT(saturated, 100) << type;
    EXPECT_GT(v.cwiseAbs().maxCoeff(), 1e-3) << type << ": the integral term must take part";
  }
}

}  // namespace
}  // namespace cleggtune
