// The tuning workflow: a validated TuningStudy -> RunTuning (the searches,
// pure computation: no files, no printing) -> TuningStudyResult -> the
// files (report/tuning_report.h). RunTuningStudy composes them with the
// results directory: its lock, --resume / --overwrite, and the evaluations
// appended as they are computed.
#include "cleggtune/tuning/tuning_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/byte_codec.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/common/task_executor.h"
#include "cleggtune/report/tuning_report.h"
#include "cleggtune/common/thread_pool.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/robust.h"
#include "tuning/archive_codec.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning {
namespace fs = std::filesystem;

namespace {

double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// Files of an earlier session in the results directory (regular files only:
// CheckTargets refused anything else before they are read).
std::string ReadText(const std::string& path) { return InputFile::Open(path, "results file").ReadAll(); }

// Whether the study.yaml an earlier session wrote describes the same study:
// the same text, or (written by another version's writer) the same study
// once read back and written again.
bool SameStudy(const std::string& study_path, const std::string& study_yaml) {
  if (ReadText(study_path) == study_yaml) return true;
  try {
    return ToYaml(LoadStudyConfig(study_path)) == study_yaml;
  } catch (const ConfigError&) {
    return false;  // not a study this version reads: not the same one
  }
}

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

// A controller under the plant samples (no early stop: the whole record).
SampledPoint Sampled(const RobustClosedLoopProblem& problem, const ControllerConfig& controller,
                     const std::vector<MetricConstraint>& constraints, const std::vector<std::string>& metric_names) {
  SampledPoint p;
  p.evaluation = problem.EvaluateController(controller);
  p.feasible = SatisfiesConstraints(p.evaluation, constraints, metric_names);
  return p;
}

// The nominal front of a robust study's controller (the same recipe on the
// scenario's B, its own cache: not in evaluations.csv's archive) and its
// points under the plant samples.
//
// Ctrl-C in either step ends it with nominal_search.status kInterrupted
// (the caller then drops the comparison and commits the interrupted set, as
// for an interruption of the main search; --resume computes it again).
RobustComparison CompareWithNominal(const ClosedLoopProblem& nominal, const RobustClosedLoopProblem& robust,
                                    const FrontSearchOptions& options, const ControllerTuning& c,
                                    const std::vector<std::string>& metric_names,
                                    const std::function<void(const SearchProgress&)>& on_progress) {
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
  // each point's evaluation comes back exactly (common/task_executor.h).
  out.nominal_sampled.resize(out.nominal_front.size());
  std::vector<ExecutorTask> jobs(out.nominal_front.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    SampledPoint& point = out.nominal_sampled[k];
    jobs[k].cost = 1.0;
    jobs[k].run = [&, k](TaskContext&) {
      if (CancellationRequested()) return;  // the comparison is dropped (below)
      out.nominal_sampled[k] = Sampled(robust, out.nominal_front[k].controller, so.constraints, metric_names);
    };
    jobs[k].result = [&point](ByteCodec& c) { CodeAll(c, point.evaluation, point.feasible); };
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
  for (const std::string& f : executor.AllGather(std::string(1, stopped ? '1' : '0'))) stopped = stopped || f == "1";
  if (stopped) {
    out.nominal_search.status = SearchStatus::kInterrupted;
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
  return out;
}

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

// A robust study's evaluations are statistics over its plant samples: a
// --resume needs the same samples, statistic and alpha (and a nominal study
// none), else the evaluations mean something else.
void CheckSameRobustness(const std::string& dir, const TuningStudy& t, const std::optional<PlantSamples>& samples) {
  const std::string recipe_path = dir + "/recipe.yaml";
  const std::string samples_path = dir + "/plant_samples.csv";
  std::optional<RobustOptions> previous;
  if (fs::exists(recipe_path)) {
    try {
      previous = ParseTuningRecipe(ReadText(recipe_path), recipe_path).robust;
    } catch (const ConfigError&) {
      previous.reset();  // an older writer's recipe: decided by plant_samples.csv below
    }
  }
  const bool had_samples = fs::exists(samples_path);
  const std::string again = "; --resume needs the same ones (run with --overwrite to start over)";
  if (!samples) {
    if (had_samples || previous)
      throw ConfigError(samples_path, 0, "",
                        "the evaluations of this directory are robust (statistics over plant samples) and the "
                        "study's recipe has no robust block" + again);
    return;
  }
  if (!had_samples)
    throw ConfigError(dir + "/evaluations.csv", 0, "",
                      "the evaluations of this directory are on the nominal plant and the study's recipe is robust" +
                          again);
  if (ReadText(samples_path) != PlantSamplesCsv(samples->B))
    throw ConfigError(samples_path, 0, "",
                      "the recipe's robust samples, seed or plant_uncertainty give other plant samples than those of "
                      "the evaluations" + again);
  if (previous && (previous->statistic != t.recipe.robust->statistic ||
                   (t.recipe.robust->statistic == RobustStatistic::kCvar && previous->alpha != t.recipe.robust->alpha)))
    throw ConfigError(recipe_path, 0, "",
                      "the evaluations are robust." + std::string(ToString(previous->statistic)) +
                          " statistics, the recipe asks for robust." + ToString(t.recipe.robust->statistic) + again);
}

// What an earlier session left in the results directory, checked (issue 8):
// refuses to discard evaluations without --overwrite, a resume without the
// study.yaml they belong to or with another study; rows that fail the
// plausibility checks are not replayed.
struct Resume {
  std::vector<internal::EvaluationRow> previous;  // replayable rows of evaluations.csv
  long preloaded = 0;  // distinct (controller, gains) among them
  long rejected = 0;   // rows that failed the checks
};

}  // namespace

// What the root read for --resume travels to the other ranks of a
// distributed study (they read no file of the results directory).
namespace internal {
void Code(ByteCodec& c, EvaluationRow& row) {
  CodeAll(c, row.controller, row.subproblem, row.parameters, row.evaluation, row.feasible, row.exceeded_known,
          row.other_exceedance);
}
}  // namespace internal

namespace {

void Code(ByteCodec& c, Resume& r) { CodeAll(c, r.previous, r.preloaded, r.rejected); }

// The searches' starting point: the evaluations read back, by controller.
TuningSession SessionFrom(const std::vector<ControllerConfig>& tuned, const Resume& resume) {
  TuningSession session;
  for (const ControllerConfig& c : tuned) session.caches[c.name] = std::make_unique<EvaluationCache>();
  for (const internal::EvaluationRow& row : resume.previous) {
    if (const auto it = session.caches.find(row.controller); it != session.caches.end())
      it->second->Preload(EvaluationCache::MakeKey(row.parameters), row.evaluation);
  }
  session.preloaded = resume.preloaded;
  session.resume_rejected = resume.rejected;
  return session;
}

Resume PrepareResultsDirectory(OutputDirectory& out, const TuningStudy& t, const TuneOptions& opt,
                               const std::vector<std::string>& parameter_names,
                               const std::vector<std::string>& metric_names,
                               const internal::RecordedBounds& bounds,
                               const std::optional<PlantSamples>& samples) {
  const std::string& dir = out.path();
  const std::string csv_path = dir + "/evaluations.csv";
  const std::string study_path = dir + "/study.yaml";
  const std::string study_yaml = ToYaml(t.study);
  Resume resume;
  const long existing_rows = fs::exists(csv_path) ? internal::CountDataRows(csv_path) : 0;
  if (!opt.resume && existing_rows > 0) {
    // Starting afresh would discard them: only on request.
    if (!opt.overwrite)
      throw ConfigError(csv_path, 0, "",
                        "holds " + std::to_string(existing_rows) +
                            " evaluations of an earlier run; continue it with --resume, or discard them "
                            "with --overwrite");
    if (opt.on_note)
      opt.on_note("discarding " + std::to_string(existing_rows) + " evaluations and the results of the earlier run in " +
                  dir + "/ (--overwrite)");
  }
  if (!opt.resume && opt.overwrite) {
    out.DiscardPrevious();
    std::error_code ec;
    fs::remove(csv_path, ec);  // an evaluations.csv of a session killed before its first commit
  }
  if (opt.resume && fs::exists(csv_path) && !fs::exists(study_path))
    throw ConfigError(csv_path, 0, "",
                      "--resume: there is no study.yaml beside it, so nothing says which scenario and controllers "
                      "these evaluations belong to; run without --resume (with --overwrite) to start over");
  const std::string header = internal::EvaluationsHeader(parameter_names, metric_names, bounds.labels);
  if (opt.resume && fs::exists(csv_path)) {
    // Evaluations stay valid while the scenario and the controllers' fixed
    // settings stay the same; the recipe (bounds, budget, seed) may change.
    if (!SameStudy(study_path, study_yaml))
      throw ConfigError(study_path, 0, "",
                        "the study's scenario or controllers differ from those of the evaluations in " + csv_path +
                            "; --resume needs the same ones (run without --resume to start over)");
    CheckSameRobustness(dir, t, samples);
    const std::string text = ReadText(csv_path);
    if (text.empty()) {
      WriteFileAtomic(csv_path, header);
    } else {
      std::vector<internal::EvaluationRow> rows =
          internal::ReadEvaluationsCsv(csv_path, parameter_names, metric_names, bounds.labels);
      // Trust nothing that cannot be checked: a row whose sample count is
      // not this study's N, or whose metrics are not finite and >= 0, is
      // evaluated again (and never reaches a front).
      const long n = t.study.scenario.simulation.NumSamples();
      // Per controller, the study's gains the writer records as empty cells
      // (GainOf is NaN: the type lacks them).
      std::map<std::string, std::vector<bool>> absent;
      for (const ControllerConfig& c : t.study.controllers) {
        std::vector<bool>& a = absent[c.name];
        for (const std::string& g : parameter_names) a.push_back(std::isnan(ClosedLoopProblem::GainOf(c, g)));
      }
      const bool whole_resets = !t.recipe.robust || t.recipe.robust->statistic == RobustStatistic::kMax;
      for (internal::EvaluationRow& row : rows) {
        const auto it = absent.find(row.controller);
        const std::vector<bool> none;
        if (internal::PlausibleRow(row, metric_names, n, bounds, whole_resets, it == absent.end() ? none : it->second))
          resume.previous.push_back(std::move(row));
        else
          ++resume.rejected;
      }
      // A session killed mid-write leaves a torn last line: end it, so that
      // the rows appended now start on a line of their own.
      if (text.back() != '\n') internal::AppendLog(csv_path).Append("\n");
    }
    std::map<std::string, std::set<EvaluationCache::Key>> distinct;
    for (const internal::EvaluationRow& row : resume.previous)
      distinct[row.controller].insert(EvaluationCache::MakeKey(row.parameters));
    for (const auto& [name, keys] : distinct) resume.preloaded += static_cast<long>(keys.size());
  } else {
    WriteFileAtomic(csv_path, header);
  }
  WriteFileAtomic(study_path, study_yaml);
  WriteFileAtomic(dir + "/recipe.yaml", ToYaml(t.recipe));
  // Before the first evaluation, so that a --resume of a killed session can
  // check what its evaluations were computed on.
  if (samples) WriteFileAtomic(dir + "/plant_samples.csv", PlantSamplesCsv(samples->B));
  return resume;
}

// The `max` bounds evaluations.csv records the exceedances of.
internal::RecordedBounds RecordedBoundsOf(const std::vector<MetricConstraint>& constraints,
                                          const std::vector<std::string>& metric_names) {
  internal::RecordedBounds b;
  b.labels = MaxBoundLabels(constraints);
  for (const MetricConstraint& c : constraints) {
    if (!c.max) continue;
    const auto it = std::find(metric_names.begin(), metric_names.end(), c.metric);
    b.bounds.push_back({static_cast<int>(it - metric_names.begin()), *c.max});
  }
  return b;
}

// evaluations.csv in canonical order: each archive in turn, then any earlier
// evaluation this session did not ask for (nothing is dropped).
std::string CanonicalEvaluationsCsv(const TuningStudyResult& res,
                                    const std::vector<internal::EvaluationRow>& previous) {
  std::string csv =
      internal::EvaluationsHeader(res.parameter_names, res.metric_names, MaxBoundLabels(res.study.recipe.constraints));
  std::map<std::string, std::set<EvaluationCache::Key>> written;
  for (const ControllerTuning& c : res.controllers) {
    auto& keys = written[c.configured.name];
    for (const ArchiveEntry& e : c.search.archive) {
      if (keys.insert(EvaluationCache::MakeKey(e.parameters)).second)
        csv += internal::EvaluationRowCsv(c.configured.name, e);
    }
  }
  for (const internal::EvaluationRow& row : previous) {
    if (written[row.controller].insert(EvaluationCache::MakeKey(row.parameters)).second)
      csv += internal::EvaluationRowCsv(row);
  }
  return csv;
}

}  // namespace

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

std::vector<std::string> StudyParameterNames(const std::vector<ControllerConfig>& controllers) {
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
  return names;
}

TuningStudyResult RunTuning(const TuningStudy& t, const TuneOptions& opt, const TuningSession& session) {
  const double t0 = NowMs();
  TuningStudyResult res;
  res.study = t;
  res.out_dir = opt.out_dir.empty() ? "results/" + t.study.scenario.name : opt.out_dir;
  const ClosedLoop loop(t.study.scenario);
  const std::vector<ControllerConfig> tuned = TunedControllers(t);
  res.parameter_names = StudyParameterNames(tuned);

  // A robust study: the plant samples, drawn once (common random numbers),
  // and the batch that runs every candidate on all of them.
  std::unique_ptr<BatchedClosedLoop> batch;
  if (t.recipe.robust) {
    res.plant_samples = DrawPlantSamples(*t.recipe.robust, t.study.scenario.plant.B);
    batch = std::make_unique<BatchedClosedLoop>(t.study.scenario, res.plant_samples->B);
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
  }
  res.metric_names = problems.front()->MetricNames();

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

  // The searches, one controller after the other (each in parallel).
  long new_left = opt.stop_after;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const ClosedLoopProblem& problem = *problems[i];
    const std::string name = problem.base().name;
    const double c0 = NowMs();
    FrontSearchOptions so = base;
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
    c.search = SearchFront(problem, so, cache, callbacks);
    if (new_left >= 0) new_left = std::max(0L, new_left - c.search.simulations);
    res.threads = c.search.threads;
    for (std::size_t k : c.search.front) c.front.push_back(MakePoint(problem, c.search, k));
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
      c.configured_feasible = SatisfiesConstraints(e, base.constraints, res.metric_names);
    }
    if (batch) {
      const auto& robust_problem = static_cast<const RobustClosedLoopProblem&>(problem);
      c.configured_sampled = Sampled(robust_problem, c.configured, base.constraints, res.metric_names);
      if (t.recipe.robust->nominal_front && c.search.status != SearchStatus::kInterrupted) {
        std::function<void(const SearchProgress&)> nominal_progress;
        if (opt.on_progress) nominal_progress = [&](const SearchProgress& p) { opt.on_progress(name, p); };
        c.robust = CompareWithNominal(*nominal_problems[i], robust_problem, so, c, res.metric_names, nominal_progress);
        if (c.robust->nominal_search.status == SearchStatus::kInterrupted) {
          // As when the main search is interrupted: no comparison in the set.
          c.robust.reset();
          res.status = SearchStatus::kInterrupted;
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

TuningStudyResult RunTuningStudy(const TuningStudy& t, const TuneOptions& opt) {
  const double t0 = NowMs();
  const std::string out_dir = opt.out_dir.empty() ? "results/" + t.study.scenario.name : opt.out_dir;
  const std::vector<ControllerConfig> tuned = TunedControllers(t);
  const std::vector<std::string> parameter_names = StudyParameterNames(tuned);
  const std::vector<std::string> metric_names = ClosedLoopProblem::RunMetricNames();
  TaskExecutor& executor = opt.executor ? *opt.executor : ProcessExecutor();
  if (!executor.is_root()) {
    // Another rank of a distributed study: the same searches from the
    // evaluations the root read, and no file touched (not even the lock).
    std::string bytes;
    executor.Broadcast(&bytes);
    Resume resume;
    Decode(bytes, &resume);
    TuningStudyResult res = RunTuning(t, opt, SessionFrom(tuned, resume));
    res.out_dir = out_dir;
    return res;
  }

  // One writer per directory: a second `tune` on the same --out fails here,
  // and a device or link planted under a name we write is refused now.
  OutputDirectory out = OutputDirectory::Open(out_dir, "tune", {.overwrite = opt.overwrite});
  out.CheckTargets(TuningResultFiles(t));
  const internal::RecordedBounds bounds = RecordedBoundsOf(t.recipe.constraints, metric_names);
  std::optional<PlantSamples> samples;
  if (t.recipe.robust) samples = DrawPlantSamples(*t.recipe.robust, t.study.scenario.plant.B);
  Resume resume = PrepareResultsDirectory(out, t, opt, parameter_names, metric_names, bounds, samples);
  if (executor.ranks() > 1) {
    std::string bytes = Encode(resume);
    executor.Broadcast(&bytes);
  }

  TuningSession session = SessionFrom(tuned, resume);
  // Every evaluation is on disk as soon as it is computed (one flushed line).
  internal::AppendLog log(out.PathOf("evaluations.csv"));
  session.on_new_evaluation = [&log](const std::string& controller, const ArchiveEntry& e) {
    log.Append(internal::EvaluationRowCsv(controller, e));
  };
  TuningStudyResult res = RunTuning(t, opt, session);
  log.Close();
  res.out_dir = out_dir;

  // The final set, committed together; the live evaluations.csv is replaced
  // by its canonical form in the same commit.
  OutputDirectory::Transaction final_set = out.Begin();
  final_set.Keep("study.yaml");
  final_set.Keep("recipe.yaml");
  if (samples) final_set.Keep("plant_samples.csv");
  final_set.Write("evaluations.csv", CanonicalEvaluationsCsv(res, resume.previous));
  WriteTuningResults(res, opt.draw_figure, final_set);
  res.wall_ms = NowMs() - t0;
  final_set.Write("summary.json", TuningJson(res) + "\n");
  // An interrupted study is committed as such (the flag is set then); a
  // Ctrl-C while the results of a completed one were written commits
  // nothing (evaluations.csv keeps every evaluation for --resume).
  if (res.status != SearchStatus::kInterrupted) ThrowIfCancelled();
  final_set.Commit();
  return res;
}

}  // namespace cleggtune::tuning
