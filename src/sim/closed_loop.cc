#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/common/clock.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/sim/input_delay.h"
#include "sim/member_run.h"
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

// A batch of one: the member's run state and the batch integrator of one
// platform (sim/member_run.h), the same code as a BatchedClosedLoop member.
struct ClosedLoopRun::Impl {
  std::unique_ptr<Controller> controller;
  std::vector<MemberRun> member;  // exactly one
  std::unique_ptr<BatchedPlantIntegrator> integrator;
  std::vector<const Disturbance*> disturbances;  // those acting at the current sample
  std::vector<double> splits;
  std::function<bool()> advance;
  double wall_start = 0.0;
  MemberRun& run() { return member.front(); }
  const MemberRun& run() const { return member.front(); }
};

ClosedLoopRun::ClosedLoopRun(const ClosedLoop& loop, const ControllerConfig& controller,
                             const RunOptions& options)
    : loop_(loop), options_(options), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.wall_start = NowMs();
  const Scenario& sc = loop_.scenario();
  m.controller = MakeController(controller, sc.simulation.sample_time);  // throws for an invalid config
  m.member.emplace_back(*m.controller, sc, sc.plant.input_delay, sc.noise.seed, options_);
  m.run().result.controller = controller.name;
  m.disturbances.reserve(sc.disturbances.size());
  m.splits.reserve(2);
  try {
    m.integrator = std::make_unique<BatchedPlantIntegrator>(sc.plant, std::vector<std::array<double, 6>>{sc.plant.B},
                                                            sc.simulation.integrator, 0.0, m.run().q.data());
  } catch (const std::exception& e) {
    StopMember(&m.run(), RunStatus::kIntegratorFailure, std::string("integrator set-up: ") + e.what());
  }
  m.advance = [&m]() {
    std::string error;
    if (m.integrator->AdvanceSpans(&error)) return true;
    StopMember(&m.run(), RunStatus::kIntegratorFailure, std::move(error));
    return false;
  };
}

ClosedLoopRun::~ClosedLoopRun() = default;

bool ClosedLoopRun::finished() const { return !impl_->run().running; }
long ClosedLoopRun::samples_taken() const { return impl_->run().k; }
State& ClosedLoopRun::state() { return impl_->run().q; }
ControllerState& ClosedLoopRun::controller_state() { return impl_->run().controller_state; }
const ControlOutput& ClosedLoopRun::last_output() const { return impl_->run().last_output; }
const Controller& ClosedLoopRun::controller() const { return *impl_->controller; }
InputDelayLine* ClosedLoopRun::input_delay() { return impl_->run().delay.get(); }

double ClosedLoopRun::time() const {
  // t_k = k Ts, never accumulated (SPEC §3).
  return static_cast<double>(impl_->run().k) * loop_.scenario().simulation.sample_time;
}

bool ClosedLoopRun::Step() {
  Impl& m = *impl_;
  MemberRun& mb = m.run();
  if (!mb.running) return false;
  const Scenario& sc = loop_.scenario();
  const double t = time();
  if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) {
    StopMember(&mb, RunStatus::kCancelled, "cancelled at t = " + std::to_string(t) + " s");
    return false;
  }
  try {
    ReferenceSample ref;
    if (options_.hold_reference) {
      ref.position = loop_.reference().start();
      ref.velocity.setZero();
    } else {
      ref = loop_.reference().At(t);
    }
    ActiveDisturbances(sc, t, &m.disturbances);
    if (std::optional<RunStop> stop = TakeMemberSample(sc, t, ref, m.disturbances, &options_.stop_after_sample, &mb)) {
      StopMember(&mb, stop->status, std::move(stop->why));
      return false;
    }
    return HoldInterval(sc, t, time(), m.member, *m.integrator, m.advance, &m.splits);
  } catch (const std::exception& ex) {
    StopMember(&mb, RunStatus::kIntegratorFailure, std::string("exception during the run: ") + ex.what());
    return false;
  }
}

RunResult ClosedLoopRun::Result() const {
  RunResult r = MemberResult(impl_->run(), loop_.scenario().simulation.sample_time);
  if (impl_->integrator) r.integrator = impl_->integrator->stats();
  r.wall_ms = NowMs() - impl_->wall_start;
  return r;
}

}  // namespace cleggtune
