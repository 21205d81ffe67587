#include "cleggtune/analysis/delay_margin.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/input_delay.h"
#include "analysis/surface_equivalent.h"

namespace cleggtune {
namespace {

constexpr int kCore = kMapSize;  // q, I_all, I_reset

// The stability map's operating point (analysis/stability.cc): at rest, no
// disturbance, no noise, the tight integrator, a few samples more than the
// latency holds (the delay line holds at most the run's samples); with the
// given total latency.
Scenario RestScenario(const Scenario& scenario, const IntegratorOptions& integrator, double delay) {
  Scenario rest = scenario;
  rest.disturbances.clear();
  rest.noise.position_std = 0.0;
  rest.plant.input_delay = delay;
  rest.simulation.integrator = integrator;
  const long m = SplitDelay(delay, rest.simulation.sample_time).whole_samples;
  rest.simulation.duration = static_cast<double>(m + 4) * rest.simulation.sample_time;
  return rest;
}

// The commands in flight in the lifted state: U_{k-1} .. U_{k-m-1}.
long Commands(const Scenario& rest) {
  return SplitDelay(rest.plant.input_delay, rest.simulation.sample_time).whole_samples + 1;
}

Eigen::VectorXd LiftedStep(const ClosedLoop& loop, const ControllerConfig& law, double k_cl, ResetMode mode,
                           long commands, const Eigen::VectorXd& x) {
  RunOptions options;
  options.hold_reference = true;
  options.cancel = nullptr;
  ClosedLoopRun run(loop, law, options);
  const State q = x.head<kStateSize>();
  const TaskVector I_all = x.segment<kTaskSize>(kStateSize);
  const TaskVector I_reset = x.segment<kTaskSize>(kStateSize + kTaskSize);
  run.state() = q;
  TaskVector* integral = run.controller().SurfaceIntegral(run.controller_state());
  if (!integral) throw std::invalid_argument("delay margin: controller type " + law.type + " has no surface integral");
  *integral = (1.0 - k_cl) * I_all + k_cl * I_reset;
  InputDelayLine* line = run.input_delay();
  if (line) {
    for (long i = 0; i < commands; ++i) line->Command(i) = x.segment<kInputSize>(kCore + kInputSize * i);
  }
  const TaskVector e = loop.reference().start() - loop.model().EndEffector(q);
  run.Step();
  if (run.finished()) {
    const RunResult r = run.Result();
    throw std::runtime_error("delay margin: the loop step failed: " +
                             (r.message.empty() ? std::string("no interval integrated") : r.message));
  }
  const double Ts = loop.scenario().simulation.sample_time;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.size());
  y.head<kStateSize>() = run.state();
  y.segment<kTaskSize>(kStateSize) = I_all + Ts * e;
  if (mode == ResetMode::kFlow) y.segment<kTaskSize>(kStateSize + kTaskSize) = I_reset + Ts * e;
  if (line) {
    for (long i = 0; i < commands; ++i) y.segment<kInputSize>(kCore + kInputSize * i) = line->Command(i);
  }
  return y;
}

double RadiusExcludingNeutral(const Eigen::MatrixXd& A, double neutral_tolerance) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(A, false);
  if (solver.info() != Eigen::Success) throw std::runtime_error("delay margin: eigen-decomposition failed");
  double r = 0.0;
  for (int i = 0; i < solver.eigenvalues().size(); ++i) {
    const std::complex<double> z = solver.eigenvalues()[i];
    if (std::abs(z - 1.0) < neutral_tolerance) continue;
    r = std::max(r, std::abs(z));
  }
  return r;
}

void CheckOptions(const DelayMarginOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
}

}  // namespace

bool DelayMarginOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(max_delay > 0 && std::isfinite(max_delay))) why += "delay margin: max_delay must be > 0; ";
  if (!(tolerance > 0 && tolerance < max_delay)) why += "delay margin: tolerance must be in (0, max_delay); ";
  if (!(max_error_bound > 0)) why += "delay margin: max_error_bound must be > 0; ";
  if (!(scan_step > 0 && scan_step <= 10)) why += "delay margin: scan_step must be in (0, 10] samples; ";
  std::string sub;
  if (!stability.IsValid(&sub)) why += sub + "; ";
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

SimulatedDelayMarginOptions DelayMarginOptions::Simulated() const {
  SimulatedDelayMarginOptions o;
  o.max_delay = max_delay;
  o.tolerance = tolerance;
  o.max_error_bound = max_error_bound;
  return o;
}

std::optional<double> DelayMargin::Linearised() const {
  std::optional<double> m;
  if (flow) m = flow->margin;
  if (reset_every_sample) m = m ? std::min(*m, reset_every_sample->margin) : reset_every_sample->margin;
  return m;
}

Eigen::MatrixXd LineariseDelayedOneStepMap(const Scenario& scenario, const ControllerConfig& controller,
                                           ResetMode mode, double delay, const StabilityOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const ClosedLoop loop(RestScenario(scenario, options.integrator, delay));
  const ControllerConfig law = SurfaceEquivalent(controller);
  const double k_cl = controller.EffectiveKcl();
  const long commands = Commands(loop.scenario());
  const DelaySplit split = SplitDelay(delay, scenario.simulation.sample_time);
  const long m = split.whole_samples;
  const auto n = static_cast<Eigen::Index>(kCore + kInputSize * commands);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  x0.head<kStateSize>() = scenario.initial_state;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  // Which commands reach the plant within the sample: U_{k-m} (Command(m-1)
  // before the step; U_k itself when m = 0) and, when f > 0, U_{k-m-1}
  // (Command(m)). Without a latency (delay 0) there is no line at all.
  auto enters_plant = [&](long i) {
    if (delay <= 0.0 || (m == 0 && split.fraction == 0.0)) return false;
    return i == m - 1 || (split.fraction > 0.0 && i == m);
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    if (j >= kCore) {
      const long i = (j - kCore) / kInputSize;
      if (!enters_plant(i)) {
        // A command in flight that does not arrive this sample only shifts:
        // Command(i) -> Command(i + 1) (dropped past the oldest).
        if (i + 1 < commands) A(j + kInputSize, j) = 1.0;
        continue;
      }
    }
    // Central differences with one Richardson step, as LineariseOneStepMap.
    const double h = options.epsilon * std::max(1.0, std::abs(x0[j]));
    auto central = [&](double step) -> Eigen::VectorXd {
      Eigen::VectorXd xp = x0, xm = x0;
      xp[j] += step;
      xm[j] -= step;
      return (LiftedStep(loop, law, k_cl, mode, commands, xp) - LiftedStep(loop, law, k_cl, mode, commands, xm)) /
             (2.0 * step);
    };
    A.col(j) = 2.0 * central(0.5 * h) - central(h);
  }
  return A;
}

double DelayedSpectralRadius(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                             double delay, const StabilityOptions& options) {
  return RadiusExcludingNeutral(LineariseDelayedOneStepMap(scenario, controller, mode, delay, options),
                                options.neutral_tolerance);
}

SimulatedDelayMargin ComputeSimulatedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                 const DelayMarginOptions& options) {
  CheckOptions(options);
  return ComputeSimulatedDelayMargin(scenario, controller, options.Simulated());
}

LinearisedDelayMargin ComputeLinearisedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                   ResetMode mode, const DelayMarginOptions& options) {
  CheckOptions(options);
  LinearisedDelayMargin r;
  r.mode = mode;
  const double d0 = scenario.plant.input_delay;
  auto radius = [&](double extra) {
    ++r.maps;
    return DelayedSpectralRadius(scenario, controller, mode, d0 + extra, options.stability);
  };
  r.radius_without = radius(0.0);
  if (!(r.radius_without < 1.0)) {
    r.stable_without = false;
    return r;
  }
  const double step = options.scan_step * scenario.simulation.sample_time;
  double lo = 0.0, hi = -1.0;
  for (int j = 1;; ++j) {
    const double x = std::min(options.max_delay, j * step);
    if (!(radius(x) < 1.0)) {
      hi = x;
      break;
    }
    lo = x;
    if (x >= options.max_delay) break;
  }
  if (hi < 0) {
    r.beyond_bracket = true;
    r.margin = options.max_delay;
    return r;
  }
  while (hi - lo > options.tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (radius(mid) < 1.0) lo = mid;
    else hi = mid;
  }
  r.margin = lo;
  return r;
}

DelayMargin ComputeDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                               const DelayMarginOptions& options) {
  DelayMargin m;
  m.plant_delay = scenario.plant.input_delay;
  m.simulated = ComputeSimulatedDelayMargin(scenario, controller, options);
  try {
    m.flow = ComputeLinearisedDelayMargin(scenario, controller, ResetMode::kFlow, options);
    if (controller.EffectiveKcl() > 0) {
      m.reset_every_sample = ComputeLinearisedDelayMargin(scenario, controller, ResetMode::kResetEverySample, options);
    }
  } catch (const std::invalid_argument& e) {
    // A law without a surface integral has no one-step map here.
    m.flow.reset();
    m.reset_every_sample.reset();
    m.linearised_note = e.what();
  }
  return m;
}

}  // namespace cleggtune
