// RunValidate (validate.h): achieved metrics of each recording, the nominal
// prediction from its initial state, the band over plant samples, verdicts.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/model/kinematics.h"
#include "cleggtune/runtime/measured_step.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/tuning/robust.h"
#include "cleggtune/validate/validate.h"

namespace cleggtune {
namespace {

// Linear interpolation of `v` (at the increasing times `t`) at `time`,
// holding the end values outside; `hint` walks forward with time.
template <typename V>
V Interpolate(const std::vector<double>& t, const std::vector<V>& v, double time, std::size_t* hint) {
  std::size_t i = *hint;
  while (i + 1 < t.size() && t[i + 1] <= time) ++i;
  *hint = i;
  if (time <= t[i] || i + 1 >= t.size()) return v[i];
  const double w = (time - t[i]) / (t[i + 1] - t[i]);
  return v[i] + (v[i + 1] - v[i]) * w;
}
double Interp(const std::vector<double>& t, const std::vector<double>& v, double time, std::size_t* hint) {
  return Interpolate(t, v, time, hint);
}

// The last sample stamped at or before `time` (1 ns of slack: stamps are
// integer nanoseconds); the first before it.
std::size_t Held(const std::vector<double>& t, double time, std::size_t* hint) {
  std::size_t i = *hint;
  while (i + 1 < t.size() && t[i + 1] <= time + 1e-9) ++i;
  *hint = i;
  return i;
}

// Quantile p of `v` (sorted in place): linear between order statistics,
// h = (n - 1) p (Hyndman and Fan's type 7, numpy's default).
double Quantile(std::vector<double>& v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Sampled {
  std::vector<State> q;
  std::vector<TaskVector> hd;
  std::vector<Input> U, U_D;
  std::vector<int> resets;
};

Sampled SampleRecording(const Recording& r, double start, long n, double ts) {
  Sampled s;
  std::size_t hp = 0, hj = 0, hc = 0, ha = 0, hr = 0, hu = 0;
  std::vector<Eigen::Vector3d> theta(r.theta.size());
  for (std::size_t i = 0; i < theta.size(); ++i) theta[i] = Eigen::Vector3d(r.theta[i][0], r.theta[i][1], r.theta[i][2]);
  for (long k = 0; k < n; ++k) {
    const double t = start + static_cast<double>(k) * ts;
    State q;
    std::size_t h = hp;
    q[kX] = Interp(r.pose_t, r.x, t, &h);
    h = hp;
    q[kY] = Interp(r.pose_t, r.y, t, &h);
    h = hp;
    q[kPsi] = Interp(r.pose_t, r.psi, t, &h);
    h = hp;
    q[kU] = Interp(r.pose_t, r.u, t, &h);
    q[kOmega] = Interp(r.pose_t, r.omega, t, &hp);
    const Eigen::Vector3d th = Interpolate(r.joints_t, theta, t, &hj);
    q[kTheta1] = th[0];
    q[kTheta2] = th[1];
    q[kTheta3] = th[2];
    s.q.push_back(q);
    const std::size_t c = Held(r.command_t, t, &hc);
    const std::size_t a = Held(r.arm_command_t, t, &ha);
    Input U;
    U << r.command[c][0], r.command[c][1], r.arm_command[a][0], r.arm_command[a][1], r.arm_command[a][2];
    s.U.push_back(U);
    if (!r.reference_t.empty()) s.hd.push_back(Interpolate(r.reference_t, r.reference, t, &hr));
    if (!r.U_D.empty() || !r.resets.empty()) {
      const std::size_t row = Held(r.pose_t, t, &hu);
      if (!r.U_D.empty()) s.U_D.push_back(r.U_D[row]);
      if (!r.resets.empty()) s.resets.push_back(r.resets[row]);
    }
  }
  return s;
}

struct Band {
  std::vector<Metrics> metrics;  // members that ran to the end
  int members = 0, stopped = 0;
  std::vector<RunResult> logged;  // standalone runs with logs (figures)
};

// The band's members: the plant samples (the covariance, when the model has
// one) under each noise seed, as robust tuning draws them.
Band RunBand(const ValidateStudy& v, const Scenario& scenario, bool logs, std::string* source, bool* delay_drawn) {
  Band band;
  const BandOptions& b = v.band;
  if (b.samples == 0) {
    *source = "none (band.samples: 0): the nominal prediction only";
    return band;
  }
  tuning::RobustOptions o;
  o.samples = v.model.has_covariance ? b.samples : 1;
  o.seed = b.seed;
  o.noise_seeds = b.noise_seeds;
  tuning::PlantUncertainty& u = o.plant_uncertainty;
  u.scale = b.scale;
  u.mean = v.model.B;
  if (v.model.has_covariance) {
    std::vector<double> c;
    for (const auto& row : v.model.covariance) c.insert(c.end(), row.begin(), row.end());
    u.covariance = c;
    if (v.input_delay_covariance.size() == 7 && v.input_delay_covariance[6] > 0) {
      // A 7 x 7 covariance: the delay drawn jointly with B (its normal
      // conditional on the sample's B), as robust tuning draws it.
      u.input_delay_mean = v.model.input_delay;
      u.input_delay_covariance = v.input_delay_covariance;
      *delay_drawn = true;
    }
    *source = "the covariance of " + v.model_file + " (scale " + std::to_string(b.scale) + ")" +
              (*delay_drawn ? ", the input delay drawn from its variance" : ", the input delay fixed") +
              (b.noise_seeds > 0 ? ", " + std::to_string(b.noise_seeds) + " noise sequences" : "");
  } else {
    u.B_std = std::array<double, 6>{};
    *source = std::string("noise only: the model has no covariance (") +
              (v.model_file.empty() ? "a plant block" : v.model_file) + "), so B and the delay are the model's" +
              (b.noise_seeds > 0 ? "; " + std::to_string(b.noise_seeds) + " noise sequences"
                                 : "; no noise sequences either (band.noise_seeds: 0), so the band is the nominal run");
  }
  tuning::PlantSamples plants;
  try {
    plants = tuning::DrawPlantSamples(o, v.model.B);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(v.model_file.empty() ? v.path : v.model_file, 0, "identification.covariance",
                      std::string("cannot draw plant samples: ") + e.what());
  }
  const tuning::RobustMembers m =
      tuning::RobustMembersOf(plants.B, tuning::RobustNoiseSeeds(o, scenario.noise.seed), plants.input_delay);
  const BatchedClosedLoop batch(scenario, m.B, m.input_delay, m.noise_seeds);
  const BatchRunResult runs = batch.Run(v.controller);
  ThrowIfCancelled();
  band.members = batch.size();
  for (const RunResult& r : runs.members) {
    if (r.status == RunStatus::kOk) band.metrics.push_back(r.metrics);
    else ++band.stopped;
  }
  if (logs) {
    // The batch keeps no per-sample log: the figure's band comes from each
    // member's standalone run (BatchedClosedLoop::MemberScenario), which the
    // batch's member equals up to the integrator tolerance.
    std::vector<std::future<RunResult>> futures;
    for (int i = 0; i < batch.size(); ++i) {
      futures.push_back(std::async(std::launch::deferred, [&, i] {
        RunOptions ro;
        ro.record_log = true;
        return ClosedLoop(batch.MemberScenario(i)).Run(v.controller, ro);
      }));
    }
    for (auto& f : futures) {
      band.logged.push_back(f.get());
      ThrowIfCancelled();
    }
  }
  return band;
}

LogValidation ValidateLog(const ValidateStudy& v, const RecordingSource& src, const Recording& rec, bool logs,
                          std::string* band_source, bool* delay_drawn) {
  LogValidation out;
  out.source = rec.source;
  out.notes = rec.notes;
  const Scenario& base = v.study.scenario;
  const double ts = base.simulation.sample_time;
  const double start = src.start.value_or(v.start);
  out.start = start;
  out.sample_time = ts;
  const double first = std::max({rec.pose_t.front(), rec.joints_t.front()});
  if (start < first - 1e-9) {
    throw ConfigError(v.path, 0, src.start ? src.key + ".start" : "task.start",
                      "the task starts at " + std::to_string(start) + " s but " + src.path +
                          " has pose and joints only from " + std::to_string(first) + " s (s from the first command)");
  }
  const double last = std::min({rec.pose_t.back(), rec.joints_t.back()});
  const long recorded = static_cast<long>(std::floor((last - start) / ts + 1e-6)) + 1;
  const long n = std::min(recorded, base.simulation.NumSamples());
  if (n < 2) {
    throw ConfigError(v.path, 0, src.start ? src.key + ".start" : "task.start",
                      src.path + " ends at " + std::to_string(last) + " s: fewer than 2 samples after the task's start " +
                          std::to_string(start) + " s");
  }
  out.samples = n;
  if (recorded < base.simulation.NumSamples())
    out.notes.push_back("the recording covers " + std::to_string(n) + " of the task's " +
                        std::to_string(base.simulation.NumSamples()) + " samples: both sides compare those");
  Sampled s = SampleRecording(rec, start, n, ts);
  if (!v.measured_initial_velocity || !rec.has_velocity) {
    s.q.front()[kU] = base.initial_state[kU];
    s.q.front()[kOmega] = base.initial_state[kOmega];
  }
  out.initial_state = s.q.front();

  // The prediction: the study's task from the recorded initial state.
  Scenario scenario = base;
  scenario.initial_state = s.q.front();
  scenario.simulation.duration = static_cast<double>(n) * ts;
  const ClosedLoop loop(scenario);
  RunOptions ro;
  ro.record_log = true;
  out.predicted = loop.Run(v.controller, ro);
  ThrowIfCancelled();
  if (out.predicted.status != RunStatus::kOk)
    out.notes.push_back("the nominal prediction stopped early: " + out.predicted.message);

  // Achieved: the end effector by forward kinematics of the measured pose
  // and joints, against the recorded reference (or the study's from the start).
  out.recorded_reference = !s.hd.empty();
  std::vector<TaskVector> e(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    TaskVector h;
    EndEffectorKinematics<double>(scenario.plant, s.q[static_cast<std::size_t>(k)], &h, nullptr);
    const TaskVector hd = out.recorded_reference ? s.hd[static_cast<std::size_t>(k)]
                                                 : loop.reference().At(static_cast<double>(k) * ts).position;
    e[static_cast<std::size_t>(k)] = hd - h;
  }
  // U_D and the resets, when the recording does not carry them, are
  // revealed by replaying the law (the runtime's step, what the robot runs)
  // on the recorded pose and joints; its commands against the recorded
  // ones say whether the robot ran this law on this task.
  const bool replay_ud = s.U_D.empty(), replay_resets = s.resets.empty();
  if (replay_ud || replay_resets) {
    const std::unique_ptr<Controller> law = MakeController(v.controller, ts);
    ControllerState state = law->MakeState();
    std::vector<Input> ud;
    std::vector<int> fired;
    double worst = 0.0, scale = 0.0;
    for (long k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(k);
      const TaskVector hd = s.hd.empty() ? loop.reference().At(static_cast<double>(k) * ts).position : s.hd[i];
      const TaskVector hd_dot = loop.reference().At(static_cast<double>(k) * ts).velocity;
      const MeasuredSample m = StepAtMeasurement(*law, state, scenario.plant, s.q[i], hd, hd_dot, nullptr,
                                                 scenario.limits ? &*scenario.limits : nullptr,
                                                 &scenario.actuator_limits);
      ud.push_back(m.output.U_D);
      fired.push_back(m.output.resets);
      worst = std::max(worst, (m.output.U - s.U[i]).cwiseAbs().maxCoeff());
      scale = std::max(scale, s.U[i].cwiseAbs().maxCoeff());
    }
    if (s.U_D.empty()) s.U_D = ud;
    if (s.resets.empty()) s.resets = fired;
    out.replay_max_difference = worst;
    const bool same = worst <= 1e-6 * std::max(1.0, scale);
    out.notes.push_back(std::string("TVu_D and resets revealed by replaying the law on the recorded pose and joints; ") +
                        "its commands differ from the recorded ones by at most " + std::to_string(worst) +
                        (same ? " (the robot ran this law on this task)"
                              : ": the robot did not run exactly this law on this task (other gains, a latency "
                                "before the command was logged, or noise on the pose): TVu_D and resets are the replay's"));
  }
  out.achieved = ComputeMetrics(ts, e, s.U, s.U_D, s.resets);

  const Band band = RunBand(v, scenario, logs, band_source, delay_drawn);
  out.band_members = band.members;
  out.band_stopped = band.stopped;
  if (band.stopped > 0)
    out.notes.push_back(std::to_string(band.stopped) + " of the band's " + std::to_string(band.members) +
                        " samples stopped early (diverged): the band is over the others");
  for (const MetricInfo& info : MetricCatalogue()) {
    MetricVerdict mv;
    mv.name = info.name;
    mv.replayed = (info.id == Metric::kTVuD && replay_ud) || (info.id == Metric::kResets && replay_resets);
    mv.achieved = out.achieved[info.id];
    mv.predicted = out.predicted.metrics[info.id];
    double lo = mv.predicted, hi = mv.predicted;
    if (!band.metrics.empty()) {
      std::vector<double> values;
      for (const Metrics& m : band.metrics) values.push_back(m[info.id]);
      lo = std::min(lo, Quantile(values, v.band.quantiles[0]));
      hi = std::max(hi, Quantile(values, v.band.quantiles[1]));
    }
    mv.band = {lo, hi};
    const double tol = v.band.tolerance * std::max({std::abs(lo), std::abs(hi)}) + 1e-12;
    mv.verdict = mv.achieved < lo - tol ? Verdict::kBetter : mv.achieved > hi + tol ? Verdict::kWorse : Verdict::kInside;
    if (!mv.recorded) mv.verdict = Verdict::kInside;
    if (mv.verdict != Verdict::kInside) out.inside = false;
    out.metrics.push_back(mv);
  }

  // The series of the figures.
  ValidateSeries& fs = out.series;
  const RunLog* plog = out.predicted.log ? &*out.predicted.log : nullptr;
  for (long k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    fs.t.push_back(static_cast<double>(k) * ts);
    fs.achieved_e.push_back(e[i]);
    fs.achieved_U.push_back(s.U[i]);
    const bool have = plog && i < plog->e.size();
    fs.predicted_e.push_back(have ? plog->e[i] : TaskVector::Constant(NAN));
    fs.predicted_U.push_back(have ? plog->U[i] : Input::Constant(NAN));
    TaskVector lo = fs.predicted_e.back(), hi = lo;
    if (!band.logged.empty()) {
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> values;
        for (const RunResult& r : band.logged) {
          if (r.log && i < r.log->e.size()) values.push_back(r.log->e[i][axis]);
        }
        if (values.empty()) continue;
        std::vector<double> copy = values;
        lo[axis] = std::min(lo[axis], Quantile(values, v.band.quantiles[0]));
        hi[axis] = std::max(hi[axis], Quantile(copy, v.band.quantiles[1]));
      }
    }
    fs.band_lo.push_back(lo);
    fs.band_hi.push_back(hi);
  }
  return out;
}

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kBetter: return "better";
    case Verdict::kWorse: return "worse";
    case Verdict::kInside:
    default: return "inside";
  }
}

ValidateResult RunValidate(const ValidateStudy& study) {
  const auto t0 = std::chrono::steady_clock::now();
  ValidateResult result;
  result.study = study;
  std::vector<PlatformLog> platform;
  for (const RecordingSource& src : study.logs) {
    const Recording rec = ReadRecording(src);
    ThrowIfCancelled();
    result.logs.push_back(ValidateLog(study, src, rec, study.plots, &result.band_source, &result.delay_drawn));
    const LogValidation& lv = result.logs.back();
    if (!lv.inside) result.inside = false;
    if (rec.has_velocity) {
      try {
        platform.push_back(RecordingPlatformLog(src, rec, lv.start,
                                                lv.start + static_cast<double>(lv.samples - 1) * lv.sample_time));
      } catch (const ConfigError& e) {
        result.logs.back().notes.push_back(std::string("not used by the diagnosis: ") + e.what());
      }
    }
  }
  // The diagnosis: the platform identified again from the recordings.
  IdentificationOptions options;
  options.estimate_input_delay = true;
  bool worse = false;
  for (const LogValidation& l : result.logs) {
    for (const MetricVerdict& m : l.metrics) worse = worse || (m.recorded && m.verdict == Verdict::kWorse);
  }
  const MetricsOutcome outcome = result.inside ? MetricsOutcome::kInsideBand
                                 : worse       ? MetricsOutcome::kOutsideWorse
                                               : MetricsOutcome::kOutsideBetter;
  if (platform.empty()) {
    result.diagnosis.ran = false;
    result.diagnosis.why_not = "no recording has the platform's measured velocities (u, omega)";
    result.diagnosis.next_step = "none";
  } else {
    try {
      result.diagnosis = DiagnoseModel(platform, study.model, options, outcome);
    } catch (const std::invalid_argument& e) {
      result.diagnosis.ran = false;
      result.diagnosis.why_not = e.what();
    }
  }
  ThrowIfCancelled();
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace cleggtune
