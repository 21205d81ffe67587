// Private: the one wrapper of the NLopt C library (src/tuning/nlopt_search.cc
// is the only file that includes nlopt.h). One call = one local or global
// minimisation in the unit box; the caller archives every evaluation and
// never trusts the return code for anything but a statistic.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace cleggtune::tuning::internal {

enum class NloptAlgorithm {
  kCobyla,   // LN_COBYLA: derivative-free, nonlinear inequality constraints
  kDirectL,  // GN_DIRECT_L: deterministic global search, bounds only
  kLbfgs,    // LD_LBFGS: gradient-based, bounds only (the surrogate's likelihood)
};

// Evaluates x: the objective into *f and the m constraint values (feasible
// when <= 0) into c[0..m-1]. Returns false to stop the minimisation (budget
// spent, time up, interrupted); NLopt is then force-stopped.
using NloptFunction = std::function<bool(const double* x, double* f, double* c)>;
// LD_LBFGS: the objective into *f and its gradient into grad[0..n-1].
using NloptGradientFunction = std::function<bool(const double* x, double* f, double* grad)>;

struct NloptProblem {
  NloptAlgorithm algorithm = NloptAlgorithm::kCobyla;
  std::vector<double> lower, upper, x0;
  int constraints = 0;          // m (COBYLA only)
  double initial_step = 0.1;    // COBYLA's initial trust radius (in x units)
  long max_evaluations = 100;   // NLopt maxeval: always set
  double max_seconds = 60.0;    // NLopt maxtime: always set (> 0)
  double xtol_abs = 1e-4;       // stop when a step changes every x_i by less
  double ftol_abs = 0.0;        // 0: unused
  NloptFunction function;                    // kCobyla, kDirectL
  NloptGradientFunction gradient_function;   // kLbfgs
};

struct NloptOutcome {
  std::vector<double> x;       // NLopt's best point (not trusted: the archive decides)
  double f = 0.0;
  std::string algorithm;       // "LN_COBYLA", "GN_DIRECT_L"
  std::string result;          // "XTOL_REACHED", "MAXEVAL_REACHED", "FORCED_STOP", ...
};

// Throws std::runtime_error (naming the NLopt call) when NLopt rejects the
// set-up; rethrows an exception raised inside `function` after NLopt returns.
NloptOutcome NloptMinimise(const NloptProblem& problem);

std::string NloptVersion();  // "2.7.1"
const char* AlgorithmName(NloptAlgorithm algorithm);

}  // namespace cleggtune::tuning::internal
