// Equation-error least squares: the starting point of the identification.
//
// Eq. 9 multiplied through by B1 and B2 is linear in B (SPEC §6):
//   u_ref     = B1 udot     - B3 omega^2 + B4 u
//   omega_ref = B2 omegadot + B5 u omega + B6 omega
// so, with derivatives estimated from the measured velocities, B follows
// from two small linear least-squares problems (one per equation; they share
// no parameter). The derivative estimates are noisy and smoothed, so this
// start is biased; the output-error fit removes that bias.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

// Savitzky-Golay differentiator for arbitrary sample spacing: a least-squares
// polynomial of degree `order` through the `window` samples nearest to the
// evaluation time (shifted inward at the ends of the log), evaluated with its
// first derivative at that time. On a uniform grid and at a sample this is
// the classic Savitzky-Golay filter.
struct SavitzkyGolayOptions {
  int window = 10;  // samples (>= order + 2); even: symmetric about interval midpoints
  int order = 2;
  bool IsValid(std::string* error) const;
};

struct SmoothedValue {
  double value = 0.0;
  double derivative = 0.0;
};

// Local fit around time `tau`, using the window of samples that starts at
// `first` (clamped so that it lies inside [0, t.size())).
SmoothedValue LocalPolynomialFit(const std::vector<double>& t, const std::vector<double>& y,
                                 double tau, std::ptrdiff_t first, int window, int order);

// Regression data of the two equations, one row per evaluation time.
struct EquationErrorData {
  std::vector<double> u, omega;          // states at the evaluation times
  std::vector<double> udot, omegadot;    // their time derivatives
  std::vector<double> u_ref, omega_ref;  // inputs at the same times
  void Append(const EquationErrorData& other);
  std::size_t size() const { return u.size(); }
};

// Builds the regression data from the first `count` measurements of a log.
// The rows are taken at the midpoints of the measurement intervals (state
// and derivative from the smoothing fit of the measurements there), with the
// input the hold gives at that instant from the commands' own stamps: for a
// single-rate log u_ref[k] (zero-order hold) or the mean of u_ref[k] and
// u_ref[k+1] (linear).
EquationErrorData EquationErrorDataFromLog(const PlatformLog& log, std::size_t count,
                                           InputHold hold, const SavitzkyGolayOptions& sg);

struct EquationErrorResult {
  std::array<double, 6> B{};
  // Condition number of each column-scaled regressor matrix (u and omega
  // equation); a huge value means the data cannot separate the terms.
  double condition_u = 0.0, condition_omega = 0.0;
  double rms_residual_u = 0.0, rms_residual_omega = 0.0;  // of the two equations (m/s, rad/s)
  std::size_t rows = 0;
};

// Least squares of both equations. Parameters with fixed[i] take fixed_value[i]
// and move to the left-hand side. Rank deficiency gives the minimum-norm
// solution of the scaled problem (no exception; see the condition numbers).
// Throws std::invalid_argument if there are fewer rows than free parameters
// of an equation.
EquationErrorResult FitEquationError(const EquationErrorData& data,
                                     const std::array<bool, 6>& fixed = {},
                                     const std::array<double, 6>& fixed_value = {});

}  // namespace cleggtune
