// The closed loop as a tuning problem: x in [0, 1]^d -> gains (search_space.h)
// -> ClosedLoop::Run -> metrics. The loop is shared (const); every Evaluate
// makes its own run state, so evaluations run in parallel.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/tuning/problem.h"
#include "cleggtune/tuning/search_space.h"

namespace cleggtune::tuning {

class ClosedLoopProblem : public Problem {
 public:
  // `space` lists the searched gains (keys of the controller's type); the
  // other gains keep their values in `base`. `parameter_names` are the gains
  // every evaluation records (StudyParameterNames; default: the searched
  // ones). Throws std::invalid_argument for a searched gain the type does
  // not have.
  ClosedLoopProblem(const ClosedLoop& loop, ControllerConfig base, SearchSpace space,
                    std::vector<std::string> parameter_names = {});

  int Dimension() const override { return space_.Dimension(); }
  // The recorded gains, searched or fixed: a gain the controller's type does
  // not have is NaN (an empty cell in the files; K_Cl of a type without a
  // reset element too).
  std::vector<std::string> ParameterNames() const override { return parameter_names_; }
  std::vector<double> Parameters(const std::vector<double>& x) const override;
  // The catalogue's metrics in order (MetricCatalogue(): IAE, ISE, ...),
  // then samples and stop_time.
  std::vector<std::string> MetricNames() const override { return RunMetricNames(); }
  static std::vector<std::string> RunMetricNames();
  // Positions of samples and stop_time in RunMetricNames(); the catalogue's
  // metric m is at static_cast<int>(m).
  static constexpr int kSamplesIndex = static_cast<int>(kMetricCount);
  static constexpr int kStopTimeIndex = kSamplesIndex + 1;
  Evaluation Evaluate(const std::vector<double>& x) const override;
  // The run watches the bounds sample by sample (every run metric only
  // grows with time) and, with limits.early_stop, ends at the first sample
  // where one is exceeded (RunStatus::kConstraint).
  Evaluation EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const override;

  // RunMetricNames()[index] of a run's metrics (samples from `metrics`,
  // stop_time from the sample count and Ts).
  static double RunMetric(const Metrics& metrics, int index, double sample_time);
  // Every RunMetricNames() value of a run, in order.
  static std::vector<double> RunMetricValues(const Metrics& metrics, long samples, double stop_time);

  // The controller that x stands for.
  ControllerConfig Controller(const std::vector<double>& x) const;
  // x of a controller's gains (clamped into the box): e.g. the configured gains.
  std::vector<double> ScaledOf(const ControllerConfig& controller) const;
  // A controller with the given ParameterNames() values (as read back from
  // evaluations.csv or a front).
  ControllerConfig ControllerWithParameters(const std::vector<double>& parameters) const;

  const SearchSpace& space() const { return space_; }
  const ControllerConfig& base() const { return base_; }

  // A recorded gain of `c` (NaN where the type has no such key).
  static double GainOf(const ControllerConfig& c, const std::string& name);
  // Every searchable gain of the registered types, in a fixed order:
  // lambda1, kD, delta, K_Cl, then the reset element's and super-twisting's
  // (pole, gamma, k1, k2).
  static const std::vector<std::string>& GainNames();
  static bool IsGain(const std::string& name);
  // The gains of GainNames() that c's type has, in that order.
  static std::vector<std::string> GainsOf(const ControllerConfig& c);
  // "lambda1 28, kD 11.5, delta 0.8, K_Cl 0.5": the type's gains.
  static std::string GainsText(const ControllerConfig& c, int digits = 4);

 private:
  const ClosedLoop& loop_;
  ControllerConfig base_;
  SearchSpace space_;
  std::vector<std::string> parameter_names_;
  long samples_ = 0;  // N of a complete run
};

}  // namespace cleggtune::tuning
