#include "cleggtune/tuning/closed_loop_problem.h"

#include <algorithm>
#include <stdexcept>

namespace cleggtune::tuning {

const std::vector<std::string>& ClosedLoopProblem::GainNames() {
  static const std::vector<std::string> names = {"lambda1", "kD", "delta", "K_Cl"};
  return names;
}

double ClosedLoopProblem::GainOf(const ControllerConfig& c, const std::string& name) {
  if (name == "lambda1") return c.lambda1;
  if (name == "kD") return c.k_d;
  if (name == "delta") return c.delta;
  if (name == "K_Cl") return c.EffectiveKcl();
  throw std::invalid_argument("unknown gain '" + name + "'");
}

void ClosedLoopProblem::SetGain(ControllerConfig* c, const std::string& name, double value) {
  if (name == "lambda1") c->lambda1 = value;
  else if (name == "kD") c->k_d = value;
  else if (name == "delta") c->delta = value;
  else if (name == "K_Cl") c->k_cl = value;
  else throw std::invalid_argument("unknown gain '" + name + "'");
}

ClosedLoopProblem::ClosedLoopProblem(const ClosedLoop& loop, ControllerConfig base, SearchSpace space)
    : loop_(loop), base_(std::move(base)), space_(std::move(space)),
      samples_(loop.scenario().simulation.NumSamples()) {
  for (const GainRange& g : space_.gains) {
    const auto& names = GainNames();
    if (std::find(names.begin(), names.end(), g.name) == names.end())
      throw std::invalid_argument("unknown gain '" + g.name + "'");
    if (g.name == "K_Cl" && base_.type != "smc_clegg")
      throw std::invalid_argument("K_Cl is searched only for smc_clegg controllers ('" + base_.name + "' is " +
                                  base_.type + ")");
    if (!(g.min < g.max)) throw std::invalid_argument("gain '" + g.name + "': min must be < max");
  }
}

std::vector<std::string> ClosedLoopProblem::ParameterNames() const { return GainNames(); }

ControllerConfig ClosedLoopProblem::Controller(const std::vector<double>& x) const {
  ControllerConfig c = base_;
  const std::vector<double> values = space_.ToValues(x);
  for (std::size_t i = 0; i < values.size(); ++i) SetGain(&c, space_.gains[i].name, values[i]);
  return c;
}

std::vector<double> ClosedLoopProblem::Parameters(const std::vector<double>& x) const {
  const ControllerConfig c = Controller(x);
  std::vector<double> p;
  for (const std::string& name : GainNames()) p.push_back(GainOf(c, name));
  return p;
}

ControllerConfig ClosedLoopProblem::ControllerWithParameters(const std::vector<double>& parameters) const {
  ControllerConfig c = base_;
  const auto& names = GainNames();
  for (std::size_t i = 0; i < names.size() && i < parameters.size(); ++i) {
    if (names[i] == "K_Cl" && c.type != "smc_clegg") continue;
    SetGain(&c, names[i], parameters[i]);
  }
  return c;
}

std::vector<double> ClosedLoopProblem::ScaledOf(const ControllerConfig& controller) const {
  std::vector<double> values;
  for (const GainRange& g : space_.gains) values.push_back(GainOf(controller, g.name));
  return space_.ToScaled(values);
}

std::vector<std::string> ClosedLoopProblem::MetricNames() const {
  return {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets", "samples", "stop_time"};
}

Evaluation ClosedLoopProblem::Evaluate(const std::vector<double>& x) const {
  // The search stops between evaluations on Ctrl-C; a run cut off halfway
  // must never be archived as a result, so this run does not poll the flag.
  RunOptions options;
  options.cancel = nullptr;
  const RunResult r = loop_.Run(Controller(x), options);
  Evaluation e;
  e.completed = r.status == RunStatus::kOk;
  e.progress = samples_ > 0 ? static_cast<double>(r.samples) / static_cast<double>(samples_) : 1.0;
  if (e.completed) e.progress = 1.0;
  e.message = r.message;
  const Metrics& m = r.metrics;
  e.metrics = {m.IAE, m.ISE, m.TVu, m.TVu_D, m.max_error, static_cast<double>(m.resets),
               static_cast<double>(r.samples), r.stop_time};
  return e;
}

}  // namespace cleggtune::tuning
