// The only file that calls NLopt (its C API: return codes instead of the C++
// header's exceptions, and nothing of NLopt in include/).
#include "tuning/nlopt_search.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>

namespace cleggtune::tuning::internal {
namespace {

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

void Check(nlopt_result result, const char* call, nlopt_opt opt) {
  if (result >= 0) return;
  const char* msg = opt ? nlopt_get_errmsg(opt) : nullptr;
  throw std::runtime_error(std::string(call) + " failed: " + nlopt_result_to_string(result) +
                           (msg ? std::string(" (") + msg + ")" : std::string()));
}

// State shared by the objective and constraint callbacks of one call. NLopt
// asks for f(x) and then c(x) at the same x; the memo makes that one
// evaluation.
struct CallbackData {
  const NloptProblem* problem = nullptr;
  nlopt_opt opt = nullptr;
  std::vector<double> memo_x;
  double memo_f = 0.0;
  std::vector<double> memo_c;
  bool memo_valid = false;
  bool stopped = false;
  std::exception_ptr error;

  bool Evaluate(const double* x) {
    const std::size_t n = problem->x0.size();
    if (memo_valid && std::equal(x, x + n, memo_x.begin())) return true;
    if (stopped) return false;
    memo_x.assign(x, x + n);
    memo_c.assign(static_cast<std::size_t>(problem->constraints), 0.0);
    memo_valid = false;
    bool go = false;
    try {
      go = problem->function(x, &memo_f, memo_c.data());
    } catch (...) {
      error = std::current_exception();
      go = false;
    }
    if (!go) {
      stopped = true;
      nlopt_force_stop(opt);
      return false;
    }
    memo_valid = true;
    return true;
  }
};

// C callbacks: never let an exception cross NLopt.
double Objective(unsigned /*n*/, const double* x, double* grad, void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  (void)grad;  // derivative-free algorithms only
  if (!d->Evaluate(x)) return std::numeric_limits<double>::max();
  return d->memo_f;
}

// LD_LBFGS: value and gradient together (no memo: NLopt asks for both at once).
double GradientObjective(unsigned n, const double* x, double* grad, void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  if (d->stopped) return std::numeric_limits<double>::max();
  double f = 0.0;
  std::vector<double> g(n, 0.0);
  bool go = false;
  try {
    go = d->problem->gradient_function(x, &f, g.data());
  } catch (...) {
    d->error = std::current_exception();
    go = false;
  }
  if (!go) {
    d->stopped = true;
    nlopt_force_stop(d->opt);
    return std::numeric_limits<double>::max();
  }
  if (grad) std::copy(g.begin(), g.end(), grad);
  return f;
}

void Constraints(unsigned m, double* result, unsigned /*n*/, const double* x, double* grad,
                 void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  (void)grad;
  if (!d->Evaluate(x)) {
    std::fill(result, result + m, 0.0);
    return;
  }
  std::copy(d->memo_c.begin(), d->memo_c.end(), result);
}

nlopt_algorithm ToNlopt(NloptAlgorithm a) {
  switch (a) {
    case NloptAlgorithm::kCobyla: return NLOPT_LN_COBYLA;
    case NloptAlgorithm::kDirectL: return NLOPT_GN_DIRECT_L;
    case NloptAlgorithm::kLbfgs: return NLOPT_LD_LBFGS;
  }
  return NLOPT_LN_COBYLA;
}

}  // namespace

const char* AlgorithmName(NloptAlgorithm algorithm) {
  switch (algorithm) {
    case NloptAlgorithm::kCobyla: return "LN_COBYLA";
    case NloptAlgorithm::kDirectL: return "GN_DIRECT_L";
    case NloptAlgorithm::kLbfgs: return "LD_LBFGS";
  }
  return "?";
}

std::string NloptVersion() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix);
}

NloptOutcome NloptMinimise(const NloptProblem& problem) {
  const auto n = static_cast<unsigned>(problem.x0.size());
  if (n == 0 || problem.lower.size() != n || problem.upper.size() != n)
    throw std::invalid_argument("NloptMinimise: x0, lower and upper must have the same size > 0");
  if (problem.algorithm != NloptAlgorithm::kCobyla && problem.constraints != 0)
    throw std::invalid_argument("NloptMinimise: only LN_COBYLA takes constraints");
  if ((problem.algorithm == NloptAlgorithm::kLbfgs) != static_cast<bool>(problem.gradient_function))
    throw std::invalid_argument("NloptMinimise: LD_LBFGS needs gradient_function, the others function");
  if (!(problem.max_evaluations > 0) || !(problem.max_seconds > 0))
    throw std::invalid_argument("NloptMinimise: maxeval and maxtime must be > 0");

  OptPtr holder(nlopt_create(ToNlopt(problem.algorithm), n));
  nlopt_opt opt = holder.get();
  if (!opt) throw std::runtime_error("nlopt_create failed");

  CallbackData data;
  data.problem = &problem;
  data.opt = opt;

  Check(nlopt_set_lower_bounds(opt, problem.lower.data()), "nlopt_set_lower_bounds", opt);
  Check(nlopt_set_upper_bounds(opt, problem.upper.data()), "nlopt_set_upper_bounds", opt);
  Check(nlopt_set_min_objective(opt, problem.algorithm == NloptAlgorithm::kLbfgs ? GradientObjective : Objective,
                                &data),
        "nlopt_set_min_objective", opt);
  if (problem.constraints > 0) {
    // Feasibility is re-checked by the caller on the archive; a zero NLopt
    // tolerance keeps COBYLA from settling just outside.
    const std::vector<double> tol(static_cast<std::size_t>(problem.constraints), 0.0);
    Check(nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(problem.constraints), Constraints,
                                           &data, tol.data()),
          "nlopt_add_inequality_mconstraint", opt);
  }
  Check(nlopt_set_maxeval(opt, static_cast<int>(std::min<long>(problem.max_evaluations,
                                                               std::numeric_limits<int>::max()))),
        "nlopt_set_maxeval", opt);
  Check(nlopt_set_maxtime(opt, problem.max_seconds), "nlopt_set_maxtime", opt);
  if (problem.algorithm == NloptAlgorithm::kCobyla) {
    Check(nlopt_set_xtol_abs1(opt, problem.xtol_abs), "nlopt_set_xtol_abs1", opt);
    if (problem.ftol_abs > 0) Check(nlopt_set_ftol_abs(opt, problem.ftol_abs), "nlopt_set_ftol_abs", opt);
    Check(nlopt_set_initial_step1(opt, problem.initial_step), "nlopt_set_initial_step1", opt);
  }
  if (problem.algorithm == NloptAlgorithm::kLbfgs) {
    Check(nlopt_set_xtol_abs1(opt, problem.xtol_abs), "nlopt_set_xtol_abs1", opt);
    if (problem.ftol_abs > 0) Check(nlopt_set_ftol_abs(opt, problem.ftol_abs), "nlopt_set_ftol_abs", opt);
  }

  NloptOutcome out;
  out.algorithm = AlgorithmName(problem.algorithm);
  out.x = problem.x0;
  for (unsigned i = 0; i < n; ++i) out.x[i] = std::clamp(out.x[i], problem.lower[i], problem.upper[i]);
  double f = 0.0;
  const nlopt_result result = nlopt_optimize(opt, out.x.data(), &f);
  if (data.error) std::rethrow_exception(data.error);
  out.f = f;
  // nlopt_result_to_string gives "XTOL_REACHED", "FORCED_STOP", ...
  const char* name = nlopt_result_to_string(result);
  out.result = name ? name : std::to_string(static_cast<int>(result));
  return out;
}

}  // namespace cleggtune::tuning::internal
