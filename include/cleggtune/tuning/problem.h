// What a front search optimises: a function of x in the unit box [0, 1]^d
// that returns named metrics. The closed loop is one such problem
// (tuning/closed_loop_problem.h); analytic test problems are others, so the
// front machinery is tested in milliseconds without a plant.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/number_format.h"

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
  // Problems that watch the search's `max` bounds (EvaluateWithin): per
  // EvaluationLimits::max_bounds, the progress (fraction of the run, as
  // `progress`) at the sample where that bound was first exceeded, NaN when
  // it was not. Only the first sample at which any bound was exceeded, or
  // the run failed otherwise, is recorded: that is all a run stopped there
  // knows, so a stopped run and one that ran on record the same. Empty when
  // the problem does not watch the bounds.
  std::vector<double> exceeded;
};

// A `max` bound of the search's constraints: MetricNames()[metric] <= max.
struct MaxBound {
  int metric = 0;
  double max = 0.0;
};

// What the search tells a problem about its constraints: the `max` bounds,
// which a metric that only grows along a run exceeds for good once it
// exceeds them, and whether the run may stop there.
struct EvaluationLimits {
  std::vector<MaxBound> max_bounds;
  bool early_stop = false;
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
  // Evaluate under the search's limits. A problem whose metrics only grow
  // along a run (the closed loop) fills Evaluation::exceeded and, with
  // limits.early_stop, ends the run at the first exceeded bound (status
  // "constraint"). The default evaluates as Evaluate and records nothing.
  virtual Evaluation EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const {
    (void)limits;
    return Evaluate(x);
  }
  // Several points under the same limits at once (a search round's
  // candidates integrated in lockstep): element i is EvaluateWithin(xs[i],
  // limits) up to the problem's numerical tolerance, and a deterministic
  // function of the list (its contents and order), never of timing: the
  // search fixes the lists (front_search.h). The default evaluates them one
  // by one.
  virtual std::vector<Evaluation> EvaluateBatchWithin(const std::vector<std::vector<double>>& xs,
                                                      const EvaluationLimits& limits) const {
    std::vector<Evaluation> out;
    out.reserve(xs.size());
    for (const std::vector<double>& x : xs) out.push_back(EvaluateWithin(x, limits));
    return out;
  }
  // How many points the search hands EvaluateBatchWithin at most; 1: the
  // search evaluates one point at a time, as EvaluateWithin.
  virtual int BatchSize() const { return 1; }
};

// Records, sample by sample, when the `max` bounds of EvaluationLimits are
// first exceeded by metrics that only grow along a run (the rule of
// Evaluation::exceeded): only the first sample at which any bound is
// exceeded (or the run is marked failed) is recorded.
class ExceedanceWatch {
 public:
  // `metric_names` (MetricNames()) word the reasons.
  ExceedanceWatch(const EvaluationLimits& limits, long total_samples, std::vector<std::string> metric_names = {})
      : limits_(&limits), total_(total_samples), names_(std::move(metric_names)),
        exceeded_(limits.max_bounds.size(), std::numeric_limits<double>::quiet_NaN()) {}

  // After `samples` samples, with value(metric index) the running metrics.
  // Returns a non-empty reason ("max_error 0.2013 > 0.2") when a bound is
  // exceeded at this sample and limits.early_stop.
  template <typename Value>
  std::string Observe(long samples, const Value& value) {
    if (decided_) return "";
    std::string why;
    for (std::size_t b = 0; b < limits_->max_bounds.size(); ++b) {
      const MaxBound& bound = limits_->max_bounds[b];
      const double v = value(bound.metric);
      if (v <= bound.max) continue;  // NaN counts as exceeded
      exceeded_[b] = Progress(samples);
      if (why.empty()) {
        const auto m = static_cast<std::size_t>(bound.metric);
        why = (m < names_.size() ? names_[m] : "metric " + std::to_string(bound.metric)) + " " +
              Significant(v, 6) + " > max " + Significant(bound.max, 6);
      }
      decided_ = true;
    }
    return limits_->early_stop ? why : std::string();
  }
  // The run's fate is decided otherwise at this sample (e.g. a plant sample
  // of a robust candidate failed): nothing later is recorded.
  void MarkDecided() { decided_ = true; }
  bool decided() const { return decided_; }
  const std::vector<double>& exceeded() const { return exceeded_; }

 private:
  double Progress(long samples) const {
    return total_ > 0 ? static_cast<double>(samples) / static_cast<double>(total_) : 1.0;
  }
  const EvaluationLimits* limits_;
  long total_;
  std::vector<std::string> names_;
  std::vector<double> exceeded_;
  bool decided_ = false;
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
