// The output-error fit in Ceres: one residual block per log, holding the
// simulated-minus-measured u and omega of every estimation sample; the
// simulation (RK4 of eq. 9, platform_simulation.h) runs on ceres::Jet, so the
// Jacobian with respect to B and the initial state is exact (autodiff).
//
// Why one block per log and the robust loss inside it: the simulated state at
// sample k depends on every earlier sample, so a per-sample residual block
// would re-simulate the log up to k (O(N^2)). Ceres applies a LossFunction to
// a whole block's squared norm, which for a block spanning a log would
// down-weight the entire log rather than the outlying samples. So each
// residual r is replaced by rt = sign(r) sqrt(rho(r^2)) with rho from
// ceres::HuberLoss / ceres::CauchyLoss: 1/2 sum rt^2 = 1/2 sum rho(r^2) is
// exactly the robust objective that per-sample loss blocks would minimise,
// and Gauss-Newton on rt is an iteratively-reweighted scheme for it.
#include "ident/output_error_fit.h"

#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/ident/platform_simulation.h"

namespace cleggtune::internal {
namespace {

// rt = sign(r) sqrt(rho(r^2)) and d rt / d r = rho'(r^2) |r| / sqrt(rho(r^2)).
// Near r = 0, rho(s) = s + O(s^2) for Huber and Cauchy, so rt -> r and the
// derivative -> 1.
std::pair<double, double> RobustResidual(const ceres::LossFunction* loss, double r) {
  if (loss == nullptr) return {r, 1.0};
  const double s = r * r;
  double rho[3];
  loss->Evaluate(s, rho);
  if (!(rho[0] > 0.0) || s == 0.0) return {r, 1.0};
  const double root = std::sqrt(rho[0]);
  return {r < 0 ? -root : root, rho[1] * std::abs(r) / root};
}

double Robustify(const ceres::LossFunction* loss, double r) { return RobustResidual(loss, r).first; }

template <int N>
ceres::Jet<double, N> Robustify(const ceres::LossFunction* loss, const ceres::Jet<double, N>& r) {
  const auto [value, slope] = RobustResidual(loss, r.a);
  ceres::Jet<double, N> out;
  out.a = value;
  out.v = slope * r.v;
  return out;
}

class OutputErrorResidual {
 public:
  OutputErrorResidual(const PlatformLog& log, std::size_t count, InputHold hold, double max_step,
                      std::array<double, 2> weights, std::unique_ptr<ceres::LossFunction> loss_u,
                      std::unique_ptr<ceres::LossFunction> loss_omega)
      : log_(log), count_(count), hold_(hold), max_step_(max_step), weights_(weights),
        loss_u_(std::move(loss_u)), loss_omega_(std::move(loss_omega)) {}

  template <typename T>
  bool operator()(const T* b1, const T* b2, const T* b3, const T* b4, const T* b5, const T* b6,
                  const T* x0, T* residuals) const {
    const T B[6] = {*b1, *b2, *b3, *b4, *b5, *b6};
    const T w_u(weights_[0]), w_omega(weights_[1]);
    return SimulatePlatform<T, T>(
        B, x0[0], x0[1], log_, count_, hold_, max_step_,
        [&](std::size_t k, const T& u, const T& omega) {
          residuals[2 * k] = w_u * Robustify(loss_u_.get(), T(u - log_.u[k]));
          residuals[2 * k + 1] = w_omega * Robustify(loss_omega_.get(), T(omega - log_.omega[k]));
        });
  }

 private:
  const PlatformLog& log_;
  std::size_t count_;
  InputHold hold_;
  double max_step_;
  std::array<double, 2> weights_;
  std::unique_ptr<ceres::LossFunction> loss_u_, loss_omega_;
};

std::unique_ptr<ceres::LossFunction> MakeLoss(LossType type, double scale) {
  switch (type) {
    case LossType::kNone: return nullptr;
    case LossType::kHuber: return std::make_unique<ceres::HuberLoss>(scale);
    case LossType::kCauchy: return std::make_unique<ceres::CauchyLoss>(scale);
  }
  return nullptr;
}

// Ceres reports through glog on stderr (e.g. a dump of every residual when a
// trial step makes the simulation overflow, or a rank-deficient covariance),
// but library code must not print: outcomes are returned instead. While any
// fit runs, glog's threshold is raised to FATAL and then restored; a counter
// keeps concurrent fits from restoring it early.
class QuietCeresLogging {
 public:
  QuietCeresLogging() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Depth()++ == 0) {
      Saved() = FLAGS_minloglevel;
      FLAGS_minloglevel = google::GLOG_FATAL;
    }
  }
  ~QuietCeresLogging() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (--Depth() == 0) FLAGS_minloglevel = Saved();
  }
  QuietCeresLogging(const QuietCeresLogging&) = delete;
  QuietCeresLogging& operator=(const QuietCeresLogging&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  static int& Depth() {
    static int depth = 0;
    return depth;
  }
  static int& Saved() {
    static int saved = 0;
    return saved;
  }
};

class ProgressCallback : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(const std::function<void(int, double)>& progress) : progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (progress_) progress_(summary.iteration, summary.cost);
    // Ctrl-C: stop the solver at once (the caller throws Cancelled).
    return CancellationRequested() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(int, double)>& progress_;
};

}  // namespace

OutputErrorSolution SolveOutputError(const OutputErrorSetup& setup, bool compute_covariance) {
  const QuietCeresLogging quiet;
  OutputErrorSolution out;
  out.B = setup.B;
  out.x0 = setup.x0;
  std::array<double, 6>& B = out.B;  // Ceres works in place on these

  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  ceres::Problem problem(problem_options);
  for (int i = 0; i < 6; ++i) problem.AddParameterBlock(&B[i], 1);
  for (auto& x0 : out.x0) problem.AddParameterBlock(x0.data(), 2);

  for (std::size_t l = 0; l < setup.logs.size(); ++l) {
    auto* functor = new OutputErrorResidual(
        *setup.logs[l], setup.counts[l], setup.hold, setup.max_step, setup.weights,
        MakeLoss(setup.loss, setup.loss_scale[0]), MakeLoss(setup.loss, setup.loss_scale[1]));
    auto* cost = new ceres::AutoDiffCostFunction<OutputErrorResidual, ceres::DYNAMIC, 1, 1, 1, 1,
                                                 1, 1, 2>(
        functor, static_cast<int>(2 * setup.counts[l]));
    problem.AddResidualBlock(cost, nullptr, &B[0], &B[1], &B[2], &B[3], &B[4], &B[5],
                             out.x0[l].data());
  }

  std::vector<double*> free_blocks;
  for (int i = 0; i < 6; ++i) {
    if (setup.fixed[i]) {
      problem.SetParameterBlockConstant(&B[i]);
      continue;
    }
    if (setup.lower[i] > -1e300) problem.SetParameterLowerBound(&B[i], 0, setup.lower[i]);
    if (setup.upper[i] < 1e300) problem.SetParameterUpperBound(&B[i], 0, setup.upper[i]);
    free_blocks.push_back(&B[i]);
    out.free_B.push_back(i);
  }
  for (auto& x0 : out.x0) {
    if (setup.estimate_x0) free_blocks.push_back(x0.data());
    else problem.SetParameterBlockConstant(x0.data());
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = setup.max_iterations;
  options.function_tolerance = setup.function_tolerance;
  options.gradient_tolerance = setup.gradient_tolerance;
  options.parameter_tolerance = setup.parameter_tolerance;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ProgressCallback callback(setup.progress);
  options.callbacks.push_back(&callback);
  std::string invalid;
  if (!options.IsValid(&invalid)) {
    out.failed = true;
    out.termination = "FAILURE";
    out.message = "invalid solver options: " + invalid;
    return out;
  }

  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (out.iterations < 0) out.iterations = 0;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  out.message = summary.message;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.failed = summary.termination_type == ceres::FAILURE ||
               summary.termination_type == ceres::USER_FAILURE || !summary.IsSolutionUsable();
  if (out.failed || free_blocks.empty()) return out;

  // Jacobian at the solution, for the identifiability analysis.
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = free_blocks;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate, nullptr, &residuals, nullptr, &crs)) {
    out.failed = true;
    out.message = "the residuals could not be evaluated at the solution";
    return out;
  }
  out.residuals = Eigen::Map<const Eigen::VectorXd>(residuals.data(), residuals.size());
  {
    double psi_sq = 0.0, psi_prime = 0.0;
    std::size_t m = 0;
    for (std::size_t l = 0; l < setup.logs.size(); ++l) {
      const PlatformLog& log = *setup.logs[l];
      const auto loss_u = MakeLoss(setup.loss, setup.loss_scale[0]);
      const auto loss_w = MakeLoss(setup.loss, setup.loss_scale[1]);
      auto add = [&](const ceres::LossFunction* loss, double w, double r) {
        double rho[3] = {r * r, 1.0, 0.0};
        if (loss) loss->Evaluate(r * r, rho);
        const double psi = w * rho[1] * r;
        psi_sq += psi * psi;
        psi_prime += rho[1] + 2.0 * r * r * rho[2];
        ++m;
      };
      SimulatePlatform<double, double>(
          B.data(), out.x0[l][0], out.x0[l][1], log, setup.counts[l], setup.hold, setup.max_step,
          [&](std::size_t k, double u, double omega) {
            add(loss_u.get(), setup.weights[0], u - log.u[k]);
            add(loss_w.get(), setup.weights[1], omega - log.omega[k]);
          });
    }
    const double p = crs.num_cols;  // free parameters
    double denominator = psi_prime - p;
    if (!(denominator > 0)) denominator = static_cast<double>(m) - p;
    out.residual_variance = denominator > 0 ? psi_sq / denominator : 0.0;
  }
  out.jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int j = crs.rows[r]; j < crs.rows[r + 1]; ++j) out.jacobian(r, crs.cols[j]) = crs.values[j];
  }

  if (!compute_covariance || out.free_B.empty()) return out;
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < out.free_B.size(); ++a) {
    for (std::size_t b = a; b < out.free_B.size(); ++b) {
      pairs.emplace_back(&B[out.free_B[a]], &B[out.free_B[b]]);
    }
  }
  // DENSE_SVD: exact rank information. First a plain inverse; when J is rank
  // deficient, the Moore-Penrose pseudo-inverse (null_space_rank = -1 drops
  // eigenvalues of J^T J below min_reciprocal_condition_number * max), whose
  // entries are meaningful only for parameters outside the null space.
  for (int attempt = 0; attempt < 2 && !out.covariance_ok; ++attempt) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    covariance_options.min_reciprocal_condition_number = 1e-14;
    covariance_options.null_space_rank = attempt == 0 ? 0 : -1;
    covariance_options.apply_loss_function = true;
    covariance_options.num_threads = 1;
    ceres::Covariance covariance(covariance_options);
    if (!covariance.Compute(pairs, &problem)) {
      out.covariance_message = attempt == 0
          ? "ceres::Covariance: the Jacobian is rank deficient (J^T J not invertible)"
          : "ceres::Covariance failed even as a pseudo-inverse";
      continue;
    }
    out.covariance_ok = true;
    out.covariance_pseudo_inverse = attempt == 1;
    for (std::size_t a = 0; a < out.free_B.size(); ++a) {
      for (std::size_t b = a; b < out.free_B.size(); ++b) {
        double c = 0.0;
        covariance.GetCovarianceBlock(&B[out.free_B[a]], &B[out.free_B[b]], &c);
        out.covariance(out.free_B[a], out.free_B[b]) = c;
        out.covariance(out.free_B[b], out.free_B[a]) = c;
      }
    }
  }
  return out;
}

Eigen::VectorXd OutputErrorResiduals(const OutputErrorSetup& setup, const std::array<double, 6>& B,
                                     const std::vector<std::array<double, 2>>& x0) {
  std::size_t m = 0;
  for (std::size_t count : setup.counts) m += 2 * count;
  Eigen::VectorXd out = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m), std::nan(""));
  std::size_t row = 0;
  for (std::size_t l = 0; l < setup.logs.size(); ++l) {
    const PlatformLog& log = *setup.logs[l];
    const auto loss_u = MakeLoss(setup.loss, setup.loss_scale[0]);
    const auto loss_w = MakeLoss(setup.loss, setup.loss_scale[1]);
    SimulatePlatform<double, double>(B.data(), x0[l][0], x0[l][1], log, setup.counts[l], setup.hold, setup.max_step,
                                     [&](std::size_t k, double u, double omega) {
                                       out[static_cast<Eigen::Index>(row + 2 * k)] =
                                           setup.weights[0] * Robustify(loss_u.get(), u - log.u[k]);
                                       out[static_cast<Eigen::Index>(row + 2 * k + 1)] =
                                           setup.weights[1] * Robustify(loss_w.get(), omega - log.omega[k]);
                                     });
    row += 2 * setup.counts[l];
  }
  return out;
}

}  // namespace cleggtune::internal
