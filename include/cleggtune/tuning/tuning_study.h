// The tuning workflow: a TuningStudy (recipe.h) -> RunTuning (the front
// search of each controller named in `tune`, and the comparison of the
// fronts: pure computation) -> TuningStudyResult -> the files
// (report/tuning_report.h). RunTuningStudy composes the three with the
// results directory results/<study>/:
//
//   evaluations.csv        every evaluation ever made (appended as they come,
//                          rewritten in canonical order at the end)
//   front_<controller>.csv the feasible non-dominated points, by objective 1
//   summary.json           SPEC §7's object plus normalisation, anchors, knee,
//                          budget use, NLopt statistics, seed, threads, versions
//   report.md              front tables, knee gains as YAML, comparison
//   knee.yaml              a study `cleggtune simulate` runs: the knee gains
//   pareto.svg, pareto.png both fronts, the configured gains and the knees
//   study.yaml, recipe.yaml  the resolved inputs (study.yaml guards --resume)
//   robust studies also: plant_samples.csv (the samples of B), front_<controller>_nominal.csv
//                        (the nominal front with its metrics under the samples), evaluations_nominal.csv,
//                        robust.svg, robust.png (robust and nominal fronts under the samples)
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/thinned_response.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/pareto.h"
#include "cleggtune/tuning/recipe.h"

namespace cleggtune::tuning {

struct TuneOptions {
  std::string out_dir;   // "" -> results/<study name>
  bool resume = false;   // replay out_dir/evaluations.csv instead of recomputing
  // Without resume, a directory that holds evaluations is refused (exit 2)
  // unless overwrite: then the earlier run's files are discarded first.
  bool overwrite = false;
  int threads = -1;      // >= 0 overrides the recipe's `threads`
  long max_evaluations = -1;  // > 0 overrides the recipe's budget.evaluations
  double max_seconds = -1;    // > 0 overrides the recipe's budget.seconds
  // The clock of the time budget (seconds, any origin); null: the steady
  // clock. budget.seconds bounds each controller's whole work: its search,
  // and in a robust study the nominal comparison search and the sampling of
  // that front too (a test drives it with a fake clock).
  std::function<double()> clock;
  // Stop as interrupted after this many new evaluations in this session
  // (all controllers together; -1: no limit), or when *stop becomes true.
  long stop_after = -1;
  const std::atomic<bool>* stop = nullptr;
  bool draw_figure = true;  // pareto.svg/png (needs gnuplot; skipped with a note otherwise)
  // Where the searches' rounds run (exec/task_executor.h); null:
  // ProcessExecutor(). In a distributed study every rank calls
  // RunTuningStudy; only the root touches the results directory.
  TaskExecutor* executor = nullptr;
  std::function<void(const std::string& controller, const SearchProgress& progress)> on_progress;
  // Notes for the user (e.g. what --overwrite discards), when they happen.
  std::function<void(const std::string& note)> on_note;
};

// A front or anchor point in the study's terms.
struct TunedPoint {
  std::size_t archive_index = 0;
  ControllerConfig controller;      // the configured controller with these gains
  std::vector<double> gains;        // lambda1, kD, delta, K_Cl
  std::vector<double> metrics;      // ClosedLoopProblem::MetricNames() order
  ObjectivePoint objectives{0.0, 0.0};
  std::vector<std::string> on_bound;  // "lambda1=min", ...
  bool feasible = false;
  // TuningStudyResult::peak_names' values (front points of a study with
  // limits only): max_k |U_k[i]| of a nominal run of the point, U after the
  // limits, and the wheel speeds' max_k |omega_R,L| with limits.wheel_speed.
  std::vector<double> peaks;
  // The time response of that nominal run, thinned (sim/thinned_response.h),
  // for report.html: set for at most kResponsePoints points of each front,
  // spread evenly over its ranks, and its knee.
  std::optional<ThinnedResponse> response;
  static constexpr int kResponsePoints = 30;
  static constexpr int kResponseIntervals = 150;
};

// The peak columns of a study's fronts: empty unless the scenario declares
// limits (the per-input clip or the native-unit map form); else peak_u (m/s),
// peak_omega, peak_dth1..3 (rad/s) and, with limits.wheel_speed,
// peak_wheel_R, peak_wheel_L (rad/s).
std::vector<std::string> PeakNames(const Scenario& scenario);
// Those peaks of a run's log (U after the limits), in PeakNames() order.
std::vector<double> InputPeaks(const Scenario& scenario, const RunLog& log);

// A point's evaluation under the plant samples of a robust study.
struct SampledPoint {
  Evaluation evaluation;  // metrics: the statistic over the samples
  bool feasible = false;  // completed and every constraint satisfied
  // Per objective, the spread over the robust samples relative to the
  // point's nominal value, (max_m f - min_m f) / |f_nominal|; +inf when a
  // sample did not complete (the samples decide the run's fate). Set for the
  // nominal front's points (RobustComparison), NaN elsewhere.
  std::array<double, 2> spread{std::nan(""), std::nan("")};
};

// What a robust study adds per controller: the nominal front (searched on
// the scenario's B with the same recipe) evaluated under the same plant
// samples as the robust front, so report.md shows how much it degrades.
struct RobustComparison {
  FrontSearchResult nominal_search;
  std::vector<TunedPoint> nominal_front;      // metrics on the scenario's B
  std::vector<SampledPoint> nominal_sampled;  // the same points under the samples
  std::optional<std::size_t> nominal_knee;    // index into nominal_front
  // Hypervolumes, on the normalisation of the union of the robust front and
  // the feasible part of the sampled nominal front (reference (1.1, 1.1)).
  double robust_hypervolume = 0.0;
  double nominal_sampled_hypervolume = 0.0;
  long nominal_sampled_infeasible = 0;  // nominal front points infeasible under the samples
  // Share of the feasible sampled nominal front dominated by the robust
  // front, and the converse (both in the statistic's units).
  double nominal_dominated_by_robust = 0.0;
  double robust_dominated_by_nominal = 0.0;
  // Whether the robust samples can matter: per objective the largest
  // SampledPoint::spread over the nominal front, against the search's
  // noise, a relative kSpreadThreshold of 1 %: the simulation is
  // deterministic (a metric reproduces to the integrator's tolerance, 1e-6
  // relative or better), so what scatters a front is the search itself (the
  // same study with another Sobol seed moves fronts by 0.1-0.6 %,
  // docs/reset_family.md), and compare counts 1 % as a tie. All spreads at
  // or below it: the robust front is the nominal front at the samples'
  // cost, and RunTuning adds a warning.
  static constexpr double kSpreadThreshold = 1e-2;
  std::array<double, 2> largest_spread{0.0, 0.0};
  bool samples_cannot_matter = false;
};

struct ControllerTuning {
  // (gains below are TuningStudyResult::parameter_names; a gain the
  // controller's type does not have is NaN, K_Cl is 0 without a reset)
  ControllerConfig configured;   // as in the study (e.g. the paper's gains)
  SearchSpace space;
  FrontSearchResult search;
  std::vector<TunedPoint> front;  // in front order
  std::optional<TunedPoint> knee;
  std::array<std::optional<TunedPoint>, 2> anchors;  // min objective 1, min objective 2
  HypervolumeReport hypervolume;  // normalised by this front's own extremes
  double common_hypervolume = 0.0;  // on TuningStudyResult::common
  RunResult configured_run;       // the configured gains, run as given
  bool configured_feasible = false;
  // Robust studies: the configured gains under the plant samples, and the
  // nominal front (unless robust.nominal_front is false).
  std::optional<SampledPoint> configured_sampled;
  std::optional<RobustComparison> robust;
  double wall_ms = 0.0;
};

struct TuningStudyResult {
  TuningStudy study;
  std::string out_dir;
  std::vector<std::string> parameter_names;  // the gains of every point, evaluations.csv's columns
  std::vector<std::string> metric_names;
  // The fronts' peak columns (PeakNames: empty without limits), computed
  // from one nominal run per front point after the search (never stored in
  // evaluations.csv, so --resume and the MPI codec do not see them).
  std::vector<std::string> peak_names;
  std::vector<ControllerTuning> controllers;
  // Robust studies (recipe.robust): the plant samples every candidate was
  // evaluated on (plant_samples.csv).
  std::optional<PlantSamples> plant_samples;
  // robust.noise_seeds: the noise seeds each plant sample ran under (the
  // batch's member m = j S + s: plant sample s, noise_seeds[j]); empty: the
  // scenario's noise.seed only.
  std::vector<std::uint64_t> noise_seeds;
  // What the study could not do as asked, for the user (`tune` prints each
  // as "warning: ..."; summary.json's "warnings"): e.g. robust samples whose
  // spread moves no objective of the nominal front beyond the search's noise.
  std::vector<std::string> warnings;
  // Normalisation of the union of all fronts and the common reference point
  // (1.1, 1.1) in its units; `hypervolume` unused (see common_hypervolume).
  HypervolumeReport common;
  // dominated_share[i][j]: share of controller i's front dominated by j's.
  std::vector<std::vector<double>> dominated_share;
  SearchStatus status = SearchStatus::kCompleted;  // the worst of the controllers'
  long preloaded = 0;    // evaluations read back from evaluations.csv (--resume)
  // Rows of evaluations.csv that failed the resume checks (wrong sample
  // count, non-finite or negative metrics): evaluated again, never replayed.
  long resume_rejected = 0;
  std::string figure;    // "pareto.svg, pareto.png" or why it was skipped
  int threads = 1;       // per rank
  int ranks = 1;         // processes of a distributed study (docs/distributed.md)
  long evaluations_budget = 0;  // per controller, as used (recipe or override)
  double seconds_budget = 0.0;
  double wall_ms = 0.0;
};

// What RunTuning starts from and reports to: the evaluations known before
// (per controller, e.g. replayed from evaluations.csv) and a callback for
// each evaluation computed (called serialised, from worker threads).
struct TuningSession {
  std::map<std::string, std::unique_ptr<EvaluationCache>> caches;  // by controller name
  long preloaded = 0;
  long resume_rejected = 0;
  std::function<void(const std::string& controller, const ArchiveEntry& entry)> on_new_evaluation;
};

// The searches and the comparison of the fronts; no files, no printing.
// Throws std::invalid_argument / ConfigError for invalid options.
TuningStudyResult RunTuning(const TuningStudy& study, const TuneOptions& options, const TuningSession& session);

// The tuned controllers of the study, in `tune` order; throws
// std::invalid_argument for a name the study lacks or an empty list.
std::vector<ControllerConfig> TunedControllers(const TuningStudy& study);

// Whether an evaluation satisfies the recipe's constraints (and completed).
bool SatisfiesConstraints(const Evaluation& e, const std::vector<MetricConstraint>& constraints,
                          const std::vector<std::string>& metric_names);

// The gains every evaluation of a study records (evaluations.csv's and the
// fronts' columns): those of the registry's default search spaces that a
// tuned controller's type has, in the registry's order, and K_Cl; then the
// opt-in gains (reset_dwell, ...) that `recipe` searches for some of them.
std::vector<std::string> StudyParameterNames(const std::vector<ControllerConfig>& controllers,
                                             const TuningRecipe* recipe = nullptr);

// The hypervolumes of `fronts` on their common reference point: the
// normalisation of the union of the fronts, reference (1 + margin, 1 + margin).
std::vector<double> CommonHypervolumes(const std::vector<std::vector<ObjectivePoint>>& fronts,
                                       HypervolumeReport* common = nullptr);


}  // namespace cleggtune::tuning
