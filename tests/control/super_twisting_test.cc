#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "cleggtune/control/super_twisting.h"

namespace cleggtune {
namespace {

TEST(SuperTwisting, FollowsAHandComputedSequenceThroughDeltaAndZero) {
  // k1 = 2, k2 = 3, delta = 0.5, Ts = 0.25 (Ts k2 = 0.75); every number
  // below is a dyadic fraction, so the arithmetic is exact.
  //  k   s        s/delta  sat     sqrt|s|  w = 2 sqrt|s| sat + v_k   v_{k+1} = v_k + 0.75 sat
  //  0   1        2        1       1        2 + 0         = 2         0.75
  //  1   0.25     0.5      0.5     0.5      0.5 + 0.75    = 1.25      1.125
  //  2   0        0        0       0        0 + 1.125     = 1.125     1.125
  //  3  -0.0625  -0.125   -0.125   0.25    -0.0625 + 1.125 = 1.0625   1.03125
  //  4  -4       -8       -1       2       -4 + 1.03125   = -2.96875  0.28125
  //  5   0.5625   1.125    1       0.75     1.5 + 0.28125 = 1.78125   1.03125
  const SuperTwisting sta(SuperTwistingParams{.k1 = 2.0, .k2 = 3.0, .delta = 0.5}, 0.25);
  SuperTwistingState st = sta.MakeState();
  EXPECT_EQ(st.v, TaskVector::Zero());
  const std::vector<double> s = {1.0, 0.25, 0.0, -0.0625, -4.0, 0.5625};
  const std::vector<double> w = {2.0, 1.25, 1.125, 1.0625, -2.96875, 1.78125};
  const std::vector<double> v = {0.75, 1.125, 1.125, 1.03125, 0.28125, 1.03125};
  for (std::size_t k = 0; k < s.size(); ++k) {
    // Axis y sees the mirrored surface (the law is odd), axis z stays at zero.
    const TaskVector wk = sta.Step(st, TaskVector(s[k], -s[k], 0.0));
    EXPECT_EQ(wk[0], w[k]) << k;
    EXPECT_EQ(wk[1], -w[k]) << k;
    EXPECT_EQ(wk[2], 0.0) << k;
    EXPECT_EQ(st.v[0], v[k]) << k;
    EXPECT_EQ(st.v[1], -v[k]) << k;
    EXPECT_EQ(st.v[2], 0.0) << k;
  }
}

TEST(SuperTwisting, IntegralTermIsTheEulerSumOfTheSaturatedSurface) {
  // v is never reset: after n samples v = Ts k2 sum_{k<n} sat(s_k / delta).
  const double Ts = 0.01, k2 = 0.7, delta = 0.3;
  const SuperTwisting sta(SuperTwistingParams{.k1 = 1.2, .k2 = k2, .delta = delta}, Ts);
  SuperTwistingState st = sta.MakeState();
  double sum = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double sk = 0.5 * std::sin(0.013 * k) + 0.2 * std::cos(0.1 * k);
    const double sat = std::clamp(sk / delta, -1.0, 1.0);
    const TaskVector w = sta.Step(st, TaskVector(sk, 0.0, 0.0));
    EXPECT_NEAR(w[0], 1.2 * std::sqrt(std::abs(sk)) * sat + Ts * k2 * sum, 1e-12) << k;
    sum += sat;
  }
  EXPECT_NEAR(st.v[0], Ts * k2 * sum, 1e-12);
}

TEST(SuperTwisting, NanSurfacePropagatesToTheOutput) {
  const SuperTwisting sta(SuperTwistingParams{}, 0.01);
  SuperTwistingState st = sta.MakeState();
  const TaskVector w = sta.Step(st, TaskVector(std::nan(""), 0.1, -0.1));
  EXPECT_TRUE(std::isnan(w[0]));
  EXPECT_TRUE(std::isnan(st.v[0]));
  EXPECT_TRUE(std::isfinite(w[1]) && std::isfinite(w[2]));
}

// The law on its own, away from the robot: per axis the plant s' = -w + rho(t)
// (the robot's surface obeys this with U_C cancelling the nominal part:
// s' = e' + lambda1 e = -w + disturbance). With w held over each step and rho
// known in closed form, the plant is integrated exactly:
//   s_{k+1} = s_k - h w_k + int_{t_k}^{t_k + h} rho dt.
// The perturbations have |rho'| <= 0.9 <= L = 1, and do not vanish, so the
// integral term v must learn rho to keep s at 0.
struct Perturbation {
  double offset, amplitude, frequency, phase;  // rho = offset + amplitude sin(frequency t + phase)
  double operator()(double t) const { return offset + amplitude * std::sin(frequency * t + phase); }
  double Integral(double t0, double t1) const {
    return offset * (t1 - t0) +
           amplitude / frequency * (std::cos(frequency * t0 + phase) - std::cos(frequency * t1 + phase));
  }
};

const Perturbation kRho[2] = {{0.5, 0.6, 1.5, 0.0}, {-0.3, 0.9, 1.0, std::numbers::pi / 2}};
const double kS0[2] = {1.0, -0.5};
const double kL = 1.0;

struct StaRun {
  double sup_s = 0.0;      // max |s_k| for t_k >= t_from
  double sup_ds = 0.0;     // max |s_{k+1} - s_k| / h for t_k >= t_from
  double sup_v_err = 0.0;  // max |v_k - rho(t_k)| for t_k >= t_from
  double last_outside = 0.0;  // last t_k with |s_k| above the band (either axis)
  bool axis_z_stayed_zero = true;
};

StaRun RunSta(const SuperTwistingParams& p, double h, double t_from, double t_end, double band) {
  const SuperTwisting sta(p, h);
  SuperTwistingState st = sta.MakeState();
  TaskVector s(kS0[0], kS0[1], 0.0);
  StaRun run;
  const long n = std::lround(t_end / h);
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    const TaskVector v_k = st.v;
    const TaskVector w = sta.Step(st, s);
    TaskVector next = s - h * w;
    for (int i = 0; i < 2; ++i) next[i] += kRho[i].Integral(t, t + h);
    for (int i = 0; i < 2; ++i) {
      if (std::abs(s[i]) > band) run.last_outside = t;
      if (t >= t_from) {
        run.sup_s = std::max(run.sup_s, std::abs(s[i]));
        run.sup_ds = std::max(run.sup_ds, std::abs(next[i] - s[i]) / h);
        run.sup_v_err = std::max(run.sup_v_err, std::abs(v_k[i] - kRho[i](t)));
      }
    }
    if (next[2] != 0.0 || w[2] != 0.0) run.axis_z_stayed_zero = false;
    s = next;
  }
  return run;
}

// Convergence-time bound for the continuous super-twisting loop (Moreno and
// Osorio's quadratic Lyapunov function): with xi = (|s|^1/2 sign s, z),
// z = rho - v, the loop is s' = -k1 |s|^1/2 sign s + z, z' = -k2 sign s + rho',
// and for s != 0, xi' = (A xi + B r) / |xi1| with A = [-k1/2 1/2; -k2 0],
// B = (0, 1), r = |xi1| rho', |r| <= L |xi1|. For V = xi' P xi (P > 0),
//   V' <= (xi' (A'P + PA) xi + 2 xi' P B r + L^2 xi1^2 - r^2) / |xi1|
//      <= xi' N xi / |xi1|,   N = A'P + PA + L^2 C'C + P B B' P,  C = (1, 0)
// (maximising over r). If eps = -lambda_max(N) > 0 then, with |xi1| <= |xi|,
// V' <= -eps |xi| <= -eps sqrt(V / lambda_max(P)), and V reaches 0 (s = s' = 0)
// by T = 2 sqrt(lambda_max(P) V(0)) / eps. P is a certificate found offline
// for these gains; the test re-checks it.
struct LyapunovBound {
  double eps;
  double time;
};

LyapunovBound ConvergenceBound(double k1, double k2, double L, const Eigen::Matrix2d& P,
                               const std::vector<Eigen::Vector2d>& xi0) {
  Eigen::Matrix2d A;
  A << -k1 / 2, 0.5, -k2, 0.0;
  const Eigen::Vector2d PB = P.col(1);
  Eigen::Matrix2d N = A.transpose() * P + P * A + PB * PB.transpose();
  N(0, 0) += L * L;
  const double eps = -Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(N).eigenvalues().maxCoeff();
  const double p_max = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P).eigenvalues().maxCoeff();
  double v0 = 0.0;
  for (const auto& x : xi0) v0 = std::max(v0, x.dot(P * x));
  return {eps, 2.0 * std::sqrt(p_max * v0) / eps};
}

TEST(SuperTwisting, DrivesThePerturbedSurfaceToZeroInFiniteTime) {
  const double k1 = 4.0, k2 = 3.0;  // k1 = 4 sqrt(L), k2 = 3 L
  Eigen::Matrix2d P;
  P << 0.87, -0.35, -0.35, 0.34;
  ASSERT_GT(P.determinant(), 0.0);
  std::vector<Eigen::Vector2d> xi0;
  for (int i = 0; i < 2; ++i) {
    xi0.emplace_back(std::copysign(std::sqrt(std::abs(kS0[i])), kS0[i]), kRho[i](0.0));  // v_0 = 0
  }
  const LyapunovBound bound = ConvergenceBound(k1, k2, kL, P, xi0);
  ASSERT_GT(bound.eps, 0.0) << "P does not certify k1 = 4, k2 = 3 for L = 1";
  // The bound in seconds (axis y's start dominates; the same formula
  // evaluated offline gives 6.80 s for x and 8.0816 s for y).
  EXPECT_NEAR(bound.time, 8.0816, 1e-4);
  // The sampled law's accuracy in sliding is |s| = O(h^2), |s'| = O(h)
  // (Levant). The band's scale C = k1^2 + k2 + L (m/s^2) is where explicit
  // Euler on the sqrt term overshoots (|s| ~ k1^2 h^2 / 4) plus what v's ramp
  // of k2 h per step and rho's drift of L h per step leave over one step.
  const double C = k1 * k1 + k2 + kL;
  const double t_end = bound.time + 10.0;
  const SuperTwistingParams p{.k1 = k1, .k2 = k2, .delta = 1e-12};  // near-discontinuous
  std::vector<StaRun> runs;
  const std::vector<double> steps = {1e-3, 5e-4, 2.5e-4, 1.25e-4};
  for (double h : steps) {
    const StaRun run = RunSta(p, h, bound.time, t_end, C * h * h);
    // In the band by the bound's time and stays there for 10 s more, with
    // the perturbation acting throughout.
    EXPECT_LT(run.last_outside, bound.time) << "h = " << h;
    EXPECT_LE(run.sup_s, C * h * h) << "h = " << h;
    EXPECT_LE(run.sup_ds, C * h) << "h = " << h;
    // In sliding, w = v + O(h): v has learnt the perturbation (the
    // equivalent control).
    EXPECT_LE(run.sup_v_err, C * h) << "h = " << h;
    EXPECT_TRUE(run.axis_z_stayed_zero);
    runs.push_back(run);
  }
  // Orders: the least-squares slope of log sup|s| (log sup|s'|) against
  // log h over the 8x range of steps is 2 (1). The sup over the chattering
  // depends on where the samples fall, which moves sup/h^2 by about +-5 %
  // between steps (5.2 to 5.6 here); over a factor 8 in h that is worth
  // +-0.05 in the slope, and a lower order would be off by 1.
  const auto slope = [&](double StaRun::*field) {
    double mx = 0, my = 0;
    for (std::size_t j = 0; j < steps.size(); ++j) {
      mx += std::log(steps[j]) / steps.size();
      my += std::log(runs[j].*field) / steps.size();
    }
    double sxy = 0, sxx = 0;
    for (std::size_t j = 0; j < steps.size(); ++j) {
      sxy += (std::log(steps[j]) - mx) * (std::log(runs[j].*field) - my);
      sxx += (std::log(steps[j]) - mx) * (std::log(steps[j]) - mx);
    }
    return sxy / sxx;
  };
  EXPECT_NEAR(slope(&StaRun::sup_s), 2.0, 0.1);
  EXPECT_NEAR(slope(&StaRun::sup_ds), 1.0, 0.1);
}

TEST(SuperTwisting, WithoutTheIntegralTermThePerturbationIsNotRejected) {
  // k2 = 0 leaves w = k1 sqrt|s| sign s: s settles where k1 sqrt|s| balances
  // rho, |s| ~ (rho / k1)^2, orders of magnitude outside the h^2 band. On
  // axis x rho >= 0.5 - 0.6 = -0.1 and averages 0.5: |s| reaches (0.5/4)^2
  // and more.
  const double h = 1e-3;
  const StaRun run = RunSta(SuperTwistingParams{.k1 = 4.0, .k2 = 0.0, .delta = 1e-12}, h, 7.0, 17.0,
                            20.0 * h * h);
  EXPECT_GT(run.sup_s, 1000 * 20.0 * h * h);
  EXPECT_GT(run.sup_s, std::pow(0.5 / 4.0, 2));
  EXPECT_GT(run.last_outside, 16.9);
}

std::string ErrorOf(const SuperTwistingParams& p, double Ts = 0.01) {
  try {
    SuperTwisting sta(p, Ts);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SuperTwisting, RejectsOutOfRangeGainsNamingKeyAndValue) {
  EXPECT_EQ(ErrorOf({.k1 = 0.0}), "super-twisting: k1 = 0 must be > 0 and finite (m^1/2/s)");
  EXPECT_EQ(ErrorOf({.k1 = -1.5}), "super-twisting: k1 = -1.5 must be > 0 and finite (m^1/2/s)");
  EXPECT_NE(ErrorOf({.k1 = std::nan("")}).find("k1 = nan"), std::string::npos);
  EXPECT_EQ(ErrorOf({.k1 = 1.0, .k2 = -0.1}),
            "super-twisting: k2 = -0.1 must be >= 0 and finite (m/s^2)");
  EXPECT_NE(ErrorOf({.k1 = 1.0, .k2 = std::numeric_limits<double>::infinity()}).find("k2 = inf"),
            std::string::npos);
  EXPECT_EQ(ErrorOf({.k1 = 1.0, .k2 = 0.5, .delta = 0.0}),
            "super-twisting: delta = 0 must be > 0 and finite (m)");
  EXPECT_EQ(ErrorOf({.k1 = -1.0, .k2 = -1.0, .delta = -1.0}),
            "super-twisting: k1 = -1 must be > 0 and finite (m^1/2/s); k2 = -1 must be >= 0 and "
            "finite (m/s^2); delta = -1 must be > 0 and finite (m)");
  EXPECT_EQ(ErrorOf({}, -0.01), "super-twisting: sample time = -0.01 must be > 0 and finite (s)");
  EXPECT_EQ(ErrorOf({.k1 = 1e-9, .k2 = 0.0, .delta = 1e-12}), "");  // k2 = 0 is allowed
  std::string why;
  EXPECT_FALSE((SuperTwistingParams{.k1 = 0.0}).IsValid(&why));
  EXPECT_EQ(why, "k1 = 0 must be > 0 and finite (m^1/2/s)");
}

}  // namespace
}  // namespace cleggtune
