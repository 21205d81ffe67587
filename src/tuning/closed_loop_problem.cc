#include "cleggtune/tuning/closed_loop_problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cleggtune/common/number_format.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {

bool ConstrainsDelayMargin(const std::vector<MetricConstraint>& constraints) {
  return std::any_of(constraints.begin(), constraints.end(),
                     [](const MetricConstraint& c) { return c.metric == kDelayMarginMetric; });
}

std::optional<DelayMarginCheck> DelayMarginCheckOf(const std::vector<MetricConstraint>& constraints) {
  if (!ConstrainsDelayMargin(constraints)) return std::nullopt;
  DelayMarginCheck check;
  check.options.cancellable = false;  // an evaluation is never a run cut off halfway
  std::optional<double> bound;  // the tightest max_error max: the tracking criterion
  for (const MetricConstraint& c : constraints) {
    if (c.metric == kDelayMarginMetric) continue;
    check.others.push_back(c);
    if (c.metric == InfoOf(Metric::kMaxError).name && c.max && *c.max > 0)
      bound = bound ? std::min(*bound, *c.max) : *c.max;
  }
  if (bound) check.options.max_error_bound = *bound;
  return check;
}

const std::vector<std::string>& ClosedLoopProblem::GainNames() {
  // The union of the registered types' searchable gains, the paper's four
  // first, the opt-in ones (TunableGain::opt_in) last.
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"lambda1", "kD", "delta", "K_Cl"};
    for (bool opt_in : {false, true}) {
      for (const ControllerTypeInfo& t : ControllerTypes()) {
        for (const TunableGain& g : t.tunable)
          if (g.opt_in == opt_in && std::find(n.begin(), n.end(), g.name) == n.end()) n.push_back(g.name);
      }
    }
    return n;
  }();
  return names;
}

bool ClosedLoopProblem::IsGain(const std::string& name) {
  const auto& names = GainNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::vector<std::string> ClosedLoopProblem::GainsOf(const ControllerConfig& c) {
  std::vector<std::string> out;
  for (const std::string& name : GainNames())
    if (c.HasKey(name)) out.push_back(name);
  return out;
}

std::string ClosedLoopProblem::GainsText(const ControllerConfig& c, int digits) {
  std::string s;
  for (const std::string& name : GainsOf(c)) s += (s.empty() ? "" : ", ") + name + " " + Significant(c.Get(name), digits);
  return s;
}

double ClosedLoopProblem::GainOf(const ControllerConfig& c, const std::string& name) {
  if (c.HasKey(name)) return c.Get(name);
  return std::nan("");  // the type lacks it: an empty cell (K_Cl of a type without a reset too)
}

ClosedLoopProblem::ClosedLoopProblem(const ClosedLoop& loop, ControllerConfig base, SearchSpace space,
                                     std::vector<std::string> parameter_names)
    : loop_(loop), base_(std::move(base)), space_(std::move(space)),
      parameter_names_(std::move(parameter_names)),
      samples_(loop.scenario().simulation.NumSamples()) {
  for (const GainRange& g : space_.gains) {
    if (!base_.HasKey(g.name))
      throw std::invalid_argument(g.name + " is not a gain of '" + base_.name + "' (type " + base_.type + ")");
    if (!(g.min < g.max)) throw std::invalid_argument("gain '" + g.name + "': min must be < max");
  }
  if (parameter_names_.empty()) {
    for (const GainRange& g : space_.gains) parameter_names_.push_back(g.name);
  }
}

ControllerConfig ClosedLoopProblem::Controller(const std::vector<double>& x) const {
  ControllerConfig c = base_;
  const std::vector<double> values = space_.ToValues(x);
  for (std::size_t i = 0; i < values.size(); ++i) c.Set(space_.gains[i].name, values[i]);
  return c;
}

std::vector<double> ClosedLoopProblem::Parameters(const std::vector<double>& x) const {
  const ControllerConfig c = Controller(x);
  std::vector<double> p;
  for (const std::string& name : parameter_names_) p.push_back(GainOf(c, name));
  return p;
}

ControllerConfig ClosedLoopProblem::ControllerWithParameters(const std::vector<double>& parameters) const {
  ControllerConfig c = base_;
  for (std::size_t i = 0; i < parameter_names_.size() && i < parameters.size(); ++i) {
    if (c.HasKey(parameter_names_[i]) && !std::isnan(parameters[i])) c.Set(parameter_names_[i], parameters[i]);
  }
  return c;
}

std::vector<double> ClosedLoopProblem::ScaledOf(const ControllerConfig& controller) const {
  std::vector<double> values;
  for (const GainRange& g : space_.gains) values.push_back(controller.Get(g.name));
  return space_.ToScaled(values);
}

std::vector<std::string> ClosedLoopProblem::RunMetricNames(bool with_delay_margin) {
  std::vector<std::string> names = cleggtune::MetricNames();
  names.push_back("samples");
  names.push_back("stop_time");
  if (with_delay_margin) names.push_back(kDelayMarginMetric);
  return names;
}

void ClosedLoopProblem::AddDelayMargin(const ControllerConfig& controller, Evaluation* e) const {
  if (!delay_margin_) return;
  double margin = std::nan("");
  const bool exceeded = std::any_of(e->exceeded.begin(), e->exceeded.end(), [](double p) { return !std::isnan(p); });
  if (!exceeded && SatisfiesConstraints(*e, delay_margin_->others, RunMetricNames())) {
    margin = ComputeSimulatedDelayMargin(loop_.scenario(), controller, delay_margin_->options).margin;
  }
  e->metrics.push_back(margin);
}

double ClosedLoopProblem::RunMetric(const Metrics& m, int index, double sample_time) {
  if (index >= 0 && index < kSamplesIndex) return m.values[static_cast<std::size_t>(index)];
  if (index == kSamplesIndex) return static_cast<double>(m.samples);
  if (index == kStopTimeIndex) return m.samples > 0 ? static_cast<double>(m.samples - 1) * sample_time : 0.0;
  return std::nan("");
}

std::vector<double> ClosedLoopProblem::RunMetricValues(const Metrics& m, long samples, double stop_time) {
  std::vector<double> values(m.values.begin(), m.values.end());
  values.push_back(static_cast<double>(samples));
  values.push_back(stop_time);
  return values;
}

Evaluation ClosedLoopProblem::Evaluate(const std::vector<double>& x) const {
  return EvaluateWithin(x, EvaluationLimits{});
}

Evaluation ClosedLoopProblem::EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const {
  // The search stops between evaluations on Ctrl-C; a run cut off halfway
  // must never be archived as a result, so this run does not poll the flag.
  RunOptions options;
  options.cancel = nullptr;
  const double Ts = loop_.scenario().simulation.sample_time;
  ExceedanceWatch watch(limits, samples_, RunMetricNames());
  if (!limits.max_bounds.empty()) {
    options.stop_after_sample = [&](const Metrics& m) {
      return watch.Observe(m.samples, [&](int i) { return RunMetric(m, i, Ts); });
    };
  }
  const ControllerConfig controller = Controller(x);
  return EvaluationOf(loop_.Run(controller, options), watch, limits, controller);
}

Evaluation ClosedLoopProblem::EvaluationOf(const RunResult& r, const ExceedanceWatch& watch,
                                           const EvaluationLimits& limits, const ControllerConfig& controller) const {
  Evaluation e;
  e.completed = r.status == RunStatus::kOk;
  e.status = ToString(r.status);
  e.progress = samples_ > 0 ? static_cast<double>(r.samples) / static_cast<double>(samples_) : 1.0;
  if (e.completed) e.progress = 1.0;
  e.message = r.message;
  e.metrics = RunMetricValues(r.metrics, r.samples, r.stop_time);
  if (!limits.max_bounds.empty()) e.exceeded = watch.exceeded();
  AddDelayMargin(controller, &e);
  return e;
}

int ClosedLoopProblem::BatchSize() const {
  return loop_.scenario().simulation.integrator.method == IntegratorMethod::kErk ? batch_size_ : 1;
}

std::vector<Evaluation> ClosedLoopProblem::EvaluateBatchWithin(const std::vector<std::vector<double>>& xs,
                                                               const EvaluationLimits& limits) const {
  if (xs.empty()) return {};
  const Scenario& sc = loop_.scenario();
  const double Ts = sc.simulation.sample_time;
  const std::size_t k = xs.size();
  // Every member on the scenario's plant: same B, delay and noise sequence.
  const BatchedClosedLoop batch(sc, std::vector<PlatformB>(k, sc.plant.B));
  std::vector<ControllerConfig> controllers;
  controllers.reserve(k);
  for (const std::vector<double>& x : xs) controllers.push_back(Controller(x));
  std::vector<ExceedanceWatch> watches;
  watches.reserve(k);
  for (std::size_t i = 0; i < k; ++i) watches.emplace_back(limits, samples_, RunMetricNames());
  BatchRunOptions options;
  options.cancel = nullptr;  // as EvaluateWithin: never a run cut off halfway
  if (!limits.max_bounds.empty()) {
    options.stop_member_after_sample = [&](int m, const Metrics& met) {
      return watches[static_cast<std::size_t>(m)].Observe(met.samples, [&](int i) { return RunMetric(met, i, Ts); });
    };
  }
  const BatchRunResult runs = batch.Run(controllers, options);
  std::vector<Evaluation> out;
  out.reserve(k);
  for (std::size_t i = 0; i < k; ++i) out.push_back(EvaluationOf(runs.members[i], watches[i], limits, controllers[i]));
  return out;
}

}  // namespace cleggtune::tuning
