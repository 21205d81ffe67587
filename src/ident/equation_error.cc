#include "cleggtune/ident/equation_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

namespace cleggtune {

bool SavitzkyGolayOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  if (order < 1 || order > 6) why << "derivative.order = " << order << " must be in 1..6; ";
  if (window < order + 2) why << "derivative.window = " << window << " must be >= order + 2 = " << order + 2 << "; ";
  std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}

SmoothedValue LocalPolynomialFit(const std::vector<double>& t, const std::vector<double>& y,
                                 double tau, std::ptrdiff_t first, int window, int order) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(t.size());
  window = static_cast<int>(std::min<std::ptrdiff_t>(window, n));
  order = std::min(order, window - 1);
  first = std::clamp<std::ptrdiff_t>(first, 0, n - window);
  // Scaled abscissa s = (t - tau) / half_span keeps the Vandermonde matrix
  // well conditioned whatever the time unit and spacing.
  const double half_span = 0.5 * (t[first + window - 1] - t[first]);
  Eigen::MatrixXd A(window, order + 1);
  Eigen::VectorXd b(window);
  for (int i = 0; i < window; ++i) {
    const double s = (t[first + i] - tau) / half_span;
    double p = 1.0;
    for (int j = 0; j <= order; ++j) {
      A(i, j) = p;
      p *= s;
    }
    b[i] = y[first + i];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  return {c[0], c[1] / half_span};
}

void EquationErrorData::Append(const EquationErrorData& o) {
  auto add = [](std::vector<double>& a, const std::vector<double>& b) { a.insert(a.end(), b.begin(), b.end()); };
  add(u, o.u);
  add(omega, o.omega);
  add(udot, o.udot);
  add(omegadot, o.omegadot);
  add(u_ref, o.u_ref);
  add(omega_ref, o.omega_ref);
}

EquationErrorData EquationErrorDataFromLog(const PlatformLog& log, std::size_t count,
                                           InputHold hold, const SavitzkyGolayOptions& sg) {
  EquationErrorData d;
  count = std::min(count, log.size());
  if (count < 2) return d;
  // The fit uses only the first `count` samples, so that the validation part
  // stays unseen.
  const std::vector<double> t(log.t.begin(), log.t.begin() + count);
  const std::vector<double> u(log.u.begin(), log.u.begin() + count);
  const std::vector<double> w(log.omega.begin(), log.omega.begin() + count);
  std::size_t hint = 0;
  for (std::size_t k = 0; k + 1 < count; ++k) {
    const double tau = 0.5 * (t[k] + t[k + 1]);
    const std::ptrdiff_t first = static_cast<std::ptrdiff_t>(k) + 1 - sg.window / 2;
    const SmoothedValue su = LocalPolynomialFit(t, u, tau, first, sg.window, sg.order);
    const SmoothedValue sw = LocalPolynomialFit(t, w, tau, first, sg.window, sg.order);
    d.u.push_back(su.value);
    d.udot.push_back(su.derivative);
    d.omega.push_back(sw.value);
    d.omegadot.push_back(sw.derivative);
    // The input at the midpoint as the hold reconstructs it from the
    // commands' own stamps (for a single-rate log: u_ref[k] with the
    // zero-order hold, the mean of u_ref[k] and u_ref[k+1] with the linear).
    const std::array<double, 2> input = CommandAt(log.command, tau, hold, &hint);
    d.u_ref.push_back(input[0]);
    d.omega_ref.push_back(input[1]);
  }
  return d;
}

namespace {

// Least squares b ~ A x with some entries of x fixed; returns x, the scaled
// condition number and the RMS residual.
void SolveEquation(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const bool fixed[3],
                   const double fixed_value[3], const char* equation, double x[3],
                   double* condition, double* rms) {
  Eigen::VectorXd rhs = b;
  std::vector<int> free;
  for (int j = 0; j < 3; ++j) {
    if (fixed[j]) {
      rhs -= A.col(j) * fixed_value[j];
      x[j] = fixed_value[j];
    } else {
      free.push_back(j);
    }
  }
  const int p = static_cast<int>(free.size());
  if (A.rows() < p) {
    std::ostringstream why;
    why << "equation error (" << equation << "): " << A.rows() << " rows for " << p << " parameters";
    throw std::invalid_argument(why.str());
  }
  *condition = 1.0;
  if (p > 0) {
    Eigen::MatrixXd As(A.rows(), p);
    Eigen::VectorXd scale(p);
    for (int j = 0; j < p; ++j) {
      const double norm = A.col(free[j]).norm();
      scale[j] = norm > 0 ? 1.0 / norm : 1.0;
      As.col(j) = A.col(free[j]) * scale[j];
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(As, Eigen::ComputeThinU | Eigen::ComputeThinV);
    svd.setThreshold(1e-12);
    const Eigen::VectorXd s = svd.singularValues();
    *condition = s[p - 1] > 0 ? s[0] / s[p - 1] : std::numeric_limits<double>::infinity();
    const Eigen::VectorXd z = svd.solve(rhs);
    for (int j = 0; j < p; ++j) x[free[j]] = z[j] * scale[j];
  }
  Eigen::VectorXd xv(3);
  xv << x[0], x[1], x[2];
  *rms = A.rows() > 0 ? std::sqrt((A * xv - b).squaredNorm() / A.rows()) : 0.0;
}

}  // namespace

EquationErrorResult FitEquationError(const EquationErrorData& d, const std::array<bool, 6>& fixed,
                                     const std::array<double, 6>& fixed_value) {
  const Eigen::Index n = static_cast<Eigen::Index>(d.size());
  EquationErrorResult r;
  r.rows = d.size();
  // u_ref = B1 udot - B3 omega^2 + B4 u        columns for [B1, B3, B4]
  Eigen::MatrixXd Au(n, 3);
  Eigen::VectorXd bu(n);
  // omega_ref = B2 omegadot + B5 u omega + B6 omega   columns for [B2, B5, B6]
  Eigen::MatrixXd Aw(n, 3);
  Eigen::VectorXd bw(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Au(k, 0) = d.udot[k];
    Au(k, 1) = -d.omega[k] * d.omega[k];
    Au(k, 2) = d.u[k];
    bu[k] = d.u_ref[k];
    Aw(k, 0) = d.omegadot[k];
    Aw(k, 1) = d.u[k] * d.omega[k];
    Aw(k, 2) = d.omega[k];
    bw[k] = d.omega_ref[k];
  }
  const int iu[3] = {0, 2, 3}, iw[3] = {1, 4, 5};
  bool fu[3], fw[3];
  double vu[3], vw[3], xu[3], xw[3];
  for (int j = 0; j < 3; ++j) {
    fu[j] = fixed[iu[j]];
    vu[j] = fixed_value[iu[j]];
    fw[j] = fixed[iw[j]];
    vw[j] = fixed_value[iw[j]];
  }
  SolveEquation(Au, bu, fu, vu, "u equation", xu, &r.condition_u, &r.rms_residual_u);
  SolveEquation(Aw, bw, fw, vw, "omega equation", xw, &r.condition_omega, &r.rms_residual_omega);
  for (int j = 0; j < 3; ++j) {
    r.B[iu[j]] = xu[j];
    r.B[iw[j]] = xw[j];
  }
  return r;
}

}  // namespace cleggtune
