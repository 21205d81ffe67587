// What a front search optimises: a function of x in the unit box [0, 1]^d
// that returns named metrics. The closed loop is one such problem
// (tuning/closed_loop_problem.h); analytic test problems are others, so the
// front machinery is tested in milliseconds without a plant.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cleggtune::tuning {

// The outcome of one evaluation. A problem never throws for numerical
// outcomes: a run that stopped early says so here.
struct Evaluation {
  // false: the run stopped early (diverged, non-finite state, integrator
  // failure). Its metrics are partial (a short run has a small IAE), so it
  // is infeasible whatever they say, and the search sees a penalty.
  bool completed = true;
  // How the run ended (RunStatus's name: "ok", "diverged", "non_finite",
  // "integrator_failure", "constraint", ...); "" means "ok" when completed
  // and "diverged" otherwise (problems that do not distinguish).
  std::string status;
  // Fraction of the run done, in [0, 1] (1 when completed); the penalty of
  // an incomplete run decreases with it, so a local search is pulled towards
  // gains that survive longer.
  double progress = 1.0;
  std::vector<double> metrics;  // in Problem::MetricNames() order
  std::string message;          // why it stopped early; "" otherwise
};

class Problem {
 public:
  virtual ~Problem() = default;

  // Number of searched coordinates d (x in [0, 1]^d).
  virtual int Dimension() const = 0;
  // The parameters in user units for x (e.g. gains on their log or linear
  // scale, fixed ones included). Their exact bit patterns identify an
  // evaluation in caches and in evaluations.csv.
  virtual std::vector<std::string> ParameterNames() const = 0;
  virtual std::vector<double> Parameters(const std::vector<double>& x) const = 0;
  virtual std::vector<std::string> MetricNames() const = 0;
  // Thread-safe and deterministic: the same x gives the same bits.
  virtual Evaluation Evaluate(const std::vector<double>& x) const = 0;
};

// A problem given by a function, for tests and benchmarks: parameters are x
// itself (names x1..xd).
class FunctionProblem : public Problem {
 public:
  using Function = std::function<Evaluation(const std::vector<double>& x)>;
  FunctionProblem(int dimension, std::vector<std::string> metric_names, Function function)
      : dimension_(dimension), metric_names_(std::move(metric_names)), function_(std::move(function)) {}

  int Dimension() const override { return dimension_; }
  std::vector<std::string> ParameterNames() const override {
    std::vector<std::string> names;
    for (int i = 0; i < dimension_; ++i) {
      // Appended, not "x" + ...: GCC 12 warns falsely (-Wrestrict) on operator+.
      std::string name = "x";
      name.append(std::to_string(i + 1));
      names.push_back(std::move(name));
    }
    return names;
  }
  std::vector<double> Parameters(const std::vector<double>& x) const override { return x; }
  std::vector<std::string> MetricNames() const override { return metric_names_; }
  Evaluation Evaluate(const std::vector<double>& x) const override { return function_(x); }

 private:
  int dimension_;
  std::vector<std::string> metric_names_;
  Function function_;
};

}  // namespace cleggtune::tuning
