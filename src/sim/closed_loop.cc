#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/common/clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "cleggtune/sim/input_delay.h"
#include "sim/delayed_hold.h"
#include "sim/plant_integrator.h"
#include "sim/sample_step.h"

namespace cleggtune {
namespace {

Scenario Validated(const Scenario& scenario) {
  std::string error;
  if (!scenario.IsValid(&error)) throw std::invalid_argument("invalid scenario: " + error);
  return scenario;
}

}  // namespace


ClosedLoop::ClosedLoop(const Scenario& scenario)
    : scenario_(Validated(scenario)),
      model_(scenario_.plant),
      reference_(scenario_.reference,
                 ForwardKinematics<double>(scenario_.plant, scenario_.initial_state)) {}

RunResult ClosedLoop::Run(const ControllerConfig& controller, const RunOptions& options) const {
  ClosedLoopRun run(*this, controller, options);
  while (run.Step()) {
  }
  return run.Result();
}

ClosedLoopRun::ClosedLoopRun(const ClosedLoop& loop, const ControllerConfig& controller,
                             const RunOptions& options)
    : loop_(loop),
      options_(options),
      controller_(MakeController(controller, loop.scenario().simulation.sample_time)),
      controller_state_(controller_->MakeState()),
      metrics_(loop.scenario().simulation.sample_time),
      q_(loop.scenario().initial_state),
      rng_(loop.scenario().noise.seed) {
  wall_start_ = NowMs();
  const Scenario& sc = loop_.scenario();
  n_ = sc.simulation.NumSamples();
  result_.controller = controller.name;
  if (options_.record_log) {
    result_.log.emplace();
    RunLog& log = *result_.log;
    const auto n = static_cast<std::size_t>(n_);
    log.t.reserve(n); log.hd.reserve(n); log.hd_dot.reserve(n); log.h.reserve(n);
    log.e.reserve(n); log.e_measured.reserve(n); log.s.reserve(n); log.dbar.reserve(n); log.U.reserve(n);
    log.U_D.reserve(n); log.U_applied.reserve(n); log.q.reserve(n); log.resets.reserve(n);
    log.damped.reserve(n);
  }
  if (options_.tail_seconds > 0) {
    result_.tail.emplace();
    const double Ts = sc.simulation.sample_time;
    // The last sample is t_{N-1}; the tolerance keeps a sample that falls on
    // the window's start (as ComputeEvidence does).
    tail_start_ = static_cast<double>(n_ - 1) * Ts - options_.tail_seconds - 1e-9 * Ts;
    const auto keep = static_cast<std::size_t>(std::min<double>(static_cast<double>(n_),
                                                                options_.tail_seconds / Ts + 2.0));
    result_.tail->t.reserve(keep);
    result_.tail->e.reserve(keep);
  }
  if (sc.plant.input_delay > 0) {
    delay_ = std::make_unique<InputDelayLine>(sc.plant.input_delay, sc.simulation.sample_time, n_);
  }
  try {
    integrator_ = std::make_unique<PlantIntegrator>(loop_.model(), sc.simulation.integrator, 0.0,
                                                    q_.data());
  } catch (const std::exception& e) {
    Diverge(std::string("integrator set-up: ") + e.what(), RunStatus::kIntegratorFailure);
  }
}

ClosedLoopRun::~ClosedLoopRun() = default;

double ClosedLoopRun::time() const {
  // t_k = k Ts, never accumulated (SPEC §3).
  return static_cast<double>(k_) * loop_.scenario().simulation.sample_time;
}

void ClosedLoopRun::Diverge(const std::string& why, RunStatus status) {
  result_.status = status;
  result_.message = why;
  finished_ = true;
}

bool ClosedLoopRun::Step() {
  if (finished_) return false;
  const Scenario& sc = loop_.scenario();
  const double t = time();
  if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) {
    result_.status = RunStatus::kCancelled;
    result_.message = "cancelled at t = " + std::to_string(t) + " s";
    finished_ = true;
    return false;
  }
  try {
    if (const std::optional<RunStop> stop = CheckState(q_)) {
      Diverge(stop->why, stop->status);
      return false;
    }
    ReferenceSample ref;
    if (options_.hold_reference) {
      ref.position = loop_.reference().start();
      ref.velocity.setZero();
    } else {
      ref = loop_.reference().At(t);
    }
    const TaskVector noise = DrawNoise(sc.noise, rng_, normal_);
    ActiveDisturbances(sc, t, &disturbances_);
    const SampleOutcome sample =
        TakeSample(sc, *controller_, controller_state_, q_, ref, noise, disturbances_, &metrics_);
    last_output_ = sample.output;
    if (last_output_.damped) ++damped_samples_;
    const TaskVector& e = sample.e;
    const Input& U = last_output_.U;
    // With a latency the plant receives the commands in flight (plus the
    // disturbances of t_k, which are not delayed); the log keeps the input
    // in effect at t_k.
    DelayedInputs delayed;
    if (delay_) delayed = DelayedInputsAfterPush(*delay_, U, disturbances_);
    const Input& U_applied = delay_ ? delayed.early : sample.U_applied;

    if (result_.log) {
      RunLog& log = *result_.log;
      log.t.push_back(t);
      log.hd.push_back(ref.position);
      log.hd_dot.push_back(ref.velocity);
      log.h.push_back(sample.h);
      log.e.push_back(e);
      log.e_measured.push_back(sample.e_measured);
      log.s.push_back(last_output_.s);
      log.dbar.push_back(last_output_.dbar);
      log.U.push_back(U);
      log.U_D.push_back(last_output_.U_D);
      log.U_applied.push_back(U_applied);
      log.q.push_back(q_);
      log.resets.push_back(last_output_.resets);
      log.damped.push_back(last_output_.damped ? 1 : 0);
    }
    if (result_.tail && t >= tail_start_) {
      result_.tail->t.push_back(t);
      result_.tail->e.push_back(e);
    }
    ++k_;

    if (options_.stop_after_sample) {
      std::string why = options_.stop_after_sample(metrics_.metrics());
      if (!why.empty()) {
        Diverge(why + " at t = " + std::to_string(t) + " s", RunStatus::kConstraint);
        return false;
      }
    }
    if (const std::optional<RunStop> stop = CheckSample(sc, sample, t)) {
      Diverge(stop->why, stop->status);
      return false;
    }
    if (k_ >= n_) {
      finished_ = true;
      return false;
    }
    if (!integrator_) {
      Diverge("no integrator", RunStatus::kIntegratorFailure);
      return false;
    }

    // Zero-order hold on [t_k, t_{k+1}): the platform by SUNDIALS, the arm
    // joints exactly; with a latency in two parts split at the arrival
    // instant t_k + f (sim/input_delay.h), each under its own held input.
    const double t_next = time();
    auto hold = [&](double a, double b, const Input& held) {
      HoldPlatformVelocities(sc, held, q_.data());
      std::string error;
      if (!integrator_->Advance(a, b, held, q_.data(), &error)) {
        Diverge(error, RunStatus::kIntegratorFailure);
        return false;
      }
      AdvanceArm(held, b - a, &q_);
      return true;
    };
    if (!delay_) return hold(t, t_next, U_applied);
    if (!delay_->splits_interval()) return hold(t, t_next, delayed.late);
    const double t_arrival = t + delay_->split().fraction;
    return hold(t, t_arrival, delayed.early) && hold(t_arrival, t_next, delayed.late);
  } catch (const std::exception& ex) {
    Diverge(std::string("exception during the run: ") + ex.what(), RunStatus::kIntegratorFailure);
    return false;
  }
}

RunResult ClosedLoopRun::Result() const {
  RunResult r = result_;
  r.metrics = metrics_.metrics();
  r.samples = k_;
  r.stop_time = k_ > 0 ? static_cast<double>(k_ - 1) * loop_.scenario().simulation.sample_time : 0.0;
  r.damped_samples = damped_samples_;
  if (integrator_) r.integrator = integrator_->stats();
  r.wall_ms = NowMs() - wall_start_;
  return r;
}

}  // namespace cleggtune
