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
  // `space` lists the searched gains (names lambda1, kD, delta, K_Cl); the
  // other gains keep their values in `base`. Throws std::invalid_argument for
  // an unknown gain name or K_Cl searched on an smc controller.
  ClosedLoopProblem(const ClosedLoop& loop, ControllerConfig base, SearchSpace space);

  int Dimension() const override { return space_.Dimension(); }
  // Always the four gains lambda1, kD, delta, K_Cl (K_Cl is the effective
  // proportion: 0 for smc), searched or fixed.
  std::vector<std::string> ParameterNames() const override;
  std::vector<double> Parameters(const std::vector<double>& x) const override;
  // IAE, ISE, TVu, TVu_D, max_error, resets, samples, stop_time.
  std::vector<std::string> MetricNames() const override;
  Evaluation Evaluate(const std::vector<double>& x) const override;

  // The controller that x stands for.
  ControllerConfig Controller(const std::vector<double>& x) const;
  // x of a controller's gains (clamped into the box): e.g. the configured gains.
  std::vector<double> ScaledOf(const ControllerConfig& controller) const;
  // A controller with the given ParameterNames() values (as read back from
  // evaluations.csv or a front).
  ControllerConfig ControllerWithParameters(const std::vector<double>& parameters) const;

  const SearchSpace& space() const { return space_; }
  const ControllerConfig& base() const { return base_; }

  static double GainOf(const ControllerConfig& c, const std::string& name);
  static void SetGain(ControllerConfig* c, const std::string& name, double value);
  static const std::vector<std::string>& GainNames();  // lambda1, kD, delta, K_Cl

 private:
  const ClosedLoop& loop_;
  ControllerConfig base_;
  SearchSpace space_;
  long samples_ = 0;  // N of a complete run
};

}  // namespace cleggtune::tuning
