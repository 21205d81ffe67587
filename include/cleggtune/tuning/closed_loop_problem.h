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
  // `space` lists the searched gains (of GainNames()); the other gains keep
  // their values in `base`. Throws std::invalid_argument for an unknown gain
  // name or a gain the controller's type does not have (K_Cl on smc, kD on
  // sta, ...).
  ClosedLoopProblem(const ClosedLoop& loop, ControllerConfig base, SearchSpace space);

  int Dimension() const override { return space_.Dimension(); }
  // Always every gain of GainNames(), searched or fixed, with the value the
  // law uses: 0 for a gain the type does not have (K_Cl of smc, kD of sta).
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

  // The effective value (0 for a gain the type does not have).
  static double GainOf(const ControllerConfig& c, const std::string& name);
  // Throws std::invalid_argument for a gain the type does not have.
  static void SetGain(ControllerConfig* c, const std::string& name, double value);
  // Every searchable gain of the registered types, in a fixed order:
  // lambda1, kD, delta, K_Cl, then the reset element's and super-twisting's
  // (pole, gamma, k1, k2). The columns of evaluations.csv and the front CSVs.
  static const std::vector<std::string>& GainNames();
  static bool IsGain(const std::string& name);
  // The gains of GainNames() that c's type has, in that order.
  static std::vector<std::string> GainsOf(const ControllerConfig& c);
  // "lambda1 28, kD 11.5, delta 0.8, K_Cl 0.5": the type's gains, `digits`
  // significant digits.
  static std::string GainsText(const ControllerConfig& c, int digits = 4);

 private:
  const ClosedLoop& loop_;
  ControllerConfig base_;
  SearchSpace space_;
  long samples_ = 0;  // N of a complete run
};

}  // namespace cleggtune::tuning
