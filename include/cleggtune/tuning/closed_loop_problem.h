// The closed loop as a tuning problem: x in [0, 1]^d -> gains (search_space.h)
// -> ClosedLoop::Run -> metrics. The loop is shared (const); every Evaluate
// makes its own run state, so evaluations run in parallel.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/simulated_delay_margin.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/problem.h"
#include "cleggtune/tuning/search_space.h"

namespace cleggtune::tuning {

// The name of the delay margin as a constraint metric ("delay_margin", in s
// beyond plant.input_delay): not a per-sample metric of the catalogue but a
// bisection on ~10 full runs (sim/simulated_delay_margin.h), so it is a
// column of evaluations.csv and the fronts only in a study whose recipe
// constrains it, and it is computed only for a candidate that meets every
// other constraint (NaN, an unknown margin, otherwise).
inline constexpr const char* kDelayMarginMetric = "delay_margin";
// Whether `constraints` name the delay margin.
bool ConstrainsDelayMargin(const std::vector<MetricConstraint>& constraints);

// What ClosedLoopProblem needs to evaluate a delay_margin constraint.
struct DelayMarginCheck {
  SimulatedDelayMarginOptions options;  // max_error_bound: the recipe's max_error bound
  // The recipe's other constraints: the margin is computed only when the
  // run completed and meets all of them.
  std::vector<MetricConstraint> others;
};
// The check of a recipe's constraints (the tracking criterion is its
// max_error bound, else 0.2 m), or nullopt when they do not name the margin.
std::optional<DelayMarginCheck> DelayMarginCheckOf(const std::vector<MetricConstraint>& constraints);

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
  // And delay_margin last when the margin is constrained (ConstrainDelayMargin).
  std::vector<std::string> MetricNames() const override { return RunMetricNames(delay_margin_.has_value()); }
  static std::vector<std::string> RunMetricNames(bool with_delay_margin = false);
  // Positions of samples and stop_time in RunMetricNames(); the catalogue's
  // metric m is at static_cast<int>(m).
  static constexpr int kSamplesIndex = static_cast<int>(kMetricCount);
  static constexpr int kStopTimeIndex = kSamplesIndex + 1;
  static constexpr int kDelayMarginIndex = kStopTimeIndex + 1;  // when constrained

  // Every evaluation then records delay_margin (MetricNames()).
  void ConstrainDelayMargin(DelayMarginCheck check) { delay_margin_ = std::move(check); }
  bool delay_margin_constrained() const { return delay_margin_.has_value(); }
  // With the margin constrained, appends it to e->metrics (which hold
  // RunMetricNames()'s values): the simulated margin of `controller` when e
  // completed with no `max` bound exceeded and meets the other constraints,
  // NaN otherwise; nothing when the margin is not constrained.
  void AddDelayMargin(const ControllerConfig& controller, Evaluation* e) const;
  Evaluation Evaluate(const std::vector<double>& x) const override;
  // The run watches the bounds sample by sample (every run metric only
  // grows with time) and, with limits.early_stop, ends at the first sample
  // where one is exceeded (RunStatus::kConstraint).
  Evaluation EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const override;
  // The candidates on the one plant as one BatchedClosedLoop run (member i
  // runs Controller(xs[i]); sim/batched_closed_loop.h): with `erk` each is
  // its EvaluateWithin bit for bit, with CVODE within the integrator's
  // tolerance (shared steps). A member that diverges
  // or exceeds a `max` bound (with early_stop) stops alone.
  std::vector<Evaluation> EvaluateBatchWithin(const std::vector<std::vector<double>>& xs,
                                              const EvaluationLimits& limits) const override;
  // Candidates per lockstep batch: batch_size() with `erk`, whose members
  // step on their own (sim/plant_integrator.h), so a point's value is a pure
  // function of its gains, bit for bit the same in any batch or alone; 1
  // (standalone runs) with CVODE `adams` or `bdf`, whose batch shares its
  // steps and would make a point's value depend on its batch-mates (two
  // groups of one round evaluating the same gains would get two values, and
  // a resumed study could differ from an uninterrupted one).
  int BatchSize() const override;
  int batch_size() const { return batch_size_; }
  // >= 1; 1: standalone runs. 16 measured best (docs/tuning.md).
  void set_batch_size(int size) { batch_size_ = size < 1 ? 1 : size; }
  static constexpr int kDefaultBatchSize = 16;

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
  // The Evaluation of run `r` of `controller` (the run watched by `watch`
  // when a `max` bound is set), with its delay margin when constrained.
  Evaluation EvaluationOf(const RunResult& r, const ExceedanceWatch& watch, const EvaluationLimits& limits,
                          const ControllerConfig& controller) const;

  const ClosedLoop& loop_;
  ControllerConfig base_;
  SearchSpace space_;
  std::vector<std::string> parameter_names_;
  long samples_ = 0;  // N of a complete run
  std::optional<DelayMarginCheck> delay_margin_;
  int batch_size_ = kDefaultBatchSize;
};

}  // namespace cleggtune::tuning
