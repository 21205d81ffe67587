#include "cleggtune/ident/residual_analysis.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

namespace cleggtune {

double ChiSquare99(int dof) {
  // z = 2.326 is the one-sided 99 % point.
  return ChiSquareQuantile(dof, 2.3263478740408408);
}

double ChiSquareQuantile(int dof, double z) {
  // Wilson & Hilferty (1931): (X / k)^(1/3) is ~ normal with mean
  // 1 - 2 / (9k) and variance 2 / (9k).
  const double k = std::max(1, dof);
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

int AllowedOutside(int lags) {
  // Smallest c with P(X > c) <= 0.01 for X ~ binomial(lags, 0.01).
  const double p = 0.01;
  double pmf = std::pow(1.0 - p, lags);  // P(X = 0)
  double cdf = pmf;
  int c = 0;
  while (1.0 - cdf > 0.01 && c < lags) {
    pmf *= static_cast<double>(lags - c) / (c + 1) * p / (1.0 - p);
    ++c;
    cdf += pmf;
  }
  return c;
}

namespace {

double MeanOf(const std::vector<const std::vector<double>*>& segments) {
  double s = 0.0;
  std::size_t n = 0;
  for (const auto* v : segments) {
    for (double x : *v) s += x;
    n += v->size();
  }
  return n ? s / n : 0.0;
}

// Sum over segments of sum_t a(t + lag) b(t) (means removed), and N.
double LaggedSum(const std::vector<const std::vector<double>*>& a, double mean_a,
                 const std::vector<const std::vector<double>*>& b, double mean_b, int lag) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::vector<double>& x = *a[i];
    const std::vector<double>& y = *b[i];
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(std::min(x.size(), y.size()));
    for (std::ptrdiff_t t = std::max<std::ptrdiff_t>(0, -lag); t < n && t + lag < n; ++t) {
      s += (x[t + lag] - mean_a) * (y[t] - mean_b);
    }
  }
  return s;
}

std::string Fmt(double v, int digits = 3) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

std::vector<double> PooledCorrelation(const std::vector<const std::vector<double>*>& a,
                                      const std::vector<const std::vector<double>*>& b, int max_lag,
                                      bool one_sided) {
  const double ma = MeanOf(a), mb = MeanOf(b);
  const double ra = LaggedSum(a, ma, a, ma, 0), rb = LaggedSum(b, mb, b, mb, 0);
  const double norm = std::sqrt(ra * rb);
  std::vector<double> r;
  for (int lag = one_sided ? 0 : -max_lag; lag <= max_lag; ++lag) {
    r.push_back(norm > 0 ? LaggedSum(a, ma, b, mb, lag) / norm : 0.0);
  }
  return r;
}

ResidualAnalysis AnalyseResiduals(const std::vector<ResidualSegment>& segments, int max_lag,
                                  double sample_interval) {
  ResidualAnalysis out;
  std::size_t n = 0;
  for (const auto& s : segments) n += s.e_u.size();
  out.samples = n;
  out.sample_interval = sample_interval;
  max_lag = std::min<int>(max_lag, static_cast<int>(n / 4));
  if (max_lag < 1) {
    out.verdict = "too few residuals for a residual analysis";
    return out;
  }
  out.max_lag = max_lag;
  out.computed = true;
  std::vector<const std::vector<double>*> e[2], in[2];
  for (const auto& s : segments) {
    e[0].push_back(&s.e_u);
    e[1].push_back(&s.e_omega);
    in[0].push_back(&s.u_ref);
    in[1].push_back(&s.omega_ref);
  }
  const char* out_names[2] = {"e_u", "e_omega"};
  const char* in_names[2] = {"u_ref", "omega_ref"};
  const double sqrt_n = std::sqrt(static_cast<double>(n));
  std::array<std::vector<double>, 2> r_e, r_in_full;
  out.white = true;
  out.independent = true;
  for (int y = 0; y < 2; ++y) {
    CorrelationCurve& c = out.autocorrelation[y];
    c.name = out_names[y];
    c.r = PooledCorrelation(e[y], e[y], max_lag, /*one_sided=*/true);
    for (int lag = 0; lag <= max_lag; ++lag) c.lags.push_back(lag);
    c.bound = kZ99 / sqrt_n;
    c.statistic = 0.0;
    for (int lag = 1; lag <= max_lag; ++lag) {
      c.statistic += c.r[lag] * c.r[lag];
      c.outside += std::abs(c.r[lag]) > c.bound;
    }
    c.statistic *= static_cast<double>(n);
    c.limit = ChiSquare99(max_lag);
    c.pass = c.statistic < c.limit;
    out.white = out.white && c.pass;
    r_e[y] = PooledCorrelation(e[y], e[y], max_lag, /*one_sided=*/false);
  }
  for (int u = 0; u < 2; ++u) r_in_full[u] = PooledCorrelation(in[u], in[u], max_lag, /*one_sided=*/false);
  // The inputs' autocorrelation up to 3M for the joint test's covariance.
  std::array<std::vector<double>, 2> r_in_long;
  const int long_lag = std::min<int>(3 * max_lag, static_cast<int>(n) - 1);
  for (int u = 0; u < 2; ++u) r_in_long[u] = PooledCorrelation(in[u], in[u], long_lag, /*one_sided=*/true);
  out.independent_joint = true;
  const int allowed = AllowedOutside(2 * max_lag + 1);
  for (int y = 0; y < 2; ++y) {
    for (int u = 0; u < 2; ++u) {
      CorrelationCurve& c = out.cross[y][u];
      c.name = std::string(out_names[y]) + " x " + in_names[u];
      c.r = PooledCorrelation(e[y], in[u], max_lag, /*one_sided=*/false);
      for (int lag = -max_lag; lag <= max_lag; ++lag) c.lags.push_back(lag);
      double p = 0.0;
      for (std::size_t k = 0; k < r_e[y].size(); ++k) p += r_e[y][k] * r_in_full[u][k];
      c.bound = kZ99 * std::sqrt(std::max(p, 0.0) / static_cast<double>(n));
      for (double r : c.r) c.outside += std::abs(r) > c.bound;
      c.statistic = c.outside;
      c.limit = allowed;
      c.pass = c.outside <= allowed;
      out.independent = out.independent && c.pass;
      // The joint test: T_jk = sum_m r_e(m) r_u(m + k - j).
      const int L = 2 * max_lag + 1;
      auto ru = [&](int lag) {
        lag = std::abs(lag);
        return lag < static_cast<int>(r_in_long[u].size()) ? r_in_long[u][static_cast<std::size_t>(lag)] : 0.0;
      };
      Eigen::MatrixXd T(L, L);
      for (int j = 0; j < L; ++j) {
        for (int k = 0; k < L; ++k) {
          double t = 0.0;
          for (int m = -max_lag; m <= max_lag; ++m) t += r_e[y][static_cast<std::size_t>(m + max_lag)] * ru(m + k - j);
          T(j, k) = t;
        }
      }
      T = (0.5 * (T + T.transpose())).eval();
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T);
      const Eigen::VectorXd lambda = eig.eigenvalues();
      const double lmax = lambda.maxCoeff();
      const Eigen::VectorXd rv = Eigen::Map<const Eigen::VectorXd>(c.r.data(), L);
      const Eigen::VectorXd proj = eig.eigenvectors().transpose() * rv;
      double s = 0.0;
      int dof = 0;
      for (int k = 0; k < L; ++k) {
        if (!(lambda[k] > 1e-2 * lmax)) continue;
        s += proj[k] * proj[k] / lambda[k];
        ++dof;
      }
      c.joint_statistic = static_cast<double>(n) * s;
      c.joint_dof = dof;
      c.joint_limit = ChiSquareQuantile(std::max(dof, 1), kZJointFamily99);
      c.joint_pass = dof == 0 || c.joint_statistic < c.joint_limit;
      out.independent_joint = out.independent_joint && c.joint_pass;
    }
  }
  std::ostringstream v;
  v << "residuals " << (out.white ? "white" : "NOT white") << " (Q = " << Fmt(out.autocorrelation[0].statistic)
    << " for u, " << Fmt(out.autocorrelation[1].statistic) << " for omega; 99 % limit " << Fmt(out.autocorrelation[0].limit)
    << " with " << max_lag << " lags) and " << (out.independent ? "independent of" : "CORRELATED with")
    << " the inputs (lags beyond the 99 % bound:";
  for (int y = 0; y < 2; ++y)
    for (int u = 0; u < 2; ++u) v << (y + u ? ", " : " ") << out.cross[y][u].name << " " << out.cross[y][u].outside;
  v << "; at most " << allowed << " allowed; joint test S/limit:";
  for (int y = 0; y < 2; ++y)
    for (int u = 0; u < 2; ++u)
      v << (y + u ? ", " : " ") << Fmt(out.cross[y][u].joint_statistic) << "/" << Fmt(out.cross[y][u].joint_limit);
  v << ", " << (out.independent_joint ? "independent" : "CORRELATED") << ")";
  out.verdict = v.str();
  return out;
}

}  // namespace cleggtune
