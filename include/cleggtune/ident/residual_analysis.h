// Residual analysis of an identified model, as system-identification users
// know it from MATLAB's `resid` (Ljung, System Identification, 2nd ed.,
// §16.6): if the model is right and the noise is white measurement noise,
// the output-error residuals e = y - yhat are
//   - white: their normalised autocorrelation r_e(tau) = R_e(tau) / R_e(0),
//     tau = 1..M, stays within +-z / sqrt(N) (z = 2.576 for 99 %), and the
//     portmanteau statistic Q = N sum_{tau=1..M} r_e(tau)^2 stays below the
//     99 % quantile of chi^2(M);
//   - independent of the inputs: the normalised cross-correlation
//     r_eu(tau) = R_eu(tau) / sqrt(R_e(0) R_u(0)), tau = -M..M (positive
//     tau: the input leads), stays within +-z sqrt(P / N), where
//     P = sum_{k=-M..M} r_e(k) r_u(k) accounts for the colour of both
//     (P = 1 when e is white).
// R(tau) = (1/N) sum_t a(t + tau) b(t) is summed within each log (never
// across the boundary between two logs) and pooled over the logs; N is the
// total number of residuals. Lags are in samples of the measurement grid.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace cleggtune {

inline constexpr double kResidualConfidence = 0.99;
inline constexpr double kZ99 = 2.5758293035489004;  // two-sided 99 % normal quantile

struct CorrelationCurve {
  std::string name;       // "e_u", "e_u x u_ref", ...
  std::vector<int> lags;  // 0..M (autocorrelation) or -M..M (cross)
  std::vector<double> r;  // normalised correlation at each lag
  double bound = 0.0;     // 99 % bound on |r|
  int outside = 0;        // lags beyond the bound (lag 0 excluded for an autocorrelation)
  double statistic = 0.0; // autocorrelation: Q; cross: lags outside
  double limit = 0.0;     // autocorrelation: chi^2_0.99(M); cross: AllowedOutside
  bool pass = true;       // white / independent at 99 %
  // Cross-correlations only: the joint test of all 2M+1 lags, S = N r^T T^+ r
  // with T the lags' covariance under independence (Bartlett:
  // T_jk = sum_m r_e(m) r_u(m + k - j), m = -M..M), chi^2 with `joint_dof`
  // (the rank of T kept: eigenvalues above 1e-2 of the largest) degrees of
  // freedom. Unlike the count of lags beyond the band it does not take the
  // clustered exceedances of a slowly varying input for many independent ones.
  double joint_statistic = 0.0;
  int joint_dof = 0;
  double joint_limit = 0.0;  // chi^2 quantile 1 - 0.01/4 of joint_dof (family-wise 1 % over the 4 pairs)
  bool joint_pass = true;
};

// One log's part: residuals of both outputs and the inputs at the same
// samples (the held commands at the measurement stamps).
struct ResidualSegment {
  std::vector<double> e_u, e_omega;
  std::vector<double> u_ref, omega_ref;
};

struct ResidualAnalysis {
  bool computed = false;
  std::size_t samples = 0;
  int max_lag = 0;
  double sample_interval = 0.0;  // s, median, to read lags as times
  std::array<CorrelationCurve, 2> autocorrelation;   // e_u, e_omega
  std::array<std::array<CorrelationCurve, 2>, 2> cross;  // [output][input]: e_u x u_ref, e_u x omega_ref, ...
  bool white = false;        // both autocorrelations pass
  bool independent = false;  // all four cross-correlations pass (the lag count)
  bool independent_joint = false;  // all four pass the joint test (the acceptance rule uses it)
  std::string verdict;       // one sentence for the report
};

// Upper 99 % quantile of chi^2 with `dof` degrees of freedom (Wilson-Hilferty,
// relative error < 0.5 % for dof >= 5).
double ChiSquare99(int dof);
// Upper quantile of chi^2(dof) at the one-sided normal quantile z (z = 2.326:
// 99 %), Wilson-Hilferty.
double ChiSquareQuantile(int dof, double z);
// One-sided normal quantile of 1 - 0.01 / 4: the joint cross-correlation
// tests of the four output-input pairs hold a family-wise 1 % (Bonferroni).
inline constexpr double kZJointFamily99 = 2.8070337683438042;

// Normalised correlation of a with b at lags -max_lag..max_lag (or
// 0..max_lag when `one_sided`), pooled over the segments; returns R(0) of a
// and b in *power_a / *power_b.
std::vector<double> PooledCorrelation(const std::vector<const std::vector<double>*>& a,
                                      const std::vector<const std::vector<double>*>& b, int max_lag,
                                      bool one_sided);

// Lags beyond the 99 % bound that `lags` independent lags of an unrelated
// pair exceed with at most 1 % probability (binomial(lags, 0.01) upper 1 %
// point: 3 for 51 lags).
int AllowedOutside(int lags);

// The analysis with lags up to `max_lag` (reduced to N / 4 on short data).
// An autocorrelation passes (white) when Q < chi^2_0.99(M); a
// cross-correlation passes (independent) when at most AllowedOutside(2M+1)
// lags are beyond its bound.
ResidualAnalysis AnalyseResiduals(const std::vector<ResidualSegment>& segments, int max_lag,
                                  double sample_interval);

}  // namespace cleggtune
