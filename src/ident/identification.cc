#include "cleggtune/ident/identification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/ident/platform_simulation.h"
#include "ident/identification_stages.h"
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
  if (!(input_delay >= 0 && std::isfinite(input_delay))) why << "input_delay = " << input_delay << " must be >= 0; ";
  if (!(input_delay_bounds[0] >= 0 && input_delay_bounds[0] < input_delay_bounds[1] &&
        std::isfinite(input_delay_bounds[1])))
    why << "input_delay_bounds [" << input_delay_bounds[0] << ", " << input_delay_bounds[1]
        << "] must satisfy 0 <= min < max; ";
  if (!(input_delay_step >= 0 && std::isfinite(input_delay_step)))
    why << "input_delay_step = " << input_delay_step << " must be >= 0; ";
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

namespace internal {

IdentificationData PrepareData(const std::vector<PlatformLog>& logs, const IdentificationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("identification: " + error);
  if (logs.empty()) throw std::invalid_argument("identification: no logs");
  for (std::size_t l = 0; l < logs.size(); ++l) CheckLog(logs[l], l);

  // Estimation / validation split: the last `validation_fraction` of each
  // log's time span is kept for validation.
  IdentificationData data;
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
    data.estimation_samples += count;
    data.logs.push_back(std::move(fit));
  }
  for (bool f : options.fixed) data.free_b += f ? 0 : 1;
  data.free_parameters = data.free_b + (options.estimate_initial_state ? 2 * logs.size() : 0);
  if (data.free_parameters == 0) {
    throw std::invalid_argument("identification: nothing to estimate (every parameter fixed and initial_state: measured)");
  }
  if (data.estimation_samples < data.free_parameters) {
    throw std::invalid_argument("fewer samples than parameters: the estimation data have " +
                                std::to_string(data.estimation_samples) + " samples (" +
                                std::to_string(logs.size()) + " log(s), after the validation split) for " +
                                std::to_string(data.free_parameters) + " free parameters (" +
                                std::to_string(data.free_b) + " of B" +
                                (options.estimate_initial_state ? ", 2 initial states per log" : "") + ")");
  }
  return data;
}

StartingPoint EquationErrorStart(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                                 const IdentificationOptions& options) {
  StartingPoint out;
  EquationErrorData equations;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    equations.Append(EquationErrorDataFromLog(logs[l], data.logs[l].estimation_samples, options.input_hold,
                                              options.derivative));
  }
  out.equation_error = FitEquationError(equations, options.fixed, options.fixed_value);
  out.from_equation_error = options.initial_from_equation_error;
  std::array<double, 6> start = options.initial_from_equation_error ? out.equation_error.B : options.initial;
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
      out.notes.push_back(std::string("the equation-error start of ") + kParameterNames[i] + " = " + Fmt(start[i]) +
                          " is outside its bounds; starting at " + Fmt(clamped));
      start[i] = clamped;
    }
  }
  out.B = start;
  return out;
}

namespace {

// The first pass's problem: weights 1/std(y) (unless given), a robust loss
// only with an explicit scale; `floor` gets the least noise scales.
OutputErrorSetup FirstPassSetup(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                                const std::array<double, 6>& start, const IdentificationOptions& options,
                                std::array<double, 2>* floor) {
  OutputErrorSetup setup;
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
  for (std::size_t l = 0; l < logs.size(); ++l) {
    setup.logs.push_back(&logs[l]);
    setup.counts.push_back(data.logs[l].estimation_samples);
    setup.x0.push_back({logs[l].u[0], logs[l].omega[0]});
  }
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
  *floor = {floor_u, floor_w};
  const bool auto_scale = options.loss != LossType::kNone && !options.loss_scale.has_value();
  setup.weights = options.weights ? *options.weights
                                  : std::array<double, 2>{1.0 / std::max(std_u, floor_u),
                                                          1.0 / std::max(std_w, floor_w)};
  setup.loss = auto_scale ? LossType::kNone : options.loss;
  if (options.loss_scale) setup.loss_scale = {*options.loss_scale, *options.loss_scale};
  return setup;
}

}  // namespace

OutputErrorFit FitOutputError(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                              const std::array<double, 6>& start, const IdentificationOptions& options,
                              const IdentificationCallback& progress) {
  std::array<double, 2> floor{};
  OutputErrorSetup setup = FirstPassSetup(logs, data, start, options, &floor);
  const double floor_u = floor[0], floor_w = floor[1];
  const bool auto_weights = !options.weights.has_value();
  const bool auto_scale = options.loss != LossType::kNone && !options.loss_scale.has_value();
  // Passes: with automatic weights or loss scale, the noise scale sigma_y
  // comes from the previous pass's residuals (robust MAD); passes repeat
  // until it settles (5 %), at most kMaxPasses.
  const bool adaptive = auto_weights || auto_scale;

  OutputErrorFit out;
  OutputErrorSolution& solution = out.solution;
  std::array<double, 2> sigma{0.0, 0.0};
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
    solution = SolveOutputError(setup, /*compute_covariance=*/!adaptive || pass > 1);
    ThrowIfCancelled();  // the solver aborts on the flag (SOLVER_ABORT)
    out.passes = pass;
    out.iterations += solution.iterations;
    if (solution.failed) {
      throw IdentificationError("Ceres failed in " + stage_name + " (" + solution.termination + "): " +
                                solution.message);
    }
  }
  out.weights = setup.weights;
  out.loss_scale = setup.loss == LossType::kNone ? std::array<double, 2>{0.0, 0.0} : setup.loss_scale;
  if (!solution.converged) {
    out.notes.push_back("Ceres stopped without convergence (" + solution.termination + "): " + solution.message);
  }
  std::vector<double> ru, rw;
  EstimationResiduals(setup, solution.B, solution.x0, &ru, &rw);
  out.noise_sigma = {RobustScale(ru), RobustScale(rw)};
  out.residual_std = {StdDev(ru), StdDev(rw)};
  out.setup = setup;
  return out;
}

void ShiftCommands(const std::vector<PlatformLog>& logs, double delay, std::vector<PlatformLog>* shifted) {
  if (shifted->size() != logs.size()) *shifted = logs;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const CommandSeries& in = logs[l].command;
    CommandSeries& out = (*shifted)[l].command;
    if (!(delay > 0)) {
      out = in;
      continue;
    }
    // Before the first command arrives the platform has no input (as the
    // simulation of plant.input_delay holds zeros until the first arrival).
    const std::size_t n = in.size();
    out.t.resize(n + 1);
    out.u_ref.resize(n + 1);
    out.omega_ref.resize(n + 1);
    out.t[0] = in.t[0];
    out.u_ref[0] = 0.0;
    out.omega_ref[0] = 0.0;
    for (std::size_t c = 0; c < n; ++c) {
      out.t[c + 1] = in.t[c] + delay;
      out.u_ref[c + 1] = in.u_ref[c];
      out.omega_ref[c + 1] = in.omega_ref[c];
    }
  }
}

namespace {

// The auto grid step: the median measurement interval, widened to at most
// 100 intervals over the bounds.
double DelayGridStep(const std::vector<PlatformLog>& logs, const IdentificationOptions& options) {
  const double span = options.input_delay_bounds[1] - options.input_delay_bounds[0];
  double step = options.input_delay_step;
  if (!(step > 0)) {
    std::vector<double> dt;
    for (const PlatformLog& log : logs) {
      for (std::size_t k = 1; k < log.size(); ++k) dt.push_back(log.t[k] - log.t[k - 1]);
    }
    step = std::max(Median(dt), span / 100.0);
  }
  return std::min(step, span);
}

}  // namespace

DelayProfile ProfileInputDelay(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                               const std::array<double, 6>& start, const IdentificationOptions& options,
                               const IdentificationCallback& progress) {
  DelayProfile out;
  const double lo = options.input_delay_bounds[0], hi = options.input_delay_bounds[1];
  out.step = DelayGridStep(logs, options);
  const int n = static_cast<int>(std::ceil((hi - lo) / out.step - 1e-9));
  for (int i = 0; i <= n; ++i) out.grid.push_back(std::min(hi, lo + i * out.step));
  std::vector<PlatformLog> work;
  ShiftCommands(logs, out.grid.front(), &work);
  std::array<double, 2> floor{};
  OutputErrorSetup setup = FirstPassSetup(work, data, start, options, &floor);
  setup.max_iterations = std::min(options.max_iterations, 10);
  const std::array<double, 6> B0 = setup.B;
  const std::vector<std::array<double, 2>> x00 = setup.x0;
  double best = std::numeric_limits<double>::infinity();
  std::string first_failure;
  for (std::size_t i = 0; i < out.grid.size(); ++i) {
    ShiftCommands(logs, out.grid[i], &work);
    std::ostringstream stage;
    stage << "input delay profile (d = " << Fmt(out.grid[i]) << " s, " << i + 1 << "/" << out.grid.size() << ")";
    const std::string stage_name = stage.str();
    setup.progress = [&](int iteration, double cost) {
      if (progress) progress({stage_name, iteration, cost});
    };
    OutputErrorSolution solution = SolveOutputError(setup, /*compute_covariance=*/false);
    ThrowIfCancelled();
    ++out.fits;
    out.iterations += solution.iterations;
    const bool ok = !solution.failed && std::isfinite(solution.final_cost);
    out.cost.push_back(ok ? solution.final_cost : std::numeric_limits<double>::infinity());
    if (ok) {
      // Warm start of the next point; a failed point restarts from the start.
      setup.B = solution.B;
      setup.x0 = solution.x0;
      if (solution.final_cost < best) {
        best = solution.final_cost;
        out.best = i;
        out.B = solution.B;
      }
    } else {
      if (first_failure.empty()) first_failure = "(" + solution.termination + "): " + solution.message;
      setup.B = B0;
      setup.x0 = x00;
    }
  }
  if (!std::isfinite(best)) {
    throw IdentificationError("Ceres failed in output error at every point of the input-delay profile " +
                              first_failure);
  }
  return out;
}

DelayRefinement RefineInputDelay(const std::vector<PlatformLog>& logs, const OutputErrorFit& fit, double d0,
                                 double step, const IdentificationOptions& options,
                                 const IdentificationCallback& progress) {
  DelayRefinement out;
  const double lo = options.input_delay_bounds[0], hi = options.input_delay_bounds[1];
  std::vector<PlatformLog> work;
  ShiftCommands(logs, d0, &work);
  OutputErrorSetup setup = fit.setup;
  for (std::size_t l = 0; l < logs.size(); ++l) setup.logs[l] = &work[l];
  setup.B = fit.solution.B;
  setup.x0 = fit.solution.x0;
  std::string stage_name = "input delay refinement";
  setup.progress = [&](int iteration, double cost) {
    if (progress) progress({stage_name, iteration, cost});
  };
  // The profile cost at d, warm-started from the best point so far.
  std::array<double, 6> best_B = setup.B;
  std::vector<std::array<double, 2>> best_x0 = setup.x0;
  double best_d = d0;
  double best_cost = std::numeric_limits<double>::infinity();
  auto profile = [&](double d) {
    ShiftCommands(logs, d, &work);
    setup.B = best_B;
    setup.x0 = best_x0;
    const OutputErrorSolution s = SolveOutputError(setup, /*compute_covariance=*/false);
    ThrowIfCancelled();
    ++out.fits;
    out.iterations += s.iterations;
    const double cost = !s.failed && std::isfinite(s.final_cost) ? s.final_cost : std::numeric_limits<double>::infinity();
    if (cost < best_cost) {
      best_cost = cost;
      best_d = d;
      best_B = s.B;
      best_x0 = s.x0;
    }
    return cost;
  };
  const double f0 = profile(d0);
  (void)f0;
  // Brent's method (Brent 1973, ch. 5: golden section with parabolic
  // steps) on [a, b], the grid intervals around d0. The cost is continuous
  // but has a kink wherever a shifted command stamp crosses a measurement
  // stamp; Brent needs no derivative, only a minimum inside the bracket.
  double a = std::max(lo, d0 - step), b = std::min(hi, d0 + step);
  constexpr double kGolden = 0.3819660112501051;
  constexpr double kTolerance = 1e-5;  // s
  double x = d0, w = d0, v = d0;
  double fx = best_cost, fw = fx, fv = fx;
  double e = 0.0, dstep = 0.0;
  for (int iteration = 0; iteration < 40; ++iteration) {
    const double m = 0.5 * (a + b);
    const double tol1 = kTolerance, tol2 = 2.0 * tol1;
    if (std::abs(x - m) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double e_old = e;
      e = dstep;
      if (std::abs(p) < std::abs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
        dstep = p / q;
        const double u = x + dstep;
        if (u - a < tol2 || b - u < tol2) dstep = x < m ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x < m ? b : a) - x;
      dstep = kGolden * e;
    }
    const double u = std::abs(dstep) >= tol1 ? x + dstep : x + (dstep > 0 ? tol1 : -tol1);
    const double fu = profile(u);
    if (fu <= fx) {
      if (u < x) b = x;
      else a = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u;
      else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  // A bound that closes the bracket is a candidate itself (Brent never
  // evaluates the ends): a latency-free log has its minimum at d = 0.
  if (d0 - step <= lo && best_d != lo) profile(lo);
  if (d0 + step >= hi && best_d != hi) profile(hi);

  // The fit at the chosen d, with the covariance of B, and the column of d.
  stage_name = "input delay (final fit)";
  ShiftCommands(logs, best_d, &work);
  setup.B = best_B;
  setup.x0 = best_x0;
  out.solution = SolveOutputError(setup, /*compute_covariance=*/true);
  ThrowIfCancelled();
  ++out.fits;
  out.iterations += out.solution.iterations;
  if (out.solution.failed) {
    throw IdentificationError("Ceres failed in the final fit at input delay " + Fmt(best_d) + " s (" +
                              out.solution.termination + "): " + out.solution.message);
  }
  out.delay = best_d;
  // Central difference over +-h: the residuals are piecewise smooth in d
  // (kinks where a shifted command crosses a measurement, 50 ms apart per
  // residual for 20-Hz commands), so h = 0.5 ms averages at most one kink.
  const double h = 5e-4;
  ShiftCommands(logs, best_d + h, &work);
  const Eigen::VectorXd plus = OutputErrorResiduals(setup, out.solution.B, out.solution.x0);
  ShiftCommands(logs, best_d - h, &work);
  const Eigen::VectorXd minus = OutputErrorResiduals(setup, out.solution.B, out.solution.x0);
  out.delay_column = (plus - minus) / (2.0 * h);
  return out;
}

Uncertainty AnalyseUncertainty(const OutputErrorFit& fit, const IdentificationOptions& options,
                               const Eigen::VectorXd* delay_column, double delay) {
  const OutputErrorSolution& solution = fit.solution;
  const std::array<double, 6>& B = solution.B;
  Uncertainty out;
  // Identifiability: singular values of the Jacobian with unit-norm columns
  // (so that units and parameter magnitudes do not matter).
  const Eigen::MatrixXd& J = solution.jacobian;
  const int p = static_cast<int>(J.cols());
  const int nb = static_cast<int>(solution.free_B.size());
  out.residuals = static_cast<std::size_t>(J.rows());
  out.free_parameters = static_cast<std::size_t>(p);
  std::array<bool, 6> identifiable;
  identifiable.fill(true);
  if (p > 0) {
    // A parameter whose effect is nil (a column that is zero up to round-off,
    // e.g. B5 when omega never leaves 0) is not identifiable whatever the
    // other columns do. "Nil" compares the effect of a unit (or 100 %, for
    // parameters above 1) change with that of the strongest parameter.
    std::vector<double> theta;
    for (int i : solution.free_B) theta.push_back(B[i]);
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
    out.singular_values.assign(sv.data(), sv.data() + sv.size());
    out.condition_number = sv[p - 1] > 0 ? sv[0] / sv[p - 1] : std::numeric_limits<double>::infinity();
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
      out.notes.push_back("some initial velocities (u0, omega0) are not determined by the data");
    }
  }

  // Covariance from Ceres, scaled by the residual variance (the weights make
  // it ~1 when they match the noise). With an estimated input delay, the
  // joint covariance of (B, x0, d) from the Jacobian with d's column
  // appended (the same (J^T J)^-1 Ceres computes, one column more), so
  // that B's intervals include what d's uncertainty costs them.
  Eigen::Matrix<double, 6, 6> cov = solution.covariance;
  out.input_delay.estimated = delay_column != nullptr;
  out.input_delay.value = delay;
  for (int i = 0; i < 6; ++i) out.input_delay.correlation[i] = kNaN;
  out.input_delay.std_error = delay_column ? kNaN : 0.0;
  out.input_delay.ci95 = delay_column ? std::array<double, 2>{kNaN, kNaN} : std::array<double, 2>{delay, delay};
  double var_d = 0.0;
  Eigen::Matrix<double, 6, 1> cov_dB = Eigen::Matrix<double, 6, 1>::Zero();
  bool delay_ok = false;
  if (delay_column && delay_column->size() == J.rows() && delay_column->allFinite() && p > 0) {
    Eigen::MatrixXd Jd(J.rows(), p + 1);
    Jd << J, *delay_column;
    const double norm_d = delay_column->norm();
    double strongest = 0.0;
    for (int c = 0; c < p; ++c) strongest = std::max(strongest, J.col(c).norm());
    // d's effect: a 10 ms change against the strongest parameter's unit change.
    if (norm_d * 0.01 > kNegligibleEffect * strongest) {
      const Eigen::MatrixXd JtJ = Jd.transpose() * Jd;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(JtJ);
      const Eigen::VectorXd lambda = eig.eigenvalues();
      const double lmax = lambda.maxCoeff();
      Eigen::VectorXd inv = Eigen::VectorXd::Zero(lambda.size());
      for (int k = 0; k < lambda.size(); ++k) inv[k] = lambda[k] > 1e-14 * lmax ? 1.0 / lambda[k] : 0.0;
      Eigen::MatrixXd C = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
      C = (0.5 * (C + C.transpose())).eval();  // exactly symmetric
      if (C.allFinite() && C(p, p) > 0) {
        delay_ok = true;
        for (int a = 0; a < nb; ++a) {
          for (int b = 0; b < nb; ++b) cov(solution.free_B[a], solution.free_B[b]) = C(a, b);
          cov_dB[solution.free_B[a]] = C(a, p);
        }
        var_d = C(p, p);
      }
    }
    if (!delay_ok) out.notes.push_back("the input delay is not determined by these logs (the outputs do not change with it)");
  }
  out.residual_variance = solution.residual_variance;
  out.covariance_ok = solution.covariance_ok;
  out.covariance_message = solution.covariance_message;
  if (solution.covariance_ok && solution.covariance_pseudo_inverse) {
    out.covariance_message += "; used the pseudo-inverse, intervals only for parameters outside the null space";
  }
  for (int i = 0; i < 6; ++i) {
    out.std_error[i] = kNaN;
    out.ci95[i] = {kNaN, kNaN};
    for (int j = 0; j < 6; ++j) out.correlation[i][j] = kNaN;
    const double span = std::max(1.0, std::abs(options.lower[i]));
    out.at_bound[i] = !options.fixed[i] &&
                      ((options.lower[i] > -1e300 && B[i] - options.lower[i] <= 1e-9 * span) ||
                       (options.upper[i] < 1e300 && options.upper[i] - B[i] <= 1e-9 * std::max(1.0, std::abs(options.upper[i]))));
    if (options.fixed[i]) {
      out.identifiable[i] = true;
      out.std_error[i] = 0.0;
      out.ci95[i] = {B[i], B[i]};
      continue;
    }
    out.identifiable[i] = identifiable[i] && solution.covariance_ok;
    if (!out.identifiable[i]) {
      out.not_identifiable.push_back(kParameterNames[i]);
      continue;
    }
    const double var = out.residual_variance * cov(i, i);
    out.std_error[i] = var >= 0 ? std::sqrt(var) : kNaN;
    if (!out.at_bound[i]) {
      out.ci95[i] = {B[i] - kZ95 * out.std_error[i], B[i] + kZ95 * out.std_error[i]};
    } else {
      out.notes.push_back(std::string(kParameterNames[i]) + " ended at its bound " + Fmt(B[i]) +
                          "; its interval is not meaningful");
    }
  }
  auto estimated = [&](int a) { return !options.fixed[a] && out.identifiable[a]; };
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (!estimated(i) || !estimated(j)) continue;
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      out.correlation[i][j] = d > 0 ? cov(i, j) / d : kNaN;
      out.covariance[i][j] = out.residual_variance * cov(i, j);
    }
  }
  if (delay_ok) {
    IdentificationResult::InputDelay& d = out.input_delay;
    d.covariance_ok = solution.covariance_ok;
    d.variance = out.residual_variance * var_d;
    d.std_error = std::sqrt(d.variance);
    const double lo = options.input_delay_bounds[0], hi = options.input_delay_bounds[1];
    d.at_bound = delay - lo <= 1e-9 || hi - delay <= 1e-9;
    // The normal interval, clipped to the bounds (one-sided at a bound).
    d.ci95 = {std::max(lo, delay - kZ95 * d.std_error), std::min(hi, delay + kZ95 * d.std_error)};
    for (int i = 0; i < 6; ++i) {
      if (!estimated(i)) continue;
      d.covariance_B[i] = out.residual_variance * cov_dB[i];
      const double s = std::sqrt(cov(i, i) * var_d);
      d.correlation[i] = s > 0 ? cov_dB[i] / s : kNaN;
    }
  }
  if (!out.not_identifiable.empty()) {
    std::string names;
    for (const auto& n : out.not_identifiable) names += (names.empty() ? "" : ", ") + n;
    std::ostringstream note;
    note << "not identifiable from these logs: " << names << " (condition number of the scaled Jacobian "
         << Fmt(out.condition_number) << ", limit " << Fmt(options.max_condition)
         << "); their values are arbitrary and get no interval; excite the terms they multiply "
            "(B3: omega^2 in the u equation, B5: u*omega in the omega equation) or fix them";
    if (!solution.covariance_ok) note << "; " << solution.covariance_message;
    out.notes.push_back(note.str());
  }
  return out;
}

ValidationFit ValidateFit(const std::vector<PlatformLog>& logs, const IdentificationData& data,
                          const std::array<double, 6>& B, const std::vector<std::array<double, 2>>& x0,
                          const IdentificationOptions& options) {
  // Free-run simulation of every whole log from its initial state; the fit
  // is taken on the samples after the split.
  ValidationFit out;
  out.logs = data.logs;
  std::vector<double> yu, yu_hat, yw, yw_hat;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    LogFit& fit = out.logs[l];
    fit.x0 = x0[l];
    Simulate(logs[l], logs[l].size(), B, fit.x0, options.input_hold, options.max_step, &fit.u_sim, &fit.omega_sim);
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
  out.fit_on_validation = options.validation_fraction > 0;
  out.fit_u = FitPercent(yu, yu_hat);
  out.fit_omega = FitPercent(yw, yw_hat);
  if (!out.fit_on_validation) out.notes.push_back("validation_fraction is 0: the fit is measured on the estimation data");
  return out;
}

ResidualAnalysis AnalyseFitResiduals(const std::vector<PlatformLog>& logs, const std::vector<LogFit>& fits,
                                     const IdentificationOptions& options) {
  // e = measured - simulated, inputs = the held commands at the measurement
  // stamps.
  std::vector<ResidualSegment> segments;
  std::vector<double> steps;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const LogFit& fit = fits[l];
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
  return AnalyseResiduals(segments, options.residual_max_lag, Median(steps));
}

Acceptance Accept(double fit_u, double fit_omega, bool fit_on_validation, std::size_t not_identifiable, int free_b,
                  const IdentificationOptions& options, const ResidualAnalysis& residuals) {
  // A model that does not reproduce the validation data, or whose parameters
  // the data do not determine, must not become a plant.
  Acceptance out;
  const std::string part = fit_on_validation ? "validation" : "estimation";
  for (int y = 0; y < 2; ++y) {
    const double fit = y == 0 ? fit_u : fit_omega;
    const char* name = y == 0 ? "u" : "omega";
    if (!(fit >= options.min_fit_percent)) {
      out.reasons.push_back(std::string("the ") + part + " fit of " + name + " is " +
                            (std::isfinite(fit) ? Fmt(fit) + " %" : std::string("undefined (constant data)")) +
                            ", below min_fit_percent = " + Fmt(options.min_fit_percent) + " %");
    }
  }
  if (free_b > 0 && 2 * static_cast<int>(not_identifiable) > free_b) {
    out.reasons.push_back(std::to_string(not_identifiable) + " of the " + std::to_string(free_b) +
                          " free parameters are not identifiable");
  }
  // Residuals that follow the inputs mean the model misses how the inputs
  // act (a delay, a wrong time base, unmodelled dynamics): its B are biased
  // however good the fit looks.
  if (residuals.computed && !residuals.independent_joint) {
    std::string which;
    for (const auto& row : residuals.cross) {
      for (const CorrelationCurve& c : row) {
        if (!c.joint_pass)
          which += (which.empty() ? "" : ", ") + c.name + " (joint test S = " + Fmt(c.joint_statistic) +
                   " above the 99 % limit " + Fmt(c.joint_limit) + " of chi^2(" + std::to_string(c.joint_dof) + "); " +
                   std::to_string(c.outside) + " of " + std::to_string(c.lags.size()) + " lags beyond the 99 % band)";
      }
    }
    const std::string what = "the residuals are correlated with the inputs: " + which;
    if (options.accept_correlated_residuals) {
      out.notes.push_back(what + "; accepted because identification.accept_correlated_residuals is true");
    } else {
      out.reasons.push_back(what + " (a timing or model error: try input_delay: estimate, or set "
                                   "identification.accept_correlated_residuals: true to accept the model anyway)");
    }
  }
  out.usable = out.reasons.empty();
  return out;
}

}  // namespace internal

IdentificationResult IdentifyPlatform(const std::vector<PlatformLog>& logs,
                                      const IdentificationOptions& options,
                                      const IdentificationCallback& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  const internal::IdentificationData data = internal::PrepareData(logs, options);
  IdentificationResult result;
  result.fixed = options.fixed;
  const auto add_notes = [&result](const std::vector<std::string>& notes) {
    result.notes.insert(result.notes.end(), notes.begin(), notes.end());
  };

  // The input delay: the logs with the commands shifted by d, at the fixed
  // value, or (estimated) from the profile's best grid point, refined after
  // the output-error passes have set the weights.
  const bool estimate_delay = options.estimate_input_delay;
  std::vector<PlatformLog> shifted;
  internal::ShiftCommands(logs, estimate_delay ? options.input_delay_bounds[0] : options.input_delay, &shifted);

  const internal::StartingPoint start = internal::EquationErrorStart(shifted, data, options);
  result.equation_error = start.equation_error;
  result.start_from_equation_error = start.from_equation_error;
  result.start = start.B;
  add_notes(start.notes);

  std::array<double, 6> fit_start = start.B;
  double delay = options.input_delay;
  internal::DelayProfile profile;
  const auto search_t0 = std::chrono::steady_clock::now();
  if (estimate_delay) {
    profile = internal::ProfileInputDelay(logs, data, start.B, options, progress);
    delay = profile.grid[profile.best];
    fit_start = profile.B;
    internal::ShiftCommands(logs, delay, &shifted);
  }

  internal::OutputErrorFit fit = internal::FitOutputError(shifted, data, fit_start, options, progress);
  internal::DelayRefinement refinement;
  if (estimate_delay) {
    refinement = internal::RefineInputDelay(logs, fit, delay, profile.step, options, progress);
    delay = refinement.delay;
    internal::ShiftCommands(logs, delay, &shifted);
    fit.solution = refinement.solution;
    fit.iterations += refinement.iterations;
    // The noise figures at the final d.
    std::vector<double> ru, rw;
    for (std::size_t l = 0; l < shifted.size(); ++l) fit.setup.logs[l] = &shifted[l];
    EstimationResiduals(fit.setup, fit.solution.B, fit.solution.x0, &ru, &rw);
    fit.noise_sigma = {RobustScale(ru), RobustScale(rw)};
    fit.residual_std = {StdDev(ru), StdDev(rw)};
    result.input_delay.grid = profile.grid;
    result.input_delay.grid_cost = profile.cost;
    result.input_delay.grid_step = profile.step;
    result.input_delay.fits = profile.fits + refinement.fits;
    result.input_delay.search_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - search_t0).count();
  }
  const internal::OutputErrorSolution& solution = fit.solution;
  result.passes = fit.passes;
  result.iterations = fit.iterations + profile.iterations;
  result.B = solution.B;
  result.initial_cost = solution.initial_cost;
  result.final_cost = solution.final_cost;
  result.termination = solution.termination;
  result.message = solution.message;
  result.converged = solution.converged;
  result.weights = fit.weights;
  result.loss_scale = fit.loss_scale;
  result.noise_sigma = fit.noise_sigma;
  result.residual_std = fit.residual_std;
  add_notes(fit.notes);

  internal::Uncertainty u = internal::AnalyseUncertainty(
      fit, options, estimate_delay ? &refinement.delay_column : nullptr, delay);
  {
    // The search's record, then the uncertainty's figures.
    IdentificationResult::InputDelay d = u.input_delay;
    d.grid = std::move(result.input_delay.grid);
    d.grid_cost = std::move(result.input_delay.grid_cost);
    d.grid_step = result.input_delay.grid_step;
    d.fits = result.input_delay.fits;
    d.search_ms = result.input_delay.search_ms;
    result.input_delay = std::move(d);
  }
  if (estimate_delay && result.input_delay.at_bound) {
    add_notes({"the input delay " + Fmt(delay) + " s is on a bound of input_delay_bounds [" +
               Fmt(options.input_delay_bounds[0]) + ", " + Fmt(options.input_delay_bounds[1]) +
               "] s; its interval is one-sided"});
  }
  result.identifiable = u.identifiable;
  result.std_error = u.std_error;
  result.ci95 = u.ci95;
  result.at_bound = u.at_bound;
  result.correlation = u.correlation;
  result.covariance = u.covariance;
  result.not_identifiable = std::move(u.not_identifiable);
  result.singular_values = std::move(u.singular_values);
  result.condition_number = u.condition_number;
  result.residuals = u.residuals;
  result.free_parameters = u.free_parameters;
  result.covariance_ok = u.covariance_ok;
  result.covariance_message = std::move(u.covariance_message);
  result.residual_variance = u.residual_variance;
  add_notes(u.notes);

  internal::ValidationFit validation = internal::ValidateFit(shifted, data, result.B, solution.x0, options);
  result.logs = std::move(validation.logs);
  result.fit_on_validation = validation.fit_on_validation;
  result.fit_u = validation.fit_u;
  result.fit_omega = validation.fit_omega;
  add_notes(validation.notes);

  result.residual_analysis = internal::AnalyseFitResiduals(shifted, result.logs, options);

  internal::Acceptance acceptance = internal::Accept(result.fit_u, result.fit_omega, result.fit_on_validation,
                                                     result.not_identifiable.size(), data.free_b, options,
                                                     result.residual_analysis);
  add_notes(acceptance.notes);
  result.usable = acceptance.usable;
  result.unusable_reasons = std::move(acceptance.reasons);
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace cleggtune
