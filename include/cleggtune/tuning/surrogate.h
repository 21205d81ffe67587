// The surrogate of the front search (docs/tuning.md): Gaussian-process
// regression on the scaled gains x in [0, 1]^d, and the exact expected
// hypervolume improvement (EHVI) of a two-objective prediction.
//
// Written here on Eigen because no maintained C++ library of the Debian
// archive offers GP regression with a posterior variance and marginal-
// likelihood hyperparameters (dlib has kernel ridge regression and RVMs,
// ALGLIB radial-basis interpolation without a variance, mlpack neither).
//
// Model: y(x) = m + s g(x) + noise, with m and s the mean and standard
// deviation of the targets and g a zero-mean GP with the ARD Matern-5/2
// kernel
//   k(x, x') = sf2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r),
//   r^2 = sum_i ((x_i - x'_i) / l_i)^2,
// and a noise variance sn2 (in standardised units: it absorbs the
// non-smoothness of a closed loop and keeps K well conditioned). The
// hyperparameters theta = (log l_1..l_d, log sf2, log sn2) maximise the log
// marginal likelihood
//   L = -1/2 y^T K^-1 y - 1/2 log det K - n/2 log 2 pi,
//   dL/dtheta_j = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta_j), alpha = K^-1 y,
// by NLopt's LD_LBFGS from fixed starts, within fixed bounds: deterministic.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include "cleggtune/tuning/pareto.h"

namespace cleggtune::tuning {

struct GpHyperparameters {
  std::vector<double> log_length;    // d length scales l_i (in x units)
  double log_signal_variance = 0.0;  // sf2, standardised units
  double log_noise_variance = -9.2;  // sn2, standardised units (1e-4)

  // Bounds of the marginal-likelihood search (natural logs).
  static constexpr double kMinLogLength = -3.9;   // l >= 0.02
  static constexpr double kMaxLogLength = 2.3;    // l <= 10
  static constexpr double kMinLogSignal = -3.0;
  static constexpr double kMaxLogSignal = 3.0;
  static constexpr double kMinLogNoise = -13.8;   // sn2 >= 1e-6
  static constexpr double kMaxLogNoise = -0.7;    // sn2 <= 0.5

  static GpHyperparameters Default(int d);  // l = 0.3, sf2 = 1, sn2 = 1e-4
  std::vector<double> Vector() const;       // theta
  static GpHyperparameters FromVector(const std::vector<double>& theta);
};

struct GpFitOptions {
  // The likelihood is maximised on at most this many training points (every
  // k-th row: the cost is cubic); the posterior uses them all.
  int max_fit_points = 150;
  int max_evaluations_per_start = 60;  // LD_LBFGS likelihood evaluations
};

class GaussianProcess {
 public:
  GaussianProcess() = default;
  // The posterior with the given hyperparameters. x: n x d, y: n.
  GaussianProcess(Eigen::MatrixXd x, Eigen::VectorXd y, GpHyperparameters h);

  // Hyperparameters by maximum marginal likelihood from the default start
  // and, when given, `warm` (e.g. the previous round's), the better kept.
  static GaussianProcess Fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                             const GpFitOptions& options = {}, const GpHyperparameters* warm = nullptr);
  // The hyperparameters Fit chooses, without the posterior (a distributed
  // search fits on one rank and sends them; every rank builds the posterior).
  static GpHyperparameters FitHyperparameters(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                              const GpFitOptions& options = {},
                                              const GpHyperparameters* warm = nullptr);

  // Log marginal likelihood of standardised targets (and its gradient with
  // respect to theta when `gradient` is not null).
  static double LogMarginalLikelihood(const Eigen::MatrixXd& x, const Eigen::VectorXd& y_standardised,
                                      const GpHyperparameters& h, std::vector<double>* gradient = nullptr);

  // Posterior of the latent function (no noise) in target units. `v`, when
  // given, receives L^-1 k(X, x) for PosteriorCovariance.
  void Predict(const double* x, double* mean, double* variance, Eigen::VectorXd* v = nullptr) const;
  // Predict for the columns of `points` (d x c) at once: one blocked
  // triangular solve for all of them instead of c (same values to rounding;
  // the same for the same block, whatever else runs). `v` (n x c), when
  // given, receives L^-1 k(X, points).
  void PredictBlock(const Eigen::MatrixXd& points, Eigen::VectorXd* mean, Eigen::VectorXd* variance,
                    Eigen::MatrixXd* v = nullptr) const;
  // The posterior mean alone: O(n) instead of the variance's O(n^2).
  double PredictMean(const double* x) const;
  // Posterior covariance of the latent function at a and b, from their `v`.
  double PosteriorCovariance(const double* a, const Eigen::VectorXd& va, const double* b,
                             const Eigen::VectorXd& vb) const;
  // The same with `va`, `vb` as pointers to size() values (columns of PredictBlock's v).
  double PosteriorCovariance(const double* a, const double* va, const double* b, const double* vb) const;

  const GpHyperparameters& hyperparameters() const { return h_; }
  int size() const { return static_cast<int>(x_.rows()); }
  double log_marginal_likelihood() const { return lml_; }

  // The kernel in standardised units.
  static double Kernel(const double* a, const double* b, int d, const GpHyperparameters& h);

 private:
  void CrossCovariance(const double* x, Eigen::VectorXd* k) const;  // k(X, x), standardised
  Eigen::MatrixXd x_;
  Eigen::MatrixXd xt_;            // x_ transposed and divided by the length scales
  Eigen::VectorXd inverse_length_;
  Eigen::VectorXd alpha_;  // K^-1 (y - m) / s
  Eigen::LLT<Eigen::MatrixXd> llt_;
  GpHyperparameters h_;
  double mean_ = 0.0, scale_ = 1.0;
  double lml_ = 0.0;
  int d_ = 0;
};

// The predictive distribution of one normalised objective
// t = (Y - shift) / scale, where Y is Gaussian N(mu, sigma^2) or, for a metric
// modelled on a log scale, log-normal: ln Y ~ N(mu, sigma^2).
struct PredictiveMarginal {
  bool log_normal = false;
  double mu = 0.0;
  double sigma = 0.0;
  double shift = 0.0;
  double scale = 1.0;

  double Cdf(double t) const;  // P(T < t)
  // G(u) = E[max(0, u - T)], the expected improvement below u.
  double ExpectedShortfall(double u) const;
  double Median() const;  // of T
  double Mean() const;    // of T
  // Beyond [Quantile(-kTail), Quantile(kTail)] G(u) is 0, or u - Mean(), to
  // double precision (Phi(-8.5) ~ 1e-17): the EHVI sum skips those strips.
  static constexpr double kTail = 8.5;
  double Quantile(double z) const;  // of T, at the standard normal quantile z
};

// Standard normal distribution.
double NormalCdf(double z);
double NormalPdf(double z);

// Exact EHVI of a point with independent marginals m1, m2 over `front`
// (normalised units, any order; dominated points and points not strictly
// inside `reference` are ignored):
//   HVI(t) = sum_i max(0, hi_i - max(lo_i, t1)) max(0, u_i - t2)
// over the vertical strips [lo_i, hi_i) of the region not dominated by the
// front (f1-sorted front p_1..p_n: lo_0 = -inf, hi_i = p_{i+1,1} or r1,
// u_0 = r2, u_i = p_{i,2}), so by independence
//   EHVI = sum_i (G1(hi_i) - G1(lo_i)) G2(u_i),  G = ExpectedShortfall.
double ExpectedHypervolumeImprovement(const std::vector<ObjectivePoint>& front, const ObjectivePoint& reference,
                                      const PredictiveMarginal& m1, const PredictiveMarginal& m2);

// The same for a front already filtered: non-dominated, strictly inside
// `reference`, sorted by f1 ascending (as many candidates share one front).
std::vector<ObjectivePoint> EhviFront(const std::vector<ObjectivePoint>& front, const ObjectivePoint& reference);
double ExpectedHypervolumeImprovementSorted(const std::vector<ObjectivePoint>& sorted_front,
                                            const ObjectivePoint& reference, const PredictiveMarginal& m1,
                                            const PredictiveMarginal& m2);

}  // namespace cleggtune::tuning
