#include "cleggtune/tuning/surrogate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "tuning/nlopt_search.h"

namespace cleggtune::tuning {
namespace {

constexpr double kSqrt5 = 2.2360679774997896964;

// Target mean and scale (1 for constant or too few targets).
void Standardise(const Eigen::VectorXd& y, double* mean, double* scale) {
  const Eigen::Index n = y.size();
  *mean = n > 0 ? y.mean() : 0.0;
  double var = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) var += (y[i] - *mean) * (y[i] - *mean);
  var = n > 1 ? var / static_cast<double>(n - 1) : 0.0;
  *scale = var > 1e-300 ? std::sqrt(var) : 1.0;
}

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

std::vector<double> LowerBounds(int d) {
  std::vector<double> lo(static_cast<std::size_t>(d), GpHyperparameters::kMinLogLength);
  lo.push_back(GpHyperparameters::kMinLogSignal);
  lo.push_back(GpHyperparameters::kMinLogNoise);
  return lo;
}

std::vector<double> UpperBounds(int d) {
  std::vector<double> hi(static_cast<std::size_t>(d), GpHyperparameters::kMaxLogLength);
  hi.push_back(GpHyperparameters::kMaxLogSignal);
  hi.push_back(GpHyperparameters::kMaxLogNoise);
  return hi;
}

// K = k(X, X) + sn2 I in standardised units.
Eigen::MatrixXd Covariance(const Eigen::MatrixXd& x, const GpHyperparameters& h) {
  const Eigen::Index n = x.rows();
  const int d = static_cast<int>(x.cols());
  Eigen::MatrixXd k(n, n);
  // Columns are points divided by the length scales (contiguous): one exp
  // per pair instead of d + 1.
  Eigen::VectorXd inverse_length(d);
  for (int i = 0; i < d; ++i) inverse_length[i] = std::exp(-h.log_length[static_cast<std::size_t>(i)]);
  const Eigen::MatrixXd xt = inverse_length.asDiagonal() * x.transpose();
  const double sf2 = std::exp(h.log_signal_variance);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* xj = xt.col(j).data();
    for (Eigen::Index i = j; i < n; ++i) {
      const double* xi = xt.col(i).data();
      double r2 = 0.0;
      for (int c = 0; c < d; ++c) r2 += (xi[c] - xj[c]) * (xi[c] - xj[c]);
      const double r = std::sqrt(r2);
      const double v = sf2 * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r2) * std::exp(-kSqrt5 * r);
      k(i, j) = v;
      k(j, i) = v;
    }
  }
  k.diagonal().array() += std::exp(h.log_noise_variance);
  return k;
}

// Cholesky of K, adding jitter until it succeeds (near-duplicate points).
bool Factor(Eigen::MatrixXd k, Eigen::LLT<Eigen::MatrixXd>* llt) {
  double jitter = 0.0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    if (jitter > 0) k.diagonal().array() += jitter;
    llt->compute(k);
    if (llt->info() == Eigen::Success) return true;
    jitter = jitter == 0.0 ? 1e-10 : jitter * 100.0;
  }
  return false;
}

}  // namespace

GpHyperparameters GpHyperparameters::Default(int d) {
  GpHyperparameters h;
  h.log_length.assign(static_cast<std::size_t>(d), std::log(0.3));
  h.log_signal_variance = 0.0;
  h.log_noise_variance = std::log(1e-4);
  return h;
}

std::vector<double> GpHyperparameters::Vector() const {
  std::vector<double> theta = log_length;
  theta.push_back(log_signal_variance);
  theta.push_back(log_noise_variance);
  return theta;
}

GpHyperparameters GpHyperparameters::FromVector(const std::vector<double>& theta) {
  GpHyperparameters h;
  h.log_length.assign(theta.begin(), theta.end() - 2);
  h.log_signal_variance = theta[theta.size() - 2];
  h.log_noise_variance = theta.back();
  return h;
}

double GaussianProcess::Kernel(const double* a, const double* b, int d, const GpHyperparameters& h) {
  double r2 = 0.0;
  for (int i = 0; i < d; ++i) {
    const double t = (a[i] - b[i]) * std::exp(-h.log_length[static_cast<std::size_t>(i)]);
    r2 += t * t;
  }
  const double r = std::sqrt(r2);
  return std::exp(h.log_signal_variance) * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r2) * std::exp(-kSqrt5 * r);
}

double GaussianProcess::LogMarginalLikelihood(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                              const GpHyperparameters& h, std::vector<double>* gradient) {
  const Eigen::Index n = x.rows();
  const int d = static_cast<int>(x.cols());
  Eigen::LLT<Eigen::MatrixXd> llt;
  if (!Factor(Covariance(x, h), &llt)) {
    if (gradient) gradient->assign(static_cast<std::size_t>(d) + 2, 0.0);
    return -std::numeric_limits<double>::infinity();
  }
  const Eigen::VectorXd alpha = llt.solve(y);
  double log_det = 0.0;
  const Eigen::MatrixXd& l = llt.matrixLLT();
  for (Eigen::Index i = 0; i < n; ++i) log_det += 2.0 * std::log(l(i, i));
  const double lml = -0.5 * y.dot(alpha) - 0.5 * log_det - 0.5 * static_cast<double>(n) * std::log(2 * std::numbers::pi);
  if (!gradient) return lml;

  // W = alpha alpha^T - K^-1; dL/dtheta_j = 1/2 sum_ab W_ab dK_ab/dtheta_j.
  Eigen::MatrixXd w = -llt.solve(Eigen::MatrixXd::Identity(n, n));
  w.noalias() += alpha * alpha.transpose();
  gradient->assign(static_cast<std::size_t>(d) + 2, 0.0);
  std::vector<double>& g = *gradient;
  const double sf2 = std::exp(h.log_signal_variance);
  std::vector<double> inv_l(static_cast<std::size_t>(d));
  for (int i = 0; i < d; ++i) inv_l[static_cast<std::size_t>(i)] = std::exp(-h.log_length[static_cast<std::size_t>(i)]);
  std::vector<double> t2(static_cast<std::size_t>(d));
  for (Eigen::Index b = 0; b < n; ++b) {
    for (Eigen::Index a = b; a < n; ++a) {
      const double weight = (a == b ? 1.0 : 2.0) * w(a, b);  // W and dK are symmetric
      double r2 = 0.0;
      for (int i = 0; i < d; ++i) {
        const double t = (x(a, i) - x(b, i)) * inv_l[static_cast<std::size_t>(i)];
        t2[static_cast<std::size_t>(i)] = t * t;
        r2 += t * t;
      }
      const double r = std::sqrt(r2);
      const double e = std::exp(-kSqrt5 * r);
      const double k = sf2 * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r2) * e;
      // dk/dlog l_i = sf2 (5/3) (1 + sqrt5 r) exp(-sqrt5 r) ((x_i - x'_i) / l_i)^2.
      const double common = sf2 * 5.0 / 3.0 * (1.0 + kSqrt5 * r) * e;
      for (int i = 0; i < d; ++i) g[static_cast<std::size_t>(i)] += 0.5 * weight * common * t2[static_cast<std::size_t>(i)];
      g[static_cast<std::size_t>(d)] += 0.5 * weight * k;  // dK/dlog sf2 = k(X, X)
    }
  }
  g[static_cast<std::size_t>(d) + 1] = 0.5 * std::exp(h.log_noise_variance) * w.trace();  // dK/dlog sn2 = sn2 I
  return lml;
}

GaussianProcess::GaussianProcess(Eigen::MatrixXd x, Eigen::VectorXd y, GpHyperparameters h)
    : x_(std::move(x)), h_(std::move(h)), d_(static_cast<int>(x_.cols())) {
  Standardise(y, &mean_, &scale_);
  const Eigen::VectorXd ys = (y.array() - mean_) / scale_;
  inverse_length_.resize(d_);
  for (int j = 0; j < d_; ++j) inverse_length_[j] = std::exp(-h_.log_length[static_cast<std::size_t>(j)]);
  xt_ = inverse_length_.asDiagonal() * x_.transpose();
  if (x_.rows() == 0) return;
  if (!Factor(Covariance(x_, h_), &llt_)) {
    // Never expected with sn2 >= 1e-6 and jitter; fall back to a large noise.
    h_.log_noise_variance = GpHyperparameters::kMaxLogNoise;
    Factor(Covariance(x_, h_), &llt_);
  }
  alpha_ = llt_.solve(ys);
  lml_ = -0.5 * ys.dot(alpha_);
  const Eigen::MatrixXd& l = llt_.matrixLLT();
  for (Eigen::Index i = 0; i < x_.rows(); ++i) lml_ -= std::log(l(i, i));
  lml_ -= 0.5 * static_cast<double>(x_.rows()) * std::log(2 * std::numbers::pi);
}

GaussianProcess GaussianProcess::Fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const GpFitOptions& options,
                                     const GpHyperparameters* warm) {
  return GaussianProcess(x, y, FitHyperparameters(x, y, options, warm));
}

GpHyperparameters GaussianProcess::FitHyperparameters(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                                      const GpFitOptions& options, const GpHyperparameters* warm) {
  const int d = static_cast<int>(x.cols());
  const Eigen::Index n = x.rows();
  GpHyperparameters best = GpHyperparameters::Default(d);
  if (n < 3) return best;
  // The likelihood on every k-th row (a deterministic, spread-out subset).
  const Eigen::Index stride = (n + options.max_fit_points - 1) / options.max_fit_points;
  const Eigen::Index m = (n + stride - 1) / stride;
  Eigen::MatrixXd xs(m, d);
  Eigen::VectorXd ys(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    xs.row(i) = x.row(i * stride);
    ys[i] = y[i * stride];
  }
  double mean = 0.0, scale = 1.0;
  Standardise(ys, &mean, &scale);
  ys = (ys.array() - mean) / scale;

  std::vector<GpHyperparameters> starts = {GpHyperparameters::Default(d)};
  if (warm && static_cast<int>(warm->log_length.size()) == d) starts.push_back(*warm);
  double best_lml = -std::numeric_limits<double>::infinity();
  const std::vector<double> lo = LowerBounds(d), hi = UpperBounds(d);
  for (const GpHyperparameters& start : starts) {
    internal::NloptProblem p;
    p.algorithm = internal::NloptAlgorithm::kLbfgs;
    p.lower = lo;
    p.upper = hi;
    p.x0 = start.Vector();
    for (std::size_t i = 0; i < p.x0.size(); ++i) p.x0[i] = Clamp(p.x0[i], lo[i], hi[i]);
    p.max_evaluations = options.max_evaluations_per_start;
    p.max_seconds = 60.0;
    p.xtol_abs = 1e-4;
    p.ftol_abs = 1e-6;
    // Keep the best point seen: LBFGS may end on a roundoff error.
    std::vector<double> seen_x;
    double seen = -std::numeric_limits<double>::infinity();
    p.gradient_function = [&](const double* theta, double* f, double* grad) {
      std::vector<double> t(theta, theta + p.x0.size());
      std::vector<double> g;
      const double lml = LogMarginalLikelihood(xs, ys, GpHyperparameters::FromVector(t), &g);
      if (!std::isfinite(lml)) {
        *f = 1e300;
        std::fill(grad, grad + p.x0.size(), 0.0);
        return true;
      }
      if (lml > seen) {
        seen = lml;
        seen_x = t;
      }
      *f = -lml;
      for (std::size_t i = 0; i < g.size(); ++i) grad[i] = -g[i];
      return true;
    };
    internal::NloptMinimise(p);
    if (!seen_x.empty() && seen > best_lml) {
      best_lml = seen;
      best = GpHyperparameters::FromVector(seen_x);
    }
  }
  return best;
}

void GaussianProcess::CrossCovariance(const double* x, Eigen::VectorXd* k) const {
  // Scaled query point, then k_i = sf2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r).
  const double prior = std::exp(h_.log_signal_variance);
  double xs[16];
  std::vector<double> xs_heap;
  double* q = xs;
  if (d_ > 16) {
    xs_heap.resize(static_cast<std::size_t>(d_));
    q = xs_heap.data();
  }
  for (int j = 0; j < d_; ++j) q[j] = x[j] * inverse_length_[j];
  for (Eigen::Index i = 0; i < x_.rows(); ++i) {
    const double* xi = xt_.col(i).data();
    double r2 = 0.0;
    for (int j = 0; j < d_; ++j) r2 += (xi[j] - q[j]) * (xi[j] - q[j]);
    const double r = std::sqrt(r2);
    (*k)[i] = prior * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r2) * std::exp(-kSqrt5 * r);
  }
}

void GaussianProcess::Predict(const double* x, double* mean, double* variance, Eigen::VectorXd* v) const {
  const Eigen::Index n = x_.rows();
  const double prior = std::exp(h_.log_signal_variance);
  if (n == 0) {
    *mean = mean_;
    *variance = prior * scale_ * scale_;
    if (v) v->resize(0);
    return;
  }
  Eigen::VectorXd k(n);
  CrossCovariance(x, &k);
  *mean = mean_ + scale_ * k.dot(alpha_);
  Eigen::VectorXd w = llt_.matrixL().solve(k);
  *variance = std::max(0.0, prior - w.squaredNorm()) * scale_ * scale_;
  if (v) *v = std::move(w);
}

void GaussianProcess::PredictBlock(const Eigen::MatrixXd& points, Eigen::VectorXd* mean, Eigen::VectorXd* variance,
                                   Eigen::MatrixXd* v) const {
  const Eigen::Index n = x_.rows(), c = points.cols();
  const double prior = std::exp(h_.log_signal_variance);
  mean->resize(c);
  variance->resize(c);
  if (n == 0) {
    mean->setConstant(mean_);
    variance->setConstant(prior * scale_ * scale_);
    if (v) v->resize(0, c);
    return;
  }
  Eigen::MatrixXd k(n, c);
  Eigen::VectorXd column(n);
  for (Eigen::Index j = 0; j < c; ++j) {
    CrossCovariance(points.col(j).data(), &column);
    k.col(j) = column;
    (*mean)[j] = mean_ + scale_ * column.dot(alpha_);
  }
  llt_.matrixL().solveInPlace(k);
  for (Eigen::Index j = 0; j < c; ++j) (*variance)[j] = std::max(0.0, prior - k.col(j).squaredNorm()) * scale_ * scale_;
  if (v) *v = std::move(k);
}

double GaussianProcess::PredictMean(const double* x) const {
  if (x_.rows() == 0) return mean_;
  Eigen::VectorXd k(x_.rows());
  CrossCovariance(x, &k);
  return mean_ + scale_ * k.dot(alpha_);
}

double GaussianProcess::PosteriorCovariance(const double* a, const Eigen::VectorXd& va, const double* b,
                                            const Eigen::VectorXd& vb) const {
  const double prior = Kernel(a, b, d_, h_);
  const double explained = va.size() > 0 ? va.dot(vb) : 0.0;
  return (prior - explained) * scale_ * scale_;
}

double GaussianProcess::PosteriorCovariance(const double* a, const double* va, const double* b,
                                            const double* vb) const {
  const double prior = Kernel(a, b, d_, h_);
  const Eigen::Index n = x_.rows();
  const double explained = n > 0 ? Eigen::Map<const Eigen::VectorXd>(va, n).dot(Eigen::Map<const Eigen::VectorXd>(vb, n)) : 0.0;
  return (prior - explained) * scale_ * scale_;
}

// ---- predictive marginals and EHVI ----

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double NormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); }

double PredictiveMarginal::Cdf(double t) const {
  const double y = shift + scale * t;
  if (log_normal) {
    if (y <= 0) return 0.0;
    if (sigma <= 0) return std::log(y) > mu ? 1.0 : 0.0;
    return NormalCdf((std::log(y) - mu) / sigma);
  }
  if (sigma <= 0) return y > mu ? 1.0 : 0.0;
  return NormalCdf((y - mu) / sigma);
}

double PredictiveMarginal::ExpectedShortfall(double u) const {
  // G_T(u) = E[(u - T)^+] = E[(v - Y)^+] / scale with v = shift + scale u.
  const double v = shift + scale * u;
  double g = 0.0;
  if (log_normal) {
    // The put formula: E[(v - Y)^+] = v Phi(d) - exp(mu + sigma^2/2) Phi(d - sigma),
    // d = (ln v - mu) / sigma.
    if (v <= 0) return 0.0;
    if (sigma <= 1e-12) {
      g = std::max(0.0, v - std::exp(mu));
    } else {
      const double d = (std::log(v) - mu) / sigma;
      g = v * NormalCdf(d) - std::exp(mu + 0.5 * sigma * sigma) * NormalCdf(d - sigma);
    }
  } else if (sigma <= 1e-12 * std::max(1.0, std::abs(mu))) {
    g = std::max(0.0, v - mu);
  } else {
    // sigma (z Phi(z) + phi(z)), z = (v - mu) / sigma.
    const double z = (v - mu) / sigma;
    g = sigma * (z * NormalCdf(z) + NormalPdf(z));
  }
  return std::max(0.0, g) / scale;
}

double PredictiveMarginal::Median() const {
  return ((log_normal ? std::exp(mu) : mu) - shift) / scale;
}

double PredictiveMarginal::Mean() const {
  return ((log_normal ? std::exp(mu + 0.5 * sigma * sigma) : mu) - shift) / scale;
}

double PredictiveMarginal::Quantile(double z) const {
  const double y = mu + z * std::max(sigma, 0.0);
  return ((log_normal ? std::exp(y) : y) - shift) / scale;
}

std::vector<ObjectivePoint> EhviFront(const std::vector<ObjectivePoint>& front, const ObjectivePoint& reference) {
  std::vector<ObjectivePoint> inside;
  for (const ObjectivePoint& p : front) {
    if (p[0] < reference[0] && p[1] < reference[1]) inside.push_back(p);
  }
  std::vector<ObjectivePoint> sorted;
  for (std::size_t k : NonDominatedIndices(inside)) sorted.push_back(inside[k]);
  return sorted;
}

double ExpectedHypervolumeImprovement(const std::vector<ObjectivePoint>& front, const ObjectivePoint& reference,
                                      const PredictiveMarginal& m1, const PredictiveMarginal& m2) {
  return ExpectedHypervolumeImprovementSorted(EhviFront(front, reference), reference, m1, m2);
}

double ExpectedHypervolumeImprovementSorted(const std::vector<ObjectivePoint>& sorted,
                                            const ObjectivePoint& reference, const PredictiveMarginal& m1,
                                            const PredictiveMarginal& m2) {
  // Strip i = 0..n: [lo_i, hi_i) with hi_i = p_{i+1,1} (r1 for i = n) and
  // upper bound u_i = p_{i,2} (r2 for i = 0). Only strips with hi_i above
  // m1's lower tail and u_i above m2's lower tail contribute: hi_i increases
  // and u_i decreases with i, so they form one range [first, last].
  const std::size_t n = sorted.size();
  const double lo1 = m1.Quantile(-PredictiveMarginal::kTail), hi1 = m1.Quantile(PredictiveMarginal::kTail);
  const double lo2 = m2.Quantile(-PredictiveMarginal::kTail), hi2 = m2.Quantile(PredictiveMarginal::kTail);
  const double mean1 = m1.Mean(), mean2 = m2.Mean();
  auto hi = [&](std::size_t i) { return i < n ? sorted[i][0] : reference[0]; };
  auto u = [&](std::size_t i) { return i == 0 ? reference[1] : sorted[i - 1][1]; };
  auto g1 = [&](double t) { return t <= lo1 ? 0.0 : t >= hi1 ? t - mean1 : m1.ExpectedShortfall(t); };
  auto g2 = [&](double t) { return t <= lo2 ? 0.0 : t >= hi2 ? t - mean2 : m2.ExpectedShortfall(t); };
  // first: the first strip with hi_i > lo1; last: the last with u_i > lo2.
  std::size_t first = 0, count = n + 1;
  while (count > 0) {
    const std::size_t step = count / 2;
    if (hi(first + step) <= lo1) {
      first += step + 1;
      count -= step + 1;
    } else {
      count = step;
    }
  }
  std::size_t end = 0;  // one past the last strip with u_i > lo2
  count = n + 1;
  while (count > 0) {
    const std::size_t step = count / 2;
    if (u(end + step) > lo2) {
      end += step + 1;
      count -= step + 1;
    } else {
      count = step;
    }
  }
  double ehvi = 0.0;
  double g1_lo = first == 0 ? 0.0 : g1(sorted[first - 1][0]);  // G1(lo_first); G1(-inf) = 0
  for (std::size_t i = first; i < end; ++i) {
    const double g1_hi = g1(hi(i));
    ehvi += std::max(0.0, g1_hi - g1_lo) * g2(u(i));
    g1_lo = g1_hi;
  }
  return ehvi;
}

}  // namespace cleggtune::tuning
