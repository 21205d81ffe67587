// The reset rule's regularisation (reset_element.h): the dwell time and the
// deadband on scripted error sequences whose reset instants are worked out
// by hand, and the defaults (both 0) against the plain sign rule bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/reset_element.h"
#include "cleggtune/control/sliding_mode.h"

namespace cleggtune {
namespace {

// Ts = 0.25 s and W = 1: dbar_k = d_k = (e_k - e_{k-1}) / Ts, exact in
// binary for the multiples of 0.5 m/s used below.
constexpr double kTs = 0.25;

// Errors on axis 0 (axes 1 and 2 stay 0) whose derivative is `dbar` at
// k = 1, 2, ...: e_0 = 0, e_k = e_{k-1} + Ts dbar_k.
std::vector<TaskVector> ErrorsWithDerivative(const std::vector<double>& dbar) {
  std::vector<TaskVector> e(1, TaskVector::Zero());
  for (double d : dbar) {
    TaskVector next = e.back();
    next[0] += kTs * d;
    e.push_back(next);
  }
  return e;
}

// The samples k at which axis 0 reset.
std::vector<long> ResetInstants(const ResetElementParams& params, const std::vector<TaskVector>& errors) {
  const ResetElement law(params, kTs);
  ResetElementState st = law.MakeState();
  std::vector<long> at;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const unsigned fired = law.Step(st, errors[k]);
    EXPECT_EQ(fired & ~1u, 0u) << "only axis 0 moves, k = " << k;
    if (fired & 1u) at.push_back(static_cast<long>(k));
  }
  EXPECT_EQ(st.resets, static_cast<long>(at.size()));
  return at;
}

ResetElementParams Params(double dwell, double deadband) {
  return ResetElementParams{.pole = 0.0, .gamma = 0.0, .window = 1, .dwell = dwell, .deadband = deadband};
}

// dbar at k = 1..10: +3, +0.5, -0.5, +0.5, -3, -0.5, +0.5, -0.5, +3, +3.
const std::vector<double> kWiggle = {3.0, 0.5, -0.5, 0.5, -3.0, -0.5, 0.5, -0.5, 3.0, 3.0};

TEST(ResetDeadband, SignRuleFiresAtEveryChangeOfSign) {
  // Sides + + - + - - + - + +: changes at k = 3, 4, 5, 7, 8, 9.
  EXPECT_EQ(ResetInstants(Params(0, 0), ErrorsWithDerivative(kWiggle)), (std::vector<long>{3, 4, 5, 7, 8, 9}));
}

TEST(ResetDeadband, FiresOnlyFromBeyondPlusBToBeyondMinusBAndBack) {
  // b = 1: armed + at k = 1 (3 > 1); the wiggles of +-0.5 stay inside the
  // band and keep the side; -3 at k = 5 crosses, +3 at k = 9 crosses back.
  EXPECT_EQ(ResetInstants(Params(0, 1.0), ErrorsWithDerivative(kWiggle)), (std::vector<long>{5, 9}));
  // b = 0.4: every value is beyond the band, so the sign rule's instants.
  EXPECT_EQ(ResetInstants(Params(0, 0.4), ErrorsWithDerivative(kWiggle)), (std::vector<long>{3, 4, 5, 7, 8, 9}));
  // b = 3 (dbar must exceed it strictly): nothing leaves the band.
  EXPECT_TRUE(ResetInstants(Params(0, 3.0), ErrorsWithDerivative(kWiggle)).empty());
}

TEST(ResetDeadband, ArmsOnlyOnceTheDerivativeLeavesTheBand) {
  // Inside the band from the start (side 0: not armed), then beyond -1 at
  // k = 3 (arms, no reset: there was no side to leave), beyond +1 at k = 5.
  const std::vector<double> dbar = {0.5, -0.5, -1.5, 0.5, 1.5, 0.5};
  EXPECT_EQ(ResetInstants(Params(0, 1.0), ErrorsWithDerivative(dbar)), (std::vector<long>{5}));
  // The sign rule: sides + - - + + + -> changes at k = 2 and 4.
  EXPECT_EQ(ResetInstants(Params(0, 0), ErrorsWithDerivative(dbar)), (std::vector<long>{2, 4}));
}

// dbar alternating +1, -1 at k = 1..12: the sign rule resets at k = 2..12.
std::vector<double> Alternating(int n) {
  std::vector<double> d;
  for (int k = 1; k <= n; ++k) d.push_back(k % 2 ? 1.0 : -1.0);
  return d;
}

TEST(ResetDwell, DropsTheCrossingsWithinTheDwellOfTheLastReset) {
  const std::vector<TaskVector> e = ErrorsWithDerivative(Alternating(12));
  EXPECT_EQ(ResetInstants(Params(0, 0), e), (std::vector<long>{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
  // 0.75 s = 3 samples: after a reset at k the next may come at k + 3.
  EXPECT_EQ(ResetInstants(Params(0.75, 0), e), (std::vector<long>{2, 5, 8, 11}));
  // 0.7 s: a reset at k + 2 (0.5 s later) is within it, k + 3 is not.
  EXPECT_EQ(ResetInstants(Params(0.7, 0), e), (std::vector<long>{2, 5, 8, 11}));
  // 0.8 s: 4 samples.
  EXPECT_EQ(ResetInstants(Params(0.8, 0), e), (std::vector<long>{2, 6, 10}));
  // A dwell of at most one sample changes nothing.
  EXPECT_EQ(ResetInstants(Params(0.25, 0), e), ResetInstants(Params(0, 0), e));
  EXPECT_EQ(ResetInstants(Params(0.1, 0), e), ResetInstants(Params(0, 0), e));
}

TEST(ResetDwell, ADwellInDecimalSecondsIsThatManySamples) {
  // 0.05 / 0.01 is 5.000000000000001 in binary: still 5 samples.
  EXPECT_EQ(ResetElement(Params(0.05, 0), 0.01).dwell_samples(), 5);
  EXPECT_EQ(ResetElement(Params(0.3, 0), 0.1).dwell_samples(), 3);
  EXPECT_EQ(ResetElement(Params(0.051, 0), 0.01).dwell_samples(), 6);
  EXPECT_EQ(ResetElement(Params(0, 0), 0.01).dwell_samples(), 0);
}

TEST(ResetDwell, AxesKeepTheirOwnDwell) {
  // Axis 0 alternates from k = 1, axis 1 from k = 3 (zero derivative before:
  // side -1, then +1 at k = 3, a reset). Dwell 3 samples.
  std::vector<TaskVector> e(1, TaskVector::Zero());
  for (int k = 1; k <= 9; ++k) {
    TaskVector next = e.back();
    next[0] += kTs * (k % 2 ? 1.0 : -1.0);
    if (k >= 3) next[1] += kTs * (k % 2 ? 1.0 : -1.0);
    e.push_back(next);
  }
  const ResetElement law(Params(0.75, 0), kTs);
  ResetElementState st = law.MakeState();
  std::vector<unsigned> fired;
  for (const TaskVector& ek : e) fired.push_back(law.Step(st, ek));
  // Axis 0: 2, 5, 8. Axis 1: 3 (its first), 6, 9.
  const std::vector<unsigned> expected = {0, 0, 1, 2, 0, 1, 2, 0, 1, 2};
  EXPECT_EQ(fired, expected);
  EXPECT_EQ(st.resets, 6);
}

TEST(ResetRegularisation, ADroppedCrossingLeavesTheIntegralRunning) {
  // Dwell 3 samples and the alternating derivative: the crossing at k = 3 is
  // dropped, so R_3 = R_2 + Ts e_2 with R_2 = 0 (the reset at k = 2).
  const std::vector<TaskVector> e = ErrorsWithDerivative(Alternating(6));
  const ResetElement law(Params(0.75, 0), kTs);
  ResetElementState st = law.MakeState();
  std::vector<double> r;
  for (const TaskVector& ek : e) {
    law.Step(st, ek);
    r.push_back(st.value[0]);
  }
  // e_0..e_6 on axis 0: 0, 0.25, 0, 0.25, 0, 0.25, 0.
  // R_1 = 0; R_2 = 0.0625 -> reset 0; R_3 = 0 + 0.25 * 0 = 0; R_4 = 0.0625;
  // R_5 = 0.0625 -> reset 0 (k = 5 = 2 + 3); R_6 = 0.0625.
  const std::vector<double> expected = {0, 0, 0, 0, 0.0625, 0, 0.0625};
  EXPECT_EQ(r, expected);
}

TEST(ResetRegularisation, DeadbandAndDwellTogether) {
  // b = 1 gives crossings at 5 and 9 on the wiggle; a dwell of 4 samples
  // (1 s) drops nothing (9 - 5 = 4), one of 5 samples (1.25 s) drops k = 9.
  const std::vector<TaskVector> e = ErrorsWithDerivative(kWiggle);
  EXPECT_EQ(ResetInstants(Params(1.0, 1.0), e), (std::vector<long>{5, 9}));
  EXPECT_EQ(ResetInstants(Params(1.25, 1.0), e), (std::vector<long>{5}));
}

// The sign rule exactly as it was before the regularisation (the loop of
// ResetElement::Step at 80c50bc), the reference for the defaults.
struct PlainSignRule {
  explicit PlainSignRule(const ResetElementParams& p, double ts) : params(p), Ts(ts) {
    history.assign(static_cast<std::size_t>(p.window), TaskVector::Zero());
    a = p.pole == 0.0 ? 1.0 : std::exp(-p.pole * ts);
    b = p.pole == 0.0 ? ts : -std::expm1(-p.pole * ts) / p.pole;
  }
  unsigned Step(const TaskVector& e) {
    unsigned fired = 0;
    if (k >= 1) {
      if (params.pole == 0.0) value += b * e_prev;
      else value = a * value + b * e_prev;
      const TaskVector d = (e - e_prev) / Ts;
      history[static_cast<std::size_t>((k - 1) % params.window)] = d;
      const long count = std::min<long>(k, params.window);
      TaskVector sum = TaskVector::Zero();
      for (long j = 0; j < count; ++j) sum += history[static_cast<std::size_t>(j)];
      dbar_prev = dbar;
      dbar = sum / static_cast<double>(count);
      if (k >= 2) {
        for (int i = 0; i < kTaskSize; ++i) {
          if ((dbar_prev[i] > 0.0) != (dbar[i] > 0.0)) {
            value[i] = params.gamma == 0.0 ? 0.0 : params.gamma * value[i];
            fired |= 1u << i;
          }
        }
      }
    }
    e_prev = e;
    ++k;
    return fired;
  }
  ResetElementParams params;
  double Ts, a = 1, b = 0;
  long k = 0;
  TaskVector value = TaskVector::Zero(), e_prev = TaskVector::Zero(), dbar = TaskVector::Zero(),
             dbar_prev = TaskVector::Zero();
  std::vector<TaskVector> history;
};

bool SameBits(const TaskVector& x, const TaskVector& y) {
  for (int i = 0; i < kTaskSize; ++i)
    if (std::bit_cast<std::uint64_t>(x[i]) != std::bit_cast<std::uint64_t>(y[i])) return false;
  return true;
}

TEST(ResetRegularisation, DefaultsAreThePlainSignRuleBitForBit) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (const ResetElementParams p : {ResetElementParams{}, ResetElementParams{.pole = 2.0, .gamma = 0.5, .window = 3},
                                     ResetElementParams{.pole = 0.0, .gamma = -0.5, .window = 1}}) {
    EXPECT_EQ(p.dwell, 0.0);
    EXPECT_EQ(p.deadband, 0.0);
    const ResetElement law(p, 0.01);
    ResetElementState st = law.MakeState();
    PlainSignRule plain(p, 0.01);
    TaskVector e = TaskVector::Zero();
    long fired_total = 0;
    for (int k = 0; k < 4000; ++k) {
      // A slow walk with noise and, every 50th sample, a repeated error
      // (d = 0 exactly: the sign rule's "not positive" case).
      if (k % 50 != 0) {
        for (int i = 0; i < kTaskSize; ++i) e[i] += 1e-3 * std::sin(0.01 * k + i) + 2e-4 * normal(rng);
      }
      const unsigned got = law.Step(st, e);
      const unsigned want = plain.Step(e);
      ASSERT_EQ(got, want) << "k = " << k;
      ASSERT_TRUE(SameBits(st.value, plain.value)) << "k = " << k;
      ASSERT_TRUE(SameBits(st.dbar, plain.dbar)) << "k = " << k;
      fired_total += std::popcount(got);
    }
    EXPECT_EQ(st.resets, fired_total);
    EXPECT_GT(fired_total, 100);  // the noise makes the rule fire often
  }
}

TEST(ResetRegularisation, RejectsNegativeOrNonFiniteValues) {
  std::string why;
  EXPECT_FALSE(Params(-0.1, 0).IsValid(&why));
  EXPECT_NE(why.find("reset_dwell = -0.1"), std::string::npos) << why;
  EXPECT_FALSE(Params(0, -1e-3).IsValid(&why));
  EXPECT_NE(why.find("reset_deadband = -0.001"), std::string::npos) << why;
  EXPECT_FALSE(Params(std::numeric_limits<double>::infinity(), 0).IsValid(&why));
  EXPECT_THROW(ResetElement(Params(-1, 0), 0.01), std::invalid_argument);
}

TEST(ResetRegularisation, KeysOfTheResettingTypesOnlyAndOptInGains) {
  for (const char* type : {"smc_clegg", "smc_reset", "sta_reset"}) {
    const ControllerTypeInfo* t = FindControllerType(type);
    ASSERT_NE(t, nullptr);
    EXPECT_NE(t->FindKey("reset_dwell"), nullptr) << type;
    EXPECT_NE(t->FindKey("reset_deadband"), nullptr) << type;
    int opt_in = 0;
    for (const TunableGain& g : t->tunable) {
      if (g.name == "reset_dwell") {
        EXPECT_TRUE(g.opt_in && g.zero_case && g.min == 0.02 && g.max == 0.5) << type;
      }
      if (g.name == "reset_deadband") {
        EXPECT_TRUE(g.opt_in && g.zero_case && g.min == 1e-4 && g.max == 0.1) << type;
      }
      opt_in += g.opt_in ? 1 : 0;
    }
    EXPECT_EQ(opt_in, 2) << type;
  }
  for (const char* type : {"smc", "sta"}) {
    const ControllerTypeInfo* t = FindControllerType(type);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->FindKey("reset_dwell"), nullptr) << type;
    EXPECT_EQ(t->FindKey("reset_deadband"), nullptr) << type;
  }
  ControllerConfig c;
  c.type = "smc_clegg";
  c.Set("reset_dwell", 0.05);
  c.Set("reset_deadband", 0.01);
  EXPECT_EQ(c.Get("reset_dwell"), 0.05);
  const std::unique_ptr<Controller> law = MakeController(c, 0.01);
  const auto& sm = dynamic_cast<const SlidingModeController&>(*law);
  EXPECT_EQ(sm.law().reset.dwell, 0.05);
  EXPECT_EQ(sm.law().reset.deadband, 0.01);
  c.reset_dwell = -1;
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("reset_dwell"), std::string::npos) << why;
}

}  // namespace
}  // namespace cleggtune
