// The tuning workflow's computation: a validated TuningStudy -> RunTuning
// (the searches: no files, no printing) -> TuningStudyResult. The results
// directory around it (--resume, --overwrite, the files) is app/tune_workflow.
#include "cleggtune/tuning/tuning_study.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/byte_codec.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/clock.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/robust.h"
#include "cleggtune/tuning/study_time_left.h"
#include "tuning/archive_codec.h"

namespace cleggtune::tuning {

namespace {

double MetricOf(const std::vector<std::string>& names, const std::vector<double>& values, const std::string& name) {
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
    if (names[i] == name) return values[i];
  }
  return std::nan("");
}

TunedPoint MakePoint(const ClosedLoopProblem& problem, const FrontSearchResult& search, std::size_t index) {
  const ArchiveEntry& e = search.archive[index];
  TunedPoint p;
  p.archive_index = index;
  p.controller = problem.ControllerWithParameters(e.parameters);
  p.gains = e.parameters;
  p.metrics = e.evaluation.metrics;
  p.objectives = e.objectives;
  p.on_bound = problem.space().OnBound(e.x);
  p.feasible = e.feasible;
  return p;
}

// One logged nominal run (the scenario's plant, its noise and latency) per
// front point that needs one: every point's peaks in a study with limits,
// the thinned time response of TunedPoint::kResponsePoints points spread
// over the front's ranks and of the knee. A run cut off by Ctrl-C leaves NaN
// peaks and no response (the study is then interrupted anyway).
void AddNominalRuns(const ClosedLoop& loop, std::vector<TunedPoint>* points, std::optional<std::size_t> knee_archive) {
  const std::vector<std::string> names = PeakNames(loop.scenario());
  const std::size_t n = points->size();
  const std::size_t m = std::min<std::size_t>(n, TunedPoint::kResponsePoints);
  std::vector<bool> respond(n, false);
  for (std::size_t i = 0; i < m; ++i) respond[m > 1 ? (i * (n - 1) + (m - 1) / 2) / (m - 1) : 0] = true;
  RunOptions options;
  options.record_log = true;
  for (std::size_t k = 0; k < n; ++k) {
    TunedPoint& p = (*points)[k];
    const bool want = respond[k] || (knee_archive && *knee_archive == p.archive_index);
    if (names.empty() && !want) continue;
    const RunResult r = loop.Run(p.controller, options);
    const bool ok = r.status != RunStatus::kCancelled && r.log;
    if (!names.empty()) p.peaks = ok ? InputPeaks(loop.scenario(), *r.log) : std::vector<double>(names.size(), std::nan(""));
    if (want && ok) p.response = ThinResponse(loop.scenario(), *r.log, TunedPoint::kResponseIntervals);
  }
}

// A controller under the plant samples (no early stop: the whole record).
SampledPoint Sampled(const RobustClosedLoopProblem& problem, const ControllerConfig& controller,
                     const std::vector<MetricConstraint>& constraints, const std::vector<std::string>& metric_names,
                     BatchRunResult* runs = nullptr) {
  SampledPoint p;
  p.evaluation = problem.EvaluateController(controller, {}, runs);
  p.feasible = SatisfiesConstraints(p.evaluation, constraints, metric_names);
  return p;
}

// SampledPoint::spread of objective `name` over the samples' runs, relative
// to the nominal value.
double RelativeSpread(const BatchRunResult& runs, const std::vector<std::string>& metric_names,
                      const std::string& name, double nominal, double sample_time) {
  const auto it = std::find(metric_names.begin(), metric_names.end(), name);
  const int index = static_cast<int>(it - metric_names.begin());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const RunResult& r : runs.members) {
    if (r.status != RunStatus::kOk) return std::numeric_limits<double>::infinity();
    const double v = index < ClosedLoopProblem::kSamplesIndex
                         ? ClosedLoopProblem::RunMetric(r.metrics, index, sample_time)
                         : static_cast<double>(r.samples);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (runs.members.empty()) return 0.0;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return std::numeric_limits<double>::infinity();
  const double scale = std::abs(nominal);
  if (hi == lo) return 0.0;
  return scale > 0 ? (hi - lo) / scale : std::numeric_limits<double>::infinity();
}

// The nominal front of a robust study's controller (the same recipe on the
// scenario's B, its own cache: not in evaluations.csv's archive) and its
// points under the plant samples.
//
// Ctrl-C in either step ends it with nominal_search.status kInterrupted
// (the caller then drops the comparison and commits the interrupted set, as
// for an interruption of the main search; --resume computes it again).
//
// Time budget: the search gets options.max_seconds; the sampling of its
// front may run until `deadline` on the budget clock, or for `reserve` s if
// the search's last round ran past it. A point not started by then is not
// evaluated, and *sampling_cut says so (the caller drops the comparison: a
// front with points missing would mislead).
RobustComparison CompareWithNominal(const ClosedLoopProblem& nominal, const RobustClosedLoopProblem& robust,
                                    const FrontSearchOptions& options, const ControllerTuning& c,
                                    const std::vector<std::string>& metric_names,
                                    const std::function<void(const SearchProgress&)>& on_progress,
                                    const std::function<double()>& clock, double deadline, double reserve,
                                    bool* sampling_cut) {
  RobustComparison out;
  FrontSearchOptions so = options;
  so.max_new_evaluations = -1;  // --stop-after counts the robust evaluations
  FrontSearchCallbacks callbacks;
  const auto progress = [&](SearchProgress p, const std::string& step) {
    if (!on_progress) return;
    p.phase = "nominal comparison: " + step;
    on_progress(p);
  };
  // A line before the first round: the phase is visible as soon as it starts.
  progress(SearchProgress{"", 0, so.max_evaluations, 0, 0}, "search");
  callbacks.on_progress = [&](const SearchProgress& p) { progress(p, p.phase); };
  out.nominal_search = SearchFront(nominal, so, nullptr, callbacks);
  if (out.nominal_search.status == SearchStatus::kInterrupted) return out;
  for (std::size_t k : out.nominal_search.front) {
    out.nominal_front.push_back(MakePoint(nominal, out.nominal_search, k));
    if (out.nominal_search.knee && *out.nominal_search.knee == k) out.nominal_knee = out.nominal_front.size() - 1;
  }
  // One task per front point (its S plant samples in one batched run), on
  // this process's threads or spread over the ranks of a distributed study;
  // each point's evaluation comes back exactly (exec/task_executor.h).
  out.nominal_sampled.resize(out.nominal_front.size());
  std::vector<ExecutorTask> jobs(out.nominal_front.size());
  std::atomic<bool> cut{false};
  const double sampling_end = std::max(deadline, clock() + reserve);
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    SampledPoint& point = out.nominal_sampled[k];
    jobs[k].cost = 1.0;
    jobs[k].run = [&, k](TaskContext&) {
      if (CancellationRequested()) return;  // the comparison is dropped (below)
      if (clock() >= sampling_end) {
        cut = true;  // the time budget is used up: dropped too
        return;
      }
      BatchRunResult runs;
      SampledPoint& p = out.nominal_sampled[k];
      p = Sampled(robust, out.nominal_front[k].controller, so.constraints, metric_names, &runs);
      const double Ts = robust.batch().scenario().simulation.sample_time;
      for (std::size_t o = 0; o < 2; ++o)
        p.spread[o] = RelativeSpread(runs, metric_names, so.objectives[o], out.nominal_front[k].objectives[o], Ts);
    };
    jobs[k].result = [&point](ByteCodec& c) { CodeAll(c, point.evaluation, point.feasible, point.spread); };
  }
  SearchProgress sampling;  // no budget: a step of its own
  sampling.front_size = out.nominal_front.size();
  progress(sampling, "the front under the " + std::to_string(robust.batch().size()) + " plant samples");
  RunSpec spec;
  spec.threads = so.threads;
  // Ctrl-C: the points not yet started return at once, and the study ends
  // as interrupted (not with Cancelled, which would commit nothing).
  spec.stop_on_cancel = false;
  TaskExecutor& executor = so.executor ? *so.executor : ProcessExecutor();
  executor.Run(jobs, spec);
  // Every rank of a distributed study decides alike (the flag reaches the
  // ranks at different times): stopped if it was seen anywhere.
  bool stopped = CancellationRequested();
  bool timed_out = cut.load();
  for (const std::string& f : executor.AllGather(std::string{stopped ? '1' : '0', timed_out ? '1' : '0'})) {
    stopped = stopped || (f.size() == 2 && f[0] == '1');
    timed_out = timed_out || (f.size() == 2 && f[1] == '1');
  }
  if (stopped) {
    out.nominal_search.status = SearchStatus::kInterrupted;
    return out;
  }
  if (timed_out) {
    *sampling_cut = true;
    return out;
  }
  // Both fronts in the statistic's units, on the normalisation of their union.
  const auto objective = [&](const Evaluation& e, int i) { return MetricOf(metric_names, e.metrics, so.objectives[static_cast<std::size_t>(i)]); };
  std::vector<ObjectivePoint> sampled;
  for (const SampledPoint& p : out.nominal_sampled) {
    if (p.feasible) sampled.push_back({objective(p.evaluation, 0), objective(p.evaluation, 1)});
    else ++out.nominal_sampled_infeasible;
  }
  std::vector<ObjectivePoint> robust_front;
  for (const TunedPoint& p : c.front) robust_front.push_back(p.objectives);
  std::vector<ObjectivePoint> sampled_front;
  for (std::size_t k : NonDominatedIndices(sampled)) sampled_front.push_back(sampled[k]);
  const std::vector<double> hv = CommonHypervolumes({robust_front, sampled_front});
  out.robust_hypervolume = hv[0];
  out.nominal_sampled_hypervolume = hv[1];
  out.nominal_dominated_by_robust = DominatedShare(sampled, robust_front);
  out.robust_dominated_by_nominal = DominatedShare(robust_front, sampled);
  // Can the samples matter? The largest spread of each objective over the
  // nominal front (NaN spreads, of points not evaluated, count as unknown:
  // no verdict).
  bool known = !out.nominal_sampled.empty();
  for (const SampledPoint& p : out.nominal_sampled) {
    for (std::size_t o = 0; o < 2; ++o) {
      if (std::isnan(p.spread[o])) known = false;
      else out.largest_spread[o] = std::max(out.largest_spread[o], p.spread[o]);
    }
  }
  out.samples_cannot_matter = known && out.largest_spread[0] <= RobustComparison::kSpreadThreshold &&
                              out.largest_spread[1] <= RobustComparison::kSpreadThreshold;
  return out;
}

std::string SamplesCannotMatterWarning(const std::string& controller, const RobustComparison& r, int samples,
                                       const FrontSearchOptions& so) {
  const auto percent = [](double x) {
    std::ostringstream s;
    s << std::setprecision(2) << 100.0 * x << " %";
    return s.str();
  };
  return controller + ": the " + std::to_string(samples) + " robust samples move no objective of the nominal front by " +
         "more than " + percent(RobustComparison::kSpreadThreshold) + " (largest spread over the samples: " +
         so.objectives[0] + " " + percent(r.largest_spread[0]) + ", " + so.objectives[1] + " " +
         percent(r.largest_spread[1]) + " of the nominal value): the robust front is the nominal front at " +
         std::to_string(samples) + " times the cost; widen robust.plant_uncertainty (scale) or tune without `robust:`";
}

// The seconds of a budget as written ("120", "0.5").
std::string FormatSeconds(double s) {
  std::ostringstream text;
  text << s;
  return text.str();
}

// The search options of the recipe with the command line's overrides.
FrontSearchOptions SearchOptionsOf(const TuningStudy& t, const TuneOptions& opt) {
  FrontSearchOptions o = t.recipe.SearchOptions();
  if (opt.threads >= 0) o.threads = opt.threads;
  if (opt.max_evaluations > 0) o.max_evaluations = opt.max_evaluations;
  if (opt.max_seconds > 0) o.max_seconds = opt.max_seconds;
  o.stop = opt.stop;
  o.executor = opt.executor;
  return o;
}

}  // namespace

// The tuned controllers of the study, in `tune` order.
std::vector<ControllerConfig> TunedControllers(const TuningStudy& t) {
  std::vector<ControllerConfig> out;
  for (const std::string& name : t.tune) {
    const auto it = std::find_if(t.study.controllers.begin(), t.study.controllers.end(),
                                 [&](const ControllerConfig& c) { return c.name == name; });
    if (it == t.study.controllers.end()) throw std::invalid_argument("no controller named '" + name + "' in the study");
    out.push_back(*it);
  }
  if (out.empty()) throw std::invalid_argument("the study tunes no controller");
  return out;
}

bool SatisfiesConstraints(const Evaluation& e, const std::vector<MetricConstraint>& constraints,
                          const std::vector<std::string>& metric_names) {
  if (!e.completed) return false;
  for (const MetricConstraint& mc : constraints) {
    const double v = MetricOf(metric_names, e.metrics, mc.metric);
    if (mc.max && !(v <= *mc.max)) return false;
    if (mc.min && !(v >= *mc.min)) return false;
  }
  return true;
}

std::vector<std::string> PeakNames(const Scenario& scenario) {
  if (!scenario.limits && !scenario.actuator_limits.IsSet()) return {};
  std::vector<std::string> names = {"peak_u", "peak_omega", "peak_dth1", "peak_dth2", "peak_dth3"};
  if (scenario.actuator_limits.wheel_speed) {
    names.emplace_back("peak_wheel_R");
    names.emplace_back("peak_wheel_L");
  }
  return names;
}

std::vector<double> InputPeaks(const Scenario& scenario, const RunLog& log) {
  const std::size_t n = PeakNames(scenario).size();
  std::vector<double> peaks(n, 0.0);
  if (n == 0) return peaks;
  const bool wheels = scenario.actuator_limits.wheel_speed.has_value();
  for (const Input& U : log.U) {
    for (int i = 0; i < kInputSize; ++i) peaks[static_cast<std::size_t>(i)] = std::max(peaks[static_cast<std::size_t>(i)], std::abs(U[i]));
    if (wheels) {
      const Eigen::Vector2d w = scenario.actuator_limits.WheelSpeeds(U[0], U[1]);
      peaks[kInputSize] = std::max(peaks[kInputSize], std::abs(w[0]));
      peaks[kInputSize + 1] = std::max(peaks[kInputSize + 1], std::abs(w[1]));
    }
  }
  return peaks;
}

std::vector<double> CommonHypervolumes(const std::vector<std::vector<ObjectivePoint>>& fronts,
                                       HypervolumeReport* common) {
  std::vector<ObjectivePoint> all;
  for (const auto& f : fronts) all.insert(all.end(), f.begin(), f.end());
  const Normalisation n = NormalisationOf(all);
  std::vector<double> hv;
  for (const auto& f : fronts) hv.push_back(NormalisedHypervolume(f, n).hypervolume);
  if (common) *common = NormalisedHypervolume(all, n);
  return hv;
}

std::vector<std::string> StudyParameterNames(const std::vector<ControllerConfig>& controllers,
                                             const TuningRecipe* recipe) {
  // The gains of the registry's default search spaces that some tuned
  // controller's type has, in the registry's order: for SMC and SMC+Clegg
  // lambda1, kD, delta, K_Cl.
  std::vector<std::string> names;
  for (const GainRange& g : TuningRecipe::DefaultGains()) {
    for (const ControllerConfig& c : controllers) {
      if (c.HasKey(g.name)) {
        names.push_back(g.name);
        break;
      }
    }
  }
  // K_Cl is a column of every study (empty where the type has no reset), as
  // the paper compares SMC (no reset) with SMC+Clegg.
  if (std::find(names.begin(), names.end(), "K_Cl") == names.end()) {
    for (const GainRange& g : TuningRecipe::DefaultGains()) {
      if (g.name == "K_Cl") names.push_back("K_Cl");
    }
  }
  // The opt-in gains only where the recipe searches them for some tuned
  // controller: a study that does not keeps its columns.
  if (recipe) {
    for (const GainRange& g : TuningRecipe::SearchableGains()) {
      if (std::find(names.begin(), names.end(), g.name) != names.end()) continue;
      for (const ControllerConfig& c : controllers) {
        const SearchSpace space = recipe->SearchSpaceFor(c);
        if (std::any_of(space.gains.begin(), space.gains.end(), [&](const GainRange& r) { return r.name == g.name; })) {
          names.push_back(g.name);
          break;
        }
      }
    }
  }
  return names;
}

TuningStudyResult RunTuning(const TuningStudy& t, const TuneOptions& opt, const TuningSession& session) {
  const double t0 = NowMs();
  TuningStudyResult res;
  res.study = t;
  res.out_dir = opt.out_dir.empty() ? "results/" + t.study.scenario.name : opt.out_dir;
  const ClosedLoop loop(t.study.scenario);
  const std::vector<ControllerConfig> tuned = TunedControllers(t);
  res.parameter_names = StudyParameterNames(tuned, &t.recipe);

  // A robust study: the plant samples, drawn once (common random numbers),
  // and the batch that runs every candidate on all of them.
  std::unique_ptr<BatchedClosedLoop> batch;
  if (t.recipe.robust) {
    res.plant_samples = DrawPlantSamples(*t.recipe.robust, t.study.scenario.plant.B);
    // With robust.noise_seeds: every plant sample under each noise sequence.
    res.noise_seeds = RobustNoiseSeeds(*t.recipe.robust, t.study.scenario.noise.seed);
    RobustMembers members = RobustMembersOf(res.plant_samples->B, res.noise_seeds, res.plant_samples->input_delay);
    if (!res.noise_seeds.empty() && !(t.study.scenario.noise.position_std > 0))
      res.warnings.push_back("robust.noise_seeds = " + std::to_string(res.noise_seeds.size()) +
                             " but noise.position_std is 0: every noise seed gives the same run, at " +
                             std::to_string(res.noise_seeds.size()) + " times the cost");
    batch = std::make_unique<BatchedClosedLoop>(t.study.scenario, std::move(members.B), std::move(members.input_delay),
                                                std::move(members.noise_seeds));
  }
  // One problem per tuned controller (and its nominal twin in a robust study).
  std::vector<std::unique_ptr<ClosedLoopProblem>> problems, nominal_problems;
  for (const ControllerConfig& c : tuned) {
    nominal_problems.push_back(
        std::make_unique<ClosedLoopProblem>(loop, c, t.recipe.SearchSpaceFor(c), res.parameter_names));
    if (batch)
      problems.push_back(std::make_unique<RobustClosedLoopProblem>(loop, *batch, t.recipe.robust->statistic,
                                                                   t.recipe.robust->alpha, c,
                                                                   t.recipe.SearchSpaceFor(c), res.parameter_names));
    else
      problems.push_back(
          std::make_unique<ClosedLoopProblem>(loop, c, t.recipe.SearchSpaceFor(c), res.parameter_names));
    // A delay_margin constraint (nominal studies only: the recipe refuses it
    // with robust) adds the margin to every otherwise feasible evaluation.
    if (!batch) {
      if (std::optional<DelayMarginCheck> check = DelayMarginCheckOf(t.recipe.constraints))
        problems.back()->ConstrainDelayMargin(std::move(*check));
    }
  }
  res.metric_names = problems.front()->MetricNames();
  res.peak_names = PeakNames(t.study.scenario);

  const FrontSearchOptions base = SearchOptionsOf(t, opt);
  res.evaluations_budget = base.max_evaluations;
  res.seconds_budget = base.max_seconds;
  for (const auto& p : problems) {
    std::string error;
    if (!base.IsValid(*p, &error)) throw ConfigError(t.recipe.path.empty() ? t.path : t.recipe.path, 0, "", error);
  }
  res.preloaded = session.preloaded;
  res.resume_rejected = session.resume_rejected;
  res.ranks = (opt.executor ? *opt.executor : ProcessExecutor()).ranks();

  // The clock of the time budget: budget.seconds bounds each controller's
  // whole work (its search, its configured runs and, in a robust study,
  // the nominal comparison search and the sampling of that front).
  const std::function<double()> clock =
      opt.clock ? opt.clock : std::function<double()>([] { return NowMs() / 1000.0; });
  const bool compares = batch && t.recipe.robust->nominal_front;

  // The searches, one controller after the other (each in parallel).
  long new_left = opt.stop_after;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const ClosedLoopProblem& problem = *problems[i];
    const std::string name = problem.base().name;
    const double c0 = NowMs();
    const double budget_start = clock();
    const auto budget_left = [&] { return base.max_seconds - (clock() - budget_start); };
    FrontSearchOptions so = base;
    so.clock = clock;
    // A robust search that the time budget stops leaves a quarter of it to
    // the nominal comparison (which otherwise gets whatever is left).
    if (compares) so.max_seconds = base.max_seconds * kRobustSearchShare;
    so.initial_points = {problem.ScaledOf(problem.base())};
    so.max_new_evaluations = new_left;
    FrontSearchCallbacks callbacks;
    if (session.on_new_evaluation)
      callbacks.on_new_evaluation = [&](const ArchiveEntry& e) { session.on_new_evaluation(name, e); };
    if (opt.on_progress) callbacks.on_progress = [&](const SearchProgress& p) { opt.on_progress(name, p); };
    ControllerTuning c;
    c.configured = problem.base();
    c.space = problem.space();
    EvaluationCache* cache = nullptr;
    if (const auto it = session.caches.find(name); it != session.caches.end()) cache = it->second.get();
    // A line before the first round: the controller's start is visible (and
    // timed by the estimate of the time left) as soon as it happens.
    if (opt.on_progress) opt.on_progress(name, SearchProgress{"search", 0, so.max_evaluations, 0, 0});
    c.search = SearchFront(problem, so, cache, callbacks);
    if (new_left >= 0) new_left = std::max(0L, new_left - c.search.simulations);
    res.threads = c.search.threads;
    for (std::size_t k : c.search.front) c.front.push_back(MakePoint(problem, c.search, k));
    AddNominalRuns(loop, &c.front, c.search.knee);
    if (c.search.knee) c.knee = MakePoint(problem, c.search, *c.search.knee);
    for (int a = 0; a < 2; ++a) {
      if (c.search.anchors[a]) c.anchors[a] = MakePoint(problem, c.search, *c.search.anchors[a]);
    }
    c.hypervolume = NormalisedHypervolume(FrontPoints(c.search), NormalisationOf(FrontPoints(c.search)));
    // The configured gains exactly as given (they may lie outside the box).
    c.configured_run = loop.Run(c.configured);
    {
      const Metrics& m = c.configured_run.metrics;
      const std::vector<double> values =
          ClosedLoopProblem::RunMetricValues(m, c.configured_run.samples, c.configured_run.stop_time);
      Evaluation e;
      e.completed = c.configured_run.status == RunStatus::kOk;
      e.metrics = values;
      problem.AddDelayMargin(c.configured, &e);
      c.configured_feasible = SatisfiesConstraints(e, base.constraints, res.metric_names);
    }
    if (batch) {
      const auto& robust_problem = static_cast<const RobustClosedLoopProblem&>(problem);
      c.configured_sampled = Sampled(robust_problem, c.configured, base.constraints, res.metric_names);
      if (compares && c.search.status != SearchStatus::kInterrupted) {
        std::function<void(const SearchProgress&)> nominal_progress;
        if (opt.on_progress) nominal_progress = [&](const SearchProgress& p) { opt.on_progress(name, p); };
        // What is left of the budget, less the sampling of the nominal
        // front: about as many robust evaluations as the robust front has
        // points, at the cost per evaluation the robust search measured.
        const double search_seconds = clock() - budget_start;
        const double per_evaluation = search_seconds / static_cast<double>(std::max(1L, c.search.simulations));
        const double reserve = per_evaluation * static_cast<double>(c.front.size());
        FrontSearchOptions comparison = so;
        comparison.max_seconds = budget_left() - reserve;
        const std::string budget_text = "budget.seconds (" + FormatSeconds(base.max_seconds) + " s)";
        if (!(comparison.max_seconds > 0)) {
          res.warnings.push_back(name + ": no nominal comparison: the robust search used the time of " + budget_text +
                                 " (raise it to compare with the nominal front)");
          if (res.status == SearchStatus::kCompleted) res.status = SearchStatus::kTimeLimit;
        } else {
          bool sampling_cut = false;
          c.robust = CompareWithNominal(*nominal_problems[i], robust_problem, comparison, c, res.metric_names,
                                        nominal_progress, clock, budget_start + base.max_seconds, reserve,
                                        &sampling_cut);
          if (c.robust->nominal_search.status == SearchStatus::kInterrupted) {
            // As when the main search is interrupted: no comparison in the set.
            c.robust.reset();
            res.status = SearchStatus::kInterrupted;
          } else if (sampling_cut) {
            c.robust.reset();
            res.warnings.push_back(name + ": no nominal comparison: " + budget_text +
                                   " ran out while the nominal front was run on the plant samples");
            if (res.status == SearchStatus::kCompleted) res.status = SearchStatus::kTimeLimit;
          } else {
            if (c.robust->nominal_search.status == SearchStatus::kTimeLimit) {
              res.warnings.push_back(name + ": the nominal comparison search was stopped by " + budget_text + " after " +
                                     std::to_string(c.robust->nominal_search.queries) + " of " +
                                     std::to_string(base.max_evaluations) + " evaluations");
              if (res.status == SearchStatus::kCompleted) res.status = SearchStatus::kTimeLimit;
            }
            if (c.robust->samples_cannot_matter)
              res.warnings.push_back(SamplesCannotMatterWarning(name, *c.robust, robust_problem.batch().size(), so));
          }
        }
      }
    }
    c.wall_ms = NowMs() - c0;
    if (c.search.status == SearchStatus::kInterrupted) res.status = SearchStatus::kInterrupted;
    else if (c.search.status == SearchStatus::kTimeLimit && res.status == SearchStatus::kCompleted)
      res.status = SearchStatus::kTimeLimit;
    res.controllers.push_back(std::move(c));
  }

  // A Ctrl-C after the last search (during a configured run or a nominal
  // comparison) leaves cancelled runs in the result: an interrupted study.
  if (CancellationRequested()) res.status = SearchStatus::kInterrupted;

  // Comparison on the common reference point.
  std::vector<std::vector<ObjectivePoint>> fronts;
  for (const ControllerTuning& c : res.controllers) fronts.push_back(FrontPoints(c.search));
  const std::vector<double> common = CommonHypervolumes(fronts, &res.common);
  res.dominated_share.assign(fronts.size(), std::vector<double>(fronts.size(), 0.0));
  for (std::size_t i = 0; i < fronts.size(); ++i) {
    res.controllers[i].common_hypervolume = common[i];
    for (std::size_t j = 0; j < fronts.size(); ++j)
      if (i != j) res.dominated_share[i][j] = DominatedShare(fronts[i], fronts[j]);
  }
  res.wall_ms = NowMs() - t0;
  return res;
}

}  // namespace cleggtune::tuning
