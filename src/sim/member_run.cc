#include "sim/member_run.h"

#include <algorithm>
#include <utility>

namespace cleggtune {

MemberRun::MemberRun(const Controller& law, const Scenario& sc, double input_delay, std::uint64_t noise_seed,
                     const RunOptions& options)
    : controller(&law),
      controller_state(law.MakeState()),
      metrics(sc.simulation.sample_time),
      q(sc.initial_state),
      rng(noise_seed),
      n(sc.simulation.NumSamples()) {
  const double Ts = sc.simulation.sample_time;
  if (input_delay > 0) delay = std::make_unique<InputDelayLine>(input_delay, Ts, n);
  if (options.record_log) {
    result.log.emplace();
    RunLog& log = *result.log;
    const auto rows = static_cast<std::size_t>(n);
    log.t.reserve(rows); log.hd.reserve(rows); log.hd_dot.reserve(rows); log.h.reserve(rows);
    log.e.reserve(rows); log.e_measured.reserve(rows); log.s.reserve(rows); log.dbar.reserve(rows);
    log.U.reserve(rows); log.U_D.reserve(rows); log.U_applied.reserve(rows); log.q.reserve(rows);
    log.resets.reserve(rows); log.damped.reserve(rows);
  }
  if (options.tail_seconds > 0) {
    result.tail.emplace();
    // The last sample is t_{N-1}; the tolerance keeps a sample that falls on
    // the window's start (as ComputeEvidence does).
    tail_start = static_cast<double>(n - 1) * Ts - options.tail_seconds - 1e-9 * Ts;
    const auto keep = static_cast<std::size_t>(std::min<double>(static_cast<double>(n),
                                                                options.tail_seconds / Ts + 2.0));
    result.tail->t.reserve(keep);
    result.tail->e.reserve(keep);
  }
}

std::optional<RunStop> TakeMemberSample(const Scenario& sc, double t, const ReferenceSample& ref,
                                        const std::vector<const Disturbance*>& disturbances,
                                        const std::function<std::string(const Metrics&)>* stop_after_sample,
                                        MemberRun* mb) {
  if (std::optional<RunStop> stop = CheckState(mb->q)) return stop;
  const TaskVector noise = DrawNoise(sc.noise, mb->rng, mb->normal);
  const SampleOutcome sample =
      TakeSample(sc, *mb->controller, mb->controller_state, mb->q, ref, noise, disturbances, &mb->metrics);
  mb->last_output = sample.output;
  if (sample.output.damped) ++mb->damped_samples;
  mb->U_applied = sample.U_applied;
  // With a latency the plant receives the commands in flight (plus the
  // disturbances of t_k, which are not delayed); the log keeps the input in
  // effect at t_k.
  if (mb->delay) mb->delayed = DelayedInputsAfterPush(*mb->delay, sample.output.U, disturbances);
  if (RunLog* log = mb->result.log ? &*mb->result.log : nullptr) {
    const ControlOutput& out = sample.output;
    log->t.push_back(t);
    log->hd.push_back(ref.position);
    log->hd_dot.push_back(ref.velocity);
    log->h.push_back(sample.h);
    log->e.push_back(sample.e);
    log->e_measured.push_back(sample.e_measured);
    log->s.push_back(out.s);
    log->dbar.push_back(out.dbar);
    log->U.push_back(out.U);
    log->U_D.push_back(out.U_D);
    log->U_applied.push_back(mb->delay ? mb->delayed.early : sample.U_applied);
    log->q.push_back(mb->q);
    log->resets.push_back(out.resets);
    log->damped.push_back(out.damped ? 1 : 0);
  }
  if (mb->result.tail && t >= mb->tail_start) {
    mb->result.tail->t.push_back(t);
    mb->result.tail->e.push_back(sample.e);
  }
  ++mb->k;
  if (stop_after_sample && *stop_after_sample) {
    std::string why = (*stop_after_sample)(mb->metrics.metrics());
    if (!why.empty()) return RunStop{RunStatus::kConstraint, why + " at t = " + std::to_string(t) + " s"};
  }
  if (std::optional<RunStop> stop = CheckSample(sc, sample, t)) return stop;
  if (mb->k >= mb->n) return RunStop{RunStatus::kOk, ""};
  return std::nullopt;
}

bool HoldInterval(const Scenario& sc, double t, double t_next, std::vector<MemberRun>& members,
                  BatchedPlantIntegrator& integrator, const std::function<bool()>& advance,
                  std::vector<double>* splits) {
  constexpr int kMember = BatchedPlantIntegrator::kMemberSize;
  const double Ts = sc.simulation.sample_time;
  const int S = static_cast<int>(members.size());
  double* z = integrator.state();
  // Hands member m's platform and held input to the integrator for [a, b).
  auto load = [&](int m, const Input& U, double a, double b) {
    MemberRun& mb = members[static_cast<std::size_t>(m)];
    HoldPlatformVelocities(sc, U, mb.q.data());
    std::copy(mb.q.data(), mb.q.data() + kMember, z + kMember * m);
    integrator.SetInput(m, U);
    integrator.SetSpan(m, a, b);
  };
  // Reads member m's platform back and advances its arm exactly.
  auto store = [&](int m, const Input& U, double a, double b) {
    MemberRun& mb = members[static_cast<std::size_t>(m)];
    std::copy(z + kMember * m, z + kMember * (m + 1), mb.q.data());
    AdvanceArm(U, b - a, &mb.q);
  };

  if (integrator.per_member_steps()) {
    // Every member steps on its own, so each is split at its OWN arrival
    // instant only (two parts with a latency that falls inside the
    // interval, one otherwise): its trajectory does not depend on its
    // batch-mates' latencies.
    auto part_of = [&](const MemberRun& mb, int part, double* a, double* b) -> const Input* {
      const bool split = mb.delay && mb.delay->splits_interval();
      if (part == 1 && !split) return nullptr;
      const double at = split ? t + mb.delay->split().fraction : t_next;
      *a = part == 0 ? t : at;
      *b = part == 0 ? at : t_next;
      if (!mb.delay) return &mb.U_applied;
      if (!split) return &mb.delayed.late;
      return part == 0 ? &mb.delayed.early : &mb.delayed.late;
    };
    for (int part = 0; part < 2; ++part) {
      bool any_part = false;
      for (int m = 0; m < S; ++m) {
        const MemberRun& mb = members[static_cast<std::size_t>(m)];
        if (!mb.running) continue;
        double a = t, b = t;
        if (const Input* U = part_of(mb, part, &a, &b)) {
          load(m, *U, a, b);
          any_part = true;
        } else {
          integrator.SetSpan(m, t_next, t_next);
        }
      }
      if (!any_part) break;
      const bool any = advance();
      for (int m = 0; m < S; ++m) {
        const MemberRun& mb = members[static_cast<std::size_t>(m)];
        if (!mb.running) continue;
        double a = t, b = t;
        if (const Input* U = part_of(mb, part, &a, &b)) store(m, *U, a, b);
      }
      if (!any) return false;
    }
    return true;
  }

  // Shared steps (CVODE): the parts are split at the union of the members'
  // arrival instants.
  splits->clear();
  for (const MemberRun& mb : members) {
    if (mb.running && mb.delay && mb.delay->splits_interval()) splits->push_back(mb.delay->split().fraction);
  }
  if (splits->size() > 1) {
    std::sort(splits->begin(), splits->end());
    // Arrivals within 1e-9 Ts of each other are one instant.
    splits->erase(std::unique(splits->begin(), splits->end(),
                              [Ts](double a, double b) { return b - a <= 1e-9 * Ts; }),
                  splits->end());
  }
  const std::size_t parts = splits->size() + 1;
  for (std::size_t part = 0; part < parts; ++part) {
    const double a = part == 0 ? t : t + (*splits)[part - 1];
    const double b = part + 1 == parts ? t_next : t + (*splits)[part];
    // The held input of member mb on [a, b).
    auto held = [&](const MemberRun& mb) -> const Input& {
      if (!mb.delay) return mb.U_applied;
      if (!mb.delay->splits_interval()) return mb.delayed.late;
      return a < t + mb.delay->split().fraction - 1e-9 * Ts ? mb.delayed.early : mb.delayed.late;
    };
    for (int m = 0; m < S; ++m) {
      if (members[static_cast<std::size_t>(m)].running) load(m, held(members[static_cast<std::size_t>(m)]), a, b);
    }
    const bool any = advance();
    for (int m = 0; m < S; ++m) {
      if (members[static_cast<std::size_t>(m)].running) store(m, held(members[static_cast<std::size_t>(m)]), a, b);
    }
    if (!any) return false;
  }
  return true;
}

RunResult MemberResult(const MemberRun& mb, double sample_time) {
  RunResult r = mb.result;
  r.metrics = mb.metrics.metrics();
  r.samples = mb.k;
  r.stop_time = mb.k > 0 ? static_cast<double>(mb.k - 1) * sample_time : 0.0;
  r.damped_samples = mb.damped_samples;
  return r;
}

}  // namespace cleggtune
