// `tune` with its results directory: the lock, the --resume / --overwrite
// rules, the evaluations appended as they are computed, and the final set of
// files (report/tuning_report.h) committed together around RunTuning
// (tuning/tuning_study.h), which computes and writes nothing.
#include "cleggtune/app/tune_workflow.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cleggtune/common/clock.h"
#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/byte_codec.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/report/tuning_report.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/robust.h"
#include "tuning/archive_codec.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning {
namespace fs = std::filesystem;

namespace {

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
  if (ReadText(samples_path) != PlantSamplesCsv(samples->B, samples->input_delay))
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
  if (samples) WriteFileAtomic(dir + "/plant_samples.csv", PlantSamplesCsv(samples->B, samples->input_delay));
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

TuningStudyResult RunTuningStudy(const TuningStudy& t, const TuneOptions& opt) {
  const double t0 = NowMs();
  const std::string out_dir = opt.out_dir.empty() ? "results/" + t.study.scenario.name : opt.out_dir;
  const std::vector<ControllerConfig> tuned = TunedControllers(t);
  const std::vector<std::string> parameter_names = StudyParameterNames(tuned, &t.recipe);
  // delay_margin is a column only of a study that constrains it.
  const std::vector<std::string> metric_names =
      ClosedLoopProblem::RunMetricNames(ConstrainsDelayMargin(t.recipe.constraints));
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
