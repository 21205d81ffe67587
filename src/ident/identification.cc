#include "cleggtune/ident/identification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/ident/platform_simulation.h"
#include "ident/output_error_fit.h"

namespace cleggtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % normal quantile
// Robust scale: 1.4826 MAD estimates the std of Gaussian noise.
constexpr double kMadToSigma = 1.482602218505602;
// 95 %-efficiency tuning constants (Huber 1964; Holland & Welsch 1977).
constexpr double kHuberK = 1.345;
constexpr double kCauchyK = 2.3849;
// Relative effect below which a parameter counts as having none (see the
// identifiability analysis).
constexpr double kNegligibleEffect = 1e-10;
constexpr int kMaxPasses = 4;

double StdDev(const std::vector<double>& y) {
  if (y.size() < 2) return 0.0;
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= y.size();
  double s = 0.0;
  for (double v : y) s += (v - mean) * (v - mean);
  return std::sqrt(s / (y.size() - 1));
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  double med = v[m];
  if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + m));
  return med;
}

double RobustScale(const std::vector<double>& r) {
  const double med = Median(r);
  std::vector<double> dev(r.size());
  for (std::size_t k = 0; k < r.size(); ++k) dev[k] = std::abs(r[k] - med);
  return kMadToSigma * Median(dev);
}

std::string Fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Simulated u and omega of the first `count` samples (NaN after a blow-up).
void Simulate(const PlatformLog& log, std::size_t count, const std::array<double, 6>& B,
              const std::array<double, 2>& x0, InputHold hold, double max_step,
              std::vector<double>* u, std::vector<double>* omega) {
  u->assign(count, kNaN);
  omega->assign(count, kNaN);
  SimulatePlatform<double, double>(B.data(), x0[0], x0[1], log, count, hold, max_step,
                                   [&](std::size_t k, double uk, double wk) {
                                     (*u)[k] = uk;
                                     (*omega)[k] = wk;
                                   });
}

// Physical residuals (simulated - measured) of both outputs on the
// estimation parts of all logs.
void EstimationResiduals(const internal::OutputErrorSetup& setup, const std::array<double, 6>& B,
                         const std::vector<std::array<double, 2>>& x0, std::vector<double>* ru,
                         std::vector<double>* rw) {
  ru->clear();
  rw->clear();
  std::vector<double> u, w;
  for (std::size_t l = 0; l < setup.logs.size(); ++l) {
    Simulate(*setup.logs[l], setup.counts[l], B, x0[l], setup.hold, setup.max_step, &u, &w);
    for (std::size_t k = 0; k < setup.counts[l]; ++k) {
      ru->push_back(u[k] - setup.logs[l]->u[k]);
      rw->push_back(w[k] - setup.logs[l]->omega[k]);
    }
  }
}

void CheckLog(const PlatformLog& log, std::size_t index) {
  const std::string name = "log " + std::to_string(index) + " (" + log.source + ")";
  const std::size_t n = log.t.size();
  if (log.u.size() != n || log.omega.size() != n) {
    throw std::invalid_argument(name + ": the measurement columns have different lengths");
  }
  const CommandSeries& c = log.command;
  if (c.u_ref.size() != c.size() || c.omega_ref.size() != c.size()) {
    throw std::invalid_argument(name + ": the command columns have different lengths");
  }
  if (c.size() == 0) throw std::invalid_argument(name + ": has no command");
  if (n < 2) throw std::invalid_argument(name + ": needs at least 2 samples, has " + std::to_string(n));
  auto where = [&](std::size_t k) {
    return " at sample " + std::to_string(k) +
           (log.LineOf(k) ? " (line " + std::to_string(log.LineOf(k)) + ")" : "");
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(log.t[k]) || !std::isfinite(log.u[k]) || !std::isfinite(log.omega[k])) {
      throw std::invalid_argument(name + ": measurement" + where(k) + " is not finite");
    }
    if (k > 0 && !(log.t[k] > log.t[k - 1])) {
      throw std::invalid_argument(name + ": time is not strictly increasing" + where(k));
    }
  }
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!std::isfinite(c.t[k]) || !std::isfinite(c.u_ref[k]) || !std::isfinite(c.omega_ref[k])) {
      throw std::invalid_argument(name + ": command " + std::to_string(k) + " is not finite");
    }
    if (k > 0 && !(c.t[k] > c.t[k - 1])) {
      throw std::invalid_argument(name + ": command time is not strictly increasing at command " +
                                  std::to_string(k));
    }
  }
}

}  // namespace

int ParameterIndex(const std::string& name) {
  for (int i = 0; i < 6; ++i) {
    if (name == kParameterNames[i]) return i;
  }
  return -1;
}

const char* ToString(LossType loss) {
  switch (loss) {
    case LossType::kNone: return "none";
    case LossType::kHuber: return "huber";
    case LossType::kCauchy: return "cauchy";
  }
  return "?";
}

bool ParseLossType(const std::string& name, LossType* loss) {
  if (name == "none") *loss = LossType::kNone;
  else if (name == "huber") *loss = LossType::kHuber;
  else if (name == "cauchy") *loss = LossType::kCauchy;
  else return false;
  return true;
}

bool IdentificationOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  std::string e;
  if (!derivative.IsValid(&e)) why << e << "; ";
  if (loss_scale && !(*loss_scale > 0 && std::isfinite(*loss_scale)))
    why << "loss_scale = " << *loss_scale << " must be > 0; ";
  if (weights && !((*weights)[0] > 0 && (*weights)[1] > 0 && std::isfinite((*weights)[0]) &&
                   std::isfinite((*weights)[1])))
    why << "weights must be two numbers > 0; ";
  if (!(validation_fraction >= 0 && validation_fraction < 1))
    why << "validation_fraction = " << validation_fraction << " must be in [0, 1); ";
  if (!(max_step > 0 && std::isfinite(max_step))) why << "max_step = " << max_step << " must be > 0; ";
  if (max_iterations < 1) why << "max_iterations must be >= 1; ";
  if (!(max_condition > 1)) why << "max_condition must be > 1; ";
  if (!(min_fit_percent <= 100)) why << "min_fit_percent = " << min_fit_percent << " must be <= 100; ";
  if (residual_max_lag < 1) why << "residual_max_lag must be >= 1; ";
  if (!(function_tolerance >= 0 && gradient_tolerance >= 0 && parameter_tolerance >= 0))
    why << "tolerances must be >= 0; ";
  for (int i = 0; i < 6; ++i) {
    const std::string p = kParameterNames[i];
    if (!(lower[i] < upper[i])) why << "bounds." << p << ": lower " << lower[i] << " must be < upper " << upper[i] << "; ";
    const double v = fixed[i] ? fixed_value[i] : initial[i];
    if (fixed[i] || !initial_from_equation_error) {
      if (!std::isfinite(v)) why << p << " = " << v << " is not finite; ";
      else if (v < lower[i] || v > upper[i])
        why << (fixed[i] ? "fixed " : "initial ") << p << " = " << v << " is outside its bounds ["
            << lower[i] << ", " << upper[i] << "]; ";
    }
  }
  if ((fixed[0] ? fixed_value[0] : 1.0) <= 0 || (fixed[1] ? fixed_value[1] : 1.0) <= 0)
    why << "B1 and B2 divide eq. 9 and must be > 0; ";
  std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}

double FitPercent(const std::vector<double>& y, const std::vector<double>& yhat) {
  if (y.empty()) return kNaN;
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= y.size();
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    num += (y[k] - yhat[k]) * (y[k] - yhat[k]);
    den += (y[k] - mean) * (y[k] - mean);
  }
  if (!(den > 0)) return kNaN;
  return 100.0 * (1.0 - std::sqrt(num / den));
}

IdentificationResult IdentifyPlatform(const std::vector<PlatformLog>& logs,
                                      const IdentificationOptions& options,
                                      const IdentificationCallback& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("identification: " + error);
  if (logs.empty()) throw std::invalid_argument("identification: no logs");
  for (std::size_t l = 0; l < logs.size(); ++l) CheckLog(logs[l], l);

  IdentificationResult result;
  result.fixed = options.fixed;

  // Estimation / validation split: the last `validation_fraction` of each
  // log's time span is kept for validation.
  internal::OutputErrorSetup setup;
  setup.hold = options.input_hold;
  setup.max_step = options.max_step;
  setup.fixed = options.fixed;
  setup.lower = options.lower;
  setup.upper = options.upper;
  setup.estimate_x0 = options.estimate_initial_state;
  setup.max_iterations = options.max_iterations;
  setup.function_tolerance = options.function_tolerance;
  setup.gradient_tolerance = options.gradient_tolerance;
  setup.parameter_tolerance = options.parameter_tolerance;
  std::size_t estimation_samples = 0;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const PlatformLog& log = logs[l];
    LogFit fit;
    fit.source = log.source;
    fit.samples = log.size();
    const double t0 = log.t.front(), t1 = log.t.back();
    fit.split_time = t0 + (1.0 - options.validation_fraction) * (t1 - t0);
    std::size_t count = log.size();
    if (options.validation_fraction > 0) {
      count = static_cast<std::size_t>(std::lower_bound(log.t.begin(), log.t.end(), fit.split_time) - log.t.begin());
    }
    if (count < 2) {
      throw std::invalid_argument("log " + std::to_string(l) + " (" + log.source + "): validation_fraction " +
                                  Fmt(options.validation_fraction) + " leaves " + std::to_string(count) +
                                  " sample(s) for estimation; at least 2 are needed");
    }
    fit.estimation_samples = count;
    estimation_samples += count;
    setup.logs.push_back(&log);
    setup.counts.push_back(count);
    setup.x0.push_back({log.u[0], log.omega[0]});
    result.logs.push_back(std::move(fit));
  }
  int free_b = 0;
  for (bool f : options.fixed) free_b += f ? 0 : 1;
  const std::size_t free_parameters =
      free_b + (options.estimate_initial_state ? 2 * logs.size() : 0);
  if (free_parameters == 0) {
    throw std::invalid_argument("identification: nothing to estimate (every parameter fixed and initial_state: measured)");
  }
  if (estimation_samples < free_parameters) {
    throw std::invalid_argument("fewer samples than parameters: the estimation data have " +
                                std::to_string(estimation_samples) + " samples (" +
                                std::to_string(logs.size()) + " log(s), after the validation split) for " +
                                std::to_string(free_parameters) + " free parameters (" +
                                std::to_string(free_b) + " of B" +
                                (options.estimate_initial_state ? ", 2 initial states per log" : "") + ")");
  }

  // Equation-error start (always computed: it is reported as the baseline).
  EquationErrorData data;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    data.Append(EquationErrorDataFromLog(logs[l], setup.counts[l], options.input_hold, options.derivative));
  }
  result.equation_error = FitEquationError(data, options.fixed, options.fixed_value);
  result.start_from_equation_error = options.initial_from_equation_error;
  std::array<double, 6> start = options.initial_from_equation_error ? result.equation_error.B : options.initial;
  for (int i = 0; i < 6; ++i) {
    if (options.fixed[i]) {
      start[i] = options.fixed_value[i];
      continue;
    }
    if (!std::isfinite(start[i])) start[i] = options.initial[i];
    // An equation-error estimate outside the bounds (e.g. B4 < 0 from poor
    // derivatives) starts at the bound, nudged inside.
    if (start[i] < options.lower[i] || start[i] > options.upper[i]) {
      const double clamped = std::clamp(start[i], options.lower[i], options.upper[i]);
      result.notes.push_back(std::string("the equation-error start of ") + kParameterNames[i] + " = " +
                             Fmt(start[i]) + " is outside its bounds; starting at " + Fmt(clamped));
      start[i] = clamped;
    }
  }
  result.start = start;
  setup.B = start;

  // Pass 1: output weights 1/std(y) (unit-free, unless given); a robust loss
  // with an explicit scale applies already, an automatic scale waits for
  // the noise estimate.
  std::vector<double> all_u, all_w;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    all_u.insert(all_u.end(), logs[l].u.begin(), logs[l].u.begin() + setup.counts[l]);
    all_w.insert(all_w.end(), logs[l].omega.begin(), logs[l].omega.begin() + setup.counts[l]);
  }
  const double std_u = StdDev(all_u), std_w = StdDev(all_w);
  const double floor_u = std_u > 0 ? 1e-9 * std_u : 1e-12;
  const double floor_w = std_w > 0 ? 1e-9 * std_w : 1e-12;
  const bool auto_weights = !options.weights.has_value();
  const bool auto_scale = options.loss != LossType::kNone && !options.loss_scale.has_value();
  // Passes: with automatic weights or loss scale, the noise scale sigma_y
  // comes from the previous pass's residuals (robust MAD); passes repeat
  // until it settles (5 %), at most kMaxPasses.
  const bool adaptive = auto_weights || auto_scale;
  setup.weights = options.weights ? *options.weights
                                  : std::array<double, 2>{1.0 / std::max(std_u, floor_u),
                                                          1.0 / std::max(std_w, floor_w)};
  setup.loss = auto_scale ? LossType::kNone : options.loss;
  if (options.loss_scale) setup.loss_scale = {*options.loss_scale, *options.loss_scale};

  internal::OutputErrorSolution solution;
  std::array<double, 2> sigma{0.0, 0.0};
  int passes = 0;
  for (int pass = 1; pass <= (adaptive ? kMaxPasses : 1); ++pass) {
    std::ostringstream stage;
    stage << "output error";
    if (adaptive) stage << " (pass " << pass << ")";
    const std::string stage_name = stage.str();
    setup.progress = [&](int iteration, double cost) {
      if (progress) progress({stage_name, iteration, cost});
    };
    if (pass > 1) {
      std::vector<double> ru, rw;
      EstimationResiduals(setup, solution.B, solution.x0, &ru, &rw);
      const std::array<double, 2> next{std::max(RobustScale(ru), floor_u), std::max(RobustScale(rw), floor_w)};
      if (pass > 2 && std::abs(next[0] / sigma[0] - 1.0) < 0.05 && std::abs(next[1] / sigma[1] - 1.0) < 0.05) break;
      sigma = next;
      if (auto_weights) setup.weights = {1.0 / sigma[0], 1.0 / sigma[1]};
      if (auto_scale) {
        const double k = options.loss == LossType::kHuber ? kHuberK : kCauchyK;
        setup.loss = options.loss;
        setup.loss_scale = {k * sigma[0], k * sigma[1]};
      }
      setup.B = solution.B;
      setup.x0 = solution.x0;
    }
    solution = internal::SolveOutputError(setup, /*compute_covariance=*/!adaptive || pass > 1);
    ThrowIfCancelled();  // the solver aborts on the flag (SOLVER_ABORT)
    passes = pass;
    result.iterations += solution.iterations;
    if (solution.failed) {
      throw IdentificationError("Ceres failed in " + stage_name + " (" + solution.termination + "): " +
                                solution.message);
    }
  }
  result.passes = passes;
  result.B = solution.B;
  result.initial_cost = solution.initial_cost;
  result.final_cost = solution.final_cost;
  result.termination = solution.termination;
  result.message = solution.message;
  result.converged = solution.converged;
  result.weights = setup.weights;
  result.loss_scale = setup.loss == LossType::kNone ? std::array<double, 2>{0.0, 0.0} : setup.loss_scale;
  if (!solution.converged) {
    result.notes.push_back("Ceres stopped without convergence (" + solution.termination + "): " + solution.message);
  }
  {
    std::vector<double> ru, rw;
    EstimationResiduals(setup, solution.B, solution.x0, &ru, &rw);
    result.noise_sigma = {RobustScale(ru), RobustScale(rw)};
  }

  // Identifiability: singular values of the Jacobian with unit-norm columns
  // (so that units and parameter magnitudes do not matter).
  const Eigen::MatrixXd& J = solution.jacobian;
  const int p = static_cast<int>(J.cols());
  const int nb = static_cast<int>(solution.free_B.size());
  result.residuals = static_cast<std::size_t>(J.rows());
  result.free_parameters = static_cast<std::size_t>(p);
  std::array<bool, 6> identifiable;
  identifiable.fill(true);
  if (p > 0) {
    // A parameter whose effect is nil (a column that is zero up to round-off,
    // e.g. B5 when omega never leaves 0) is not identifiable whatever the
    // other columns do. "Nil" compares the effect of a unit (or 100 %, for
    // parameters above 1) change with that of the strongest parameter.
    std::vector<double> theta;
    for (int i : solution.free_B) theta.push_back(solution.B[i]);
    if (options.estimate_initial_state) {
      for (const auto& x0 : solution.x0) theta.insert(theta.end(), {x0[0], x0[1]});
    }
    std::vector<double> effect(p);
    double strongest = 0.0;
    for (int c = 0; c < p; ++c) {
      effect[c] = J.col(c).norm() * std::max(1.0, std::abs(theta[c]));
      if (std::isfinite(effect[c])) strongest = std::max(strongest, effect[c]);
    }
    Eigen::MatrixXd Jn = J;
    std::vector<bool> zero_column(p, false);
    for (int c = 0; c < p; ++c) {
      const double norm = J.col(c).norm();
      if (!(norm > 0) || !std::isfinite(norm) || !(effect[c] > kNegligibleEffect * strongest)) {
        zero_column[c] = true;
        Jn.col(c).setZero();
      } else {
        Jn.col(c) /= norm;
      }
    }
    const Eigen::MatrixXd R = Jn.householderQr().matrixQR().topRows(p).triangularView<Eigen::Upper>();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    result.singular_values.assign(sv.data(), sv.data() + sv.size());
    result.condition_number = sv[p - 1] > 0 ? sv[0] / sv[p - 1] : std::numeric_limits<double>::infinity();
    const double threshold = sv[0] / options.max_condition;
    std::vector<double> participation(p, 0.0);
    for (int j = 0; j < p; ++j) {
      if (sv[j] >= threshold) continue;
      for (int c = 0; c < p; ++c) participation[c] += svd.matrixV()(c, j) * svd.matrixV()(c, j);
    }
    for (int c = 0; c < nb; ++c) {
      if (zero_column[c] || participation[c] > 0.1) identifiable[solution.free_B[c]] = false;
    }
    bool x0_problem = false;
    for (int c = nb; c < p; ++c) x0_problem = x0_problem || zero_column[c] || participation[c] > 0.1;
    if (x0_problem) {
      result.notes.push_back("some initial velocities (u0, omega0) are not determined by the data");
    }
  }

  // Covariance from Ceres, scaled by the residual variance (the weights make
  // it ~1 when they match the noise).
  result.residual_variance = solution.residual_variance;
  result.covariance_ok = solution.covariance_ok;
  result.covariance_message = solution.covariance_message;
  if (solution.covariance_ok && solution.covariance_pseudo_inverse) {
    result.covariance_message += "; used the pseudo-inverse, intervals only for parameters outside the null space";
  }
  for (int i = 0; i < 6; ++i) {
    result.std_error[i] = kNaN;
    result.ci95[i] = {kNaN, kNaN};
    for (int j = 0; j < 6; ++j) result.correlation[i][j] = kNaN;
    const double span = std::max(1.0, std::abs(options.lower[i]));
    result.at_bound[i] = !options.fixed[i] &&
                         ((options.lower[i] > -1e300 && result.B[i] - options.lower[i] <= 1e-9 * span) ||
                          (options.upper[i] < 1e300 && options.upper[i] - result.B[i] <= 1e-9 * std::max(1.0, std::abs(options.upper[i]))));
    if (options.fixed[i]) {
      result.identifiable[i] = true;
      result.std_error[i] = 0.0;
      result.ci95[i] = {result.B[i], result.B[i]};
      continue;
    }
    result.identifiable[i] = identifiable[i] && solution.covariance_ok;
    if (!result.identifiable[i]) {
      result.not_identifiable.push_back(kParameterNames[i]);
      continue;
    }
    const double var = result.residual_variance * solution.covariance(i, i);
    result.std_error[i] = var >= 0 ? std::sqrt(var) : kNaN;
    if (!result.at_bound[i]) {
      result.ci95[i] = {result.B[i] - kZ95 * result.std_error[i], result.B[i] + kZ95 * result.std_error[i]};
    } else {
      result.notes.push_back(std::string(kParameterNames[i]) + " ended at its bound " + Fmt(result.B[i]) +
                             "; its interval is not meaningful");
    }
  }
  auto estimated = [&](int a) { return !options.fixed[a] && result.identifiable[a]; };
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (!estimated(i) || !estimated(j)) continue;
      const double d = std::sqrt(solution.covariance(i, i) * solution.covariance(j, j));
      result.correlation[i][j] = d > 0 ? solution.covariance(i, j) / d : kNaN;
      result.covariance[i][j] = result.residual_variance * solution.covariance(i, j);
    }
  }
  if (!result.not_identifiable.empty()) {
    std::string names;
    for (const auto& n : result.not_identifiable) names += (names.empty() ? "" : ", ") + n;
    std::ostringstream note;
    note << "not identifiable from these logs: " << names << " (condition number of the scaled Jacobian "
         << Fmt(result.condition_number) << ", limit " << Fmt(options.max_condition)
         << "); their values are arbitrary and get no interval; excite the terms they multiply "
            "(B3: omega^2 in the u equation, B5: u*omega in the omega equation) or fix them";
    if (!solution.covariance_ok) note << "; " << solution.covariance_message;
    result.notes.push_back(note.str());
  }

  // Validation: free-run simulation of every whole log from its initial
  // state; the fit is taken on the samples after the split.
  std::vector<double> yu, yu_hat, yw, yw_hat;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    LogFit& fit = result.logs[l];
    fit.x0 = solution.x0[l];
    Simulate(logs[l], logs[l].size(), result.B, fit.x0, options.input_hold, options.max_step, &fit.u_sim,
             &fit.omega_sim);
    const std::size_t from = options.validation_fraction > 0 ? fit.estimation_samples : 0;
    std::vector<double> lu, lu_hat, lw, lw_hat;
    for (std::size_t k = from; k < logs[l].size(); ++k) {
      lu.push_back(logs[l].u[k]);
      lu_hat.push_back(fit.u_sim[k]);
      lw.push_back(logs[l].omega[k]);
      lw_hat.push_back(fit.omega_sim[k]);
    }
    fit.fit_u = FitPercent(lu, lu_hat);
    fit.fit_omega = FitPercent(lw, lw_hat);
    yu.insert(yu.end(), lu.begin(), lu.end());
    yu_hat.insert(yu_hat.end(), lu_hat.begin(), lu_hat.end());
    yw.insert(yw.end(), lw.begin(), lw.end());
    yw_hat.insert(yw_hat.end(), lw_hat.begin(), lw_hat.end());
  }
  result.fit_on_validation = options.validation_fraction > 0;
  result.fit_u = FitPercent(yu, yu_hat);
  result.fit_omega = FitPercent(yw, yw_hat);
  if (!result.fit_on_validation) result.notes.push_back("validation_fraction is 0: the fit is measured on the estimation data");

  // Residual analysis on the same samples as the fit: e = measured -
  // simulated, inputs = the held commands at the measurement stamps.
  {
    std::vector<ResidualSegment> segments;
    std::vector<double> steps;
    for (std::size_t l = 0; l < logs.size(); ++l) {
      const LogFit& fit = result.logs[l];
      const std::size_t from = options.validation_fraction > 0 ? fit.estimation_samples : 0;
      ResidualSegment seg;
      std::size_t hint = 0;
      for (std::size_t k = from; k < logs[l].size(); ++k) {
        seg.e_u.push_back(logs[l].u[k] - fit.u_sim[k]);
        seg.e_omega.push_back(logs[l].omega[k] - fit.omega_sim[k]);
        const std::array<double, 2> in = CommandAt(logs[l].command, logs[l].t[k], options.input_hold, &hint);
        seg.u_ref.push_back(in[0]);
        seg.omega_ref.push_back(in[1]);
        if (k > from) steps.push_back(logs[l].t[k] - logs[l].t[k - 1]);
      }
      segments.push_back(std::move(seg));
    }
    result.residual_analysis = AnalyseResiduals(segments, options.residual_max_lag, Median(steps));
  }

  // Acceptance: a model that does not reproduce the validation data, or
  // whose parameters the data do not determine, must not become a plant.
  const std::string part = result.fit_on_validation ? "validation" : "estimation";
  for (int y = 0; y < 2; ++y) {
    const double fit = y == 0 ? result.fit_u : result.fit_omega;
    const char* name = y == 0 ? "u" : "omega";
    if (!(fit >= options.min_fit_percent)) {
      result.unusable_reasons.push_back(std::string("the ") + part + " fit of " + name + " is " +
                                        (std::isfinite(fit) ? Fmt(fit) + " %" : std::string("undefined (constant data)")) +
                                        ", below min_fit_percent = " + Fmt(options.min_fit_percent) + " %");
    }
  }
  if (free_b > 0 && 2 * static_cast<int>(result.not_identifiable.size()) > free_b) {
    result.unusable_reasons.push_back(std::to_string(result.not_identifiable.size()) + " of the " +
                                      std::to_string(free_b) + " free parameters are not identifiable");
  }
  result.usable = result.unusable_reasons.empty();
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace cleggtune
