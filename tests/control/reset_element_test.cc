#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/control/reset_element.h"
#include "cleggtune/control/reset_integral.h"

namespace cleggtune {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The Clegg integral exactly as it was implemented before the reset element
// existed (src/control/reset_integral.cc at 2690ced), kept verbatim as the
// reference for the bit-identity test: ResetIntegral is now built on
// ResetElement, so comparing against ResetIntegral alone would prove nothing.
class LegacyResetIntegral {
 public:
  LegacyResetIntegral(int window, double sample_time) : window_(window), sample_time_(sample_time) {
    history_.assign(static_cast<std::size_t>(window), TaskVector::Zero());
  }
  unsigned Step(const TaskVector& e) {
    unsigned fired = 0;
    if (k_ >= 1) {
      integral_ += sample_time_ * e_prev_;
      const TaskVector d = (e - e_prev_) / sample_time_;
      history_[static_cast<std::size_t>((k_ - 1) % window_)] = d;
      const long count = std::min<long>(k_, window_);
      TaskVector sum = TaskVector::Zero();
      for (long j = 0; j < count; ++j) sum += history_[static_cast<std::size_t>(j)];
      dbar_prev_ = dbar_;
      dbar_ = sum / static_cast<double>(count);
      if (k_ >= 2) {
        for (int i = 0; i < kTaskSize; ++i) {
          if ((dbar_prev_[i] > 0.0) != (dbar_[i] > 0.0)) {
            integral_[i] = 0.0;
            fired |= 1u << i;
            ++resets_;
          }
        }
      }
    }
    e_prev_ = e;
    ++k_;
    return fired;
  }
  const TaskVector& value() const { return integral_; }
  const TaskVector& filtered_derivative() const { return dbar_; }
  long samples() const { return k_; }
  long resets() const { return resets_; }

 private:
  int window_;
  double sample_time_;
  long k_ = 0;
  long resets_ = 0;
  TaskVector integral_ = TaskVector::Zero();
  TaskVector e_prev_ = TaskVector::Zero();
  TaskVector dbar_ = TaskVector::Zero();
  TaskVector dbar_prev_ = TaskVector::Zero();
  std::vector<TaskVector> history_;
};

// Bitwise equality: unlike ==, tells +0.0 from -0.0 (and would match NaNs).
bool SameBits(const TaskVector& a, const TaskVector& b) {
  for (int i = 0; i < kTaskSize; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

// Error sequences of the kinds a closed loop produces: a random walk at the
// millimetre scale (frequent filter sign changes), white noise, and slow
// sinusoids quantised to 1 um with flat stretches, so that d = 0 and
// dbar = 0 occur exactly (the "> 0" edge of the reset rule).
std::vector<TaskVector> ErrorSequence(int kind, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<TaskVector> e(static_cast<std::size_t>(n));
  TaskVector walk = TaskVector::Zero();
  for (int k = 0; k < n; ++k) {
    TaskVector ek;
    for (int i = 0; i < kTaskSize; ++i) {
      switch (kind) {
        case 0:
          walk[i] += 1e-4 * normal(rng);
          ek[i] = walk[i];
          break;
        case 1:
          ek[i] = normal(rng);
          break;
        default: {
          const double t = 0.01 * k;
          double x = 2e-3 * std::sin((0.7 + 0.4 * i) * t) + 1e-5 * normal(rng);
          if ((k / 97) % 3 == 1) x = 0.0;  // flat stretches
          ek[i] = std::round(x * 1e6) * 1e-6;
        }
      }
    }
    e[static_cast<std::size_t>(k)] = ek;
  }
  return e;
}

TEST(ResetElement, PoleZeroGammaZeroIsTheCleggIntegralBitForBit) {
  const int n = 20000;
  long total_resets = 0;
  for (int kind = 0; kind < 3; ++kind) {
    for (int window : {1, 2, 3, 5, 8, 13}) {
      for (double Ts : {0.01, 0.001, 0.05}) {
        const auto e = ErrorSequence(kind, n, 1000u * kind + window);
        LegacyResetIntegral legacy(window, Ts);
        const ResetElement law(ResetElementParams{.pole = 0.0, .gamma = 0.0, .window = window}, Ts);
        ResetElementState st = law.MakeState();
        ResetIntegral wrapper(window, Ts);
        long mismatches = 0;
        long first = -1;
        for (int k = 0; k < n; ++k) {
          const unsigned f_legacy = legacy.Step(e[k]);
          const unsigned f_law = law.Step(st, e[k]);
          const unsigned f_wrapper = wrapper.Step(e[k]);
          const bool same = f_legacy == f_law && f_legacy == f_wrapper &&
                            SameBits(legacy.value(), st.value) &&
                            SameBits(legacy.value(), wrapper.value()) &&
                            SameBits(legacy.filtered_derivative(), st.dbar) &&
                            SameBits(legacy.filtered_derivative(), wrapper.filtered_derivative());
          if (!same) {
            ++mismatches;
            if (first < 0) first = k;
          }
        }
        EXPECT_EQ(mismatches, 0) << "kind " << kind << " window " << window << " Ts " << Ts
                                 << ": first differing sample " << first;
        EXPECT_EQ(st.resets, legacy.resets());
        EXPECT_EQ(wrapper.resets(), legacy.resets());
        EXPECT_EQ(st.k, legacy.samples());
        total_resets += legacy.resets();
      }
    }
  }
  // The sequences exercise the reset rule, with negative states reset too
  // (where gamma * R would have produced -0.0 instead of the integral's +0.0).
  EXPECT_GT(total_resets, 100000);
}

// The reference: R(t) = e (1 - exp(-pole t)) / pole, the continuous response
// of 1/(s + pole) to a constant input from t = 0, evaluated in long double.
double StepResponse(double e, double pole, long k, double Ts) {
  const long double t = static_cast<long double>(k) * Ts;
  return static_cast<double>(-std::expm1(-static_cast<long double>(pole) * t) / pole * e);
}

TEST(ResetElement, ForeMatchesTheSampledStepResponseOfOneOverSPlusPole) {
  // A constant error never changes the sign of the filtered derivative
  // (d = 0 from k = 1 on), so there are no resets and R_k must be the exact
  // ZOH samples R_k = e (1 - a^k) / pole with a^k = exp(-pole k Ts).
  // Round-off: each step adds ~eps |R| and the recurrence forgets it at rate
  // a, and a itself is rounded by eps/2, which shifts the fixed point
  // b e / (1 - a) by eps / (1 - a) relative: together at most ~3 eps / (1 - a).
  struct Case {
    double pole, Ts;
  };
  for (const Case c : {Case{10.0, 0.01}, Case{50.0, 0.01}, Case{2.0, 0.05}, Case{0.5, 1.0},
                       Case{2.0, 0.01}}) {
    const ResetElement law(ResetElementParams{.pole = c.pole, .gamma = 0.0, .window = 5}, c.Ts);
    const double a = std::exp(-c.pole * c.Ts);
    const double tol = std::max(1e-14, 4 * kEps / (1 - a));
    ResetElementState st = law.MakeState();
    const TaskVector e(0.3, -1.7, 0.01);
    double worst = 0.0;
    const long n = static_cast<long>(std::ceil(8.0 / (c.pole * c.Ts))) + 50;  // to 8 time constants
    for (long k = 0; k < n; ++k) {
      ASSERT_EQ(law.Step(st, e), 0u);
      for (int i = 0; i < kTaskSize; ++i) {
        const double ref = StepResponse(e[i], c.pole, k, c.Ts);
        if (k == 0) {
          EXPECT_EQ(st.value[i], 0.0);
        } else {
          worst = std::max(worst, std::abs(st.value[i] - ref) / std::abs(ref));
        }
      }
    }
    EXPECT_LE(worst, tol) << "pole " << c.pole << " Ts " << c.Ts;
    // And it has settled on the DC gain 1/pole of 1/(s + pole).
    EXPECT_NEAR(st.value[1], e[1] / c.pole, 1e-3 * std::abs(e[1]) / c.pole);
  }
}

TEST(ResetElement, VanishingPoleApproachesThePureIntegrator) {
  // pole = 1e-12 1/s over 40 s: (1 - exp(-pole t)) / pole = t (1 - pole t / 2 + ...),
  // so R differs from Ts sum e by at most pole t / 2 = 2e-11 relative, plus
  // the round-off of 4000 sums (~4000 eps). b = (1 - a) / pole is formed with
  // expm1: 1 - exp(-1e-14) in doubles would be off by up to 0.5 %.
  const double Ts = 0.01;
  const double pole = 1e-12;
  const ResetElement fore(ResetElementParams{.pole = pole, .gamma = 0.0, .window = 5}, Ts);
  EXPECT_NEAR(fore.b() / Ts, 1.0, 1e-13);
  EXPECT_LT(1.0 - fore.a(), 1.1e-14);
  const auto e = ErrorSequence(0, 4000, 7);
  ResetElementState st = fore.MakeState();
  ResetIntegral integral(5, Ts);
  double scale = 0.0;
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    EXPECT_EQ(fore.Step(st, e[k]), integral.Step(e[k])) << k;  // same instants
    scale = std::max(scale, integral.value().cwiseAbs().maxCoeff());
    worst = std::max(worst, (st.value - integral.value()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(integral.resets(), 100);
  EXPECT_LE(worst, (pole * 40.0 / 2 + 4000 * kEps) * scale);
}

// The scripted sequence of ResetIntegral's test (Ts = 0.1, W = 2): the
// filter rule puts the x reset at k = 4 and the z reset at k = 5; y never
// resets. (dbar_x = 10, 10, 7.5, 0, -7.5, -7.5 for k = 1..6: "> 0" turns
// false at k = 4; dbar_z = -10, -10, -7.5, 0, 7.5, 10: turns true at k = 5.)
const std::vector<TaskVector>& ScriptedErrors() {
  static const std::vector<TaskVector> e = {
      {0.0, 0.0, 0.0}, {1.0, 1.0, -1.0}, {2.0, 2.0, -2.0}, {2.5, 3.0, -2.5},
      {2.0, 4.0, -2.0}, {1.0, 5.0, -1.0}, {0.5, 6.0, 0.0}};
  return e;
}

struct ScriptedRun {
  std::vector<unsigned> fired;
  std::vector<TaskVector> values;
  long resets = 0;
};

ScriptedRun RunScripted(double pole, double gamma) {
  const ResetElement law(ResetElementParams{.pole = pole, .gamma = gamma, .window = 2}, 0.1);
  ResetElementState st = law.MakeState();
  ScriptedRun run;
  for (const TaskVector& e : ScriptedErrors()) {
    run.fired.push_back(law.Step(st, e));
    run.values.push_back(st.value);
  }
  run.resets = st.resets;
  return run;
}

const std::vector<unsigned> kScriptedInstants = {0, 0, 0, 0, 1u, 4u, 0};

TEST(ResetElement, PartialResetHalvesTheStateAtEachResetInstant) {
  const ScriptedRun run = RunScripted(0.0, 0.5);
  EXPECT_EQ(run.fired, kScriptedInstants);
  EXPECT_EQ(run.resets, 2);
  const auto& R = run.values;
  // x: 0.1 (0 + 1 + 2) = 0.3 at k = 3; k = 4: 0.3 + 0.1 * 2.5 = 0.55, halved to 0.275;
  // then + 0.1 * 2 = 0.475 and + 0.1 * 1 = 0.575.
  EXPECT_NEAR(R[3][0], 0.3, 1e-15);
  EXPECT_NEAR(R[4][0], 0.275, 1e-15);
  EXPECT_NEAR(R[5][0], 0.475, 1e-15);
  EXPECT_NEAR(R[6][0], 0.575, 1e-15);
  // z: k = 5: 0.1 (0 - 1 - 2 - 2.5 - 2) = -0.75, halved to -0.375; k = 6: -0.375 - 0.1 = -0.475.
  EXPECT_NEAR(R[4][2], -0.55, 1e-15);
  EXPECT_NEAR(R[5][2], -0.375, 1e-15);
  EXPECT_NEAR(R[6][2], -0.475, 1e-15);
  // y is never reset: 0.1 (0 + 1 + ... + 5).
  EXPECT_NEAR(R[6][1], 1.5, 1e-15);
}

TEST(ResetElement, GammaOneKeepsTheStateAndGammaMinusOneFlipsIt) {
  const ScriptedRun keep = RunScripted(0.0, 1.0);
  const ScriptedRun flip = RunScripted(0.0, -1.0);
  // The instants are the filter's, whatever gamma does to the state.
  EXPECT_EQ(keep.fired, kScriptedInstants);
  EXPECT_EQ(flip.fired, kScriptedInstants);
  EXPECT_EQ(keep.resets, 2);
  // gamma = 1: the plain integral of the errors before k, untouched by the instants.
  double sum_x = 0.0, sum_z = 0.0;
  for (std::size_t k = 0; k < keep.values.size(); ++k) {
    EXPECT_NEAR(keep.values[k][0], 0.1 * sum_x, 1e-15) << k;
    EXPECT_NEAR(keep.values[k][2], 0.1 * sum_z, 1e-15) << k;
    sum_x += ScriptedErrors()[k][0];
    sum_z += ScriptedErrors()[k][2];
  }
  // gamma = -1: x flips 0.55 -> -0.55 at k = 4, then -0.35, -0.25;
  // z flips -0.75 -> 0.75 at k = 5, then 0.65.
  const auto& R = flip.values;
  EXPECT_NEAR(R[4][0], -0.55, 1e-15);
  EXPECT_NEAR(R[5][0], -0.35, 1e-15);
  EXPECT_NEAR(R[6][0], -0.25, 1e-15);
  EXPECT_NEAR(R[5][2], 0.75, 1e-15);
  EXPECT_NEAR(R[6][2], 0.65, 1e-15);
  EXPECT_NEAR(R[6][1], 1.5, 1e-15);
}

TEST(ResetElement, ForeWithPartialResetFollowsTheRecurrence) {
  // pole = ln 2 / Ts makes a = 1/2 and b = Ts / (2 ln 2). With gamma = 0.5,
  // x: R = 0, b, 2.5 b, 3.75 b -> 1.875 b (k = 4), 2.9375 b, 2.46875 b;
  // z: R = 0, -b, -2.5 b, -3.75 b, -3.875 b -> -1.9375 b (k = 5), -1.96875 b.
  const double Ts = 0.1;
  const double pole = std::log(2.0) / Ts;
  const double b = Ts / (2.0 * std::log(2.0));
  const ResetElement law(ResetElementParams{.pole = pole, .gamma = 0.5, .window = 2}, Ts);
  EXPECT_NEAR(law.a(), 0.5, 1e-16);
  EXPECT_NEAR(law.b(), b, 1e-16);
  const ScriptedRun run = RunScripted(pole, 0.5);
  EXPECT_EQ(run.fired, kScriptedInstants);
  const std::vector<double> x = {0, 1, 2.5, 1.875, 2.9375, 2.46875};
  const std::vector<double> z = {0, -1, -2.5, -3.75, -1.9375, -1.96875};
  for (std::size_t k = 1; k < run.values.size(); ++k) {
    EXPECT_NEAR(run.values[k][0], x[k - 1] * b, 1e-15) << k;
    EXPECT_NEAR(run.values[k][2], z[k - 1] * b, 1e-15) << k;
  }
}

std::string ErrorOf(const ResetElementParams& p, double Ts = 0.01) {
  try {
    ResetElement law(p, Ts);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ResetElement, RejectsOutOfRangeParametersNamingKeyAndValue) {
  EXPECT_EQ(ErrorOf({.pole = -1.0, .gamma = 0.0, .window = 5}),
            "reset element: pole = -1 must be >= 0 and finite (1/s)");
  EXPECT_NE(ErrorOf({.pole = std::numeric_limits<double>::infinity()}).find("pole = inf"),
            std::string::npos);
  EXPECT_NE(ErrorOf({.pole = std::nan("")}).find("pole = nan"), std::string::npos);
  EXPECT_EQ(ErrorOf({.pole = 0.0, .gamma = 1.5}), "reset element: gamma = 1.5 must be in [-1, 1]");
  EXPECT_NE(ErrorOf({.pole = 0.0, .gamma = -1.01}).find("gamma = -1.01"), std::string::npos);
  EXPECT_NE(ErrorOf({.pole = 0.0, .gamma = std::nan("")}).find("gamma = nan"), std::string::npos);
  EXPECT_EQ(ErrorOf({.pole = 0.0, .gamma = 0.0, .window = 0}),
            "reset element: reset_filter_window = 0 must be >= 1");
  // Several faults are reported together.
  EXPECT_EQ(ErrorOf({.pole = -2.0, .gamma = 3.0, .window = 0}),
            "reset element: pole = -2 must be >= 0 and finite (1/s); gamma = 3 must be in [-1, 1]; "
            "reset_filter_window = 0 must be >= 1");
  EXPECT_EQ(ErrorOf({}, 0.0), "reset element: sample time = 0 must be > 0 and finite (s)");
  // The edges of the ranges are valid.
  EXPECT_EQ(ErrorOf({.pole = 0.0, .gamma = -1.0, .window = 1}), "");
  EXPECT_EQ(ErrorOf({.pole = 50.0, .gamma = 1.0, .window = 1}), "");
  std::string why;
  EXPECT_FALSE((ResetElementParams{.pole = -1.0}).IsValid(&why));
  EXPECT_EQ(why, "pole = -1 must be >= 0 and finite (1/s)");
  EXPECT_THROW(ResetIntegral(0, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
