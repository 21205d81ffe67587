// `cleggtune reproduce` (issue 5): everything that is computed to say which
// of the paper's claims hold, and under which conditions.
//
//  - Table 1 side by side: SMC and SMC+Clegg with the study's gains on each
//    plant.platform variant, next to the paper's numbers (SPEC §4), one
//    holds / does-not-hold per claim ("SMC+Clegg lowers this metric") and
//    variant, with the evidence when a loop does not settle;
//  - local stability of the sampled loop (analysis/stability.h) per gain
//    set, and a stability map over (lambda1, kD);
//  - the paper's future work measured: K_Cl sweep, sample-time sweep,
//    measurement-noise levels, input saturation (analysis/sweeps.h),
//    Monte-Carlo over plant mismatch, B within a band
//    (analysis/monte_carlo.h).
//
// RunReproduction orchestrates those studies (every run of every study on
// one TaskList) and returns a typed Reproduction: one PlatformReproduction
// per plant.platform variant. Library code: no printing, no files
// (report/report.h writes them).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/analysis/delay_margin.h"
#include "cleggtune/analysis/monte_carlo.h"
#include "cleggtune/analysis/run_record.h"
#include "cleggtune/analysis/stability.h"
#include "cleggtune/analysis/sweeps.h"
#include "cleggtune/exec/task_list.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/settling.h"

namespace cleggtune {

class TaskExecutor;

struct ReproduceOptions {
  std::vector<PlatformMode> platforms{PlatformMode::kDynamic, PlatformMode::kKinematic,
                                      PlatformMode::kCompensated};
  // Replaces simulation.integrator for every run of the reproduction (the
  // linearisation has its own, StabilityOptions::integrator); nullopt keeps
  // the study's. Dormand-Prince (erk) at rtol 1e-10 is ~3x faster than
  // CVODE Adams at 1e-8 on this loop and closer to the converged answer.
  std::optional<IntegratorOptions> integrator =
      IntegratorOptions{IntegratorMethod::kErk, 1e-10, 1e-12, 100000};
  // Table 1 again with the study's own integrator, to show how much the
  // numbers depend on it (skipped when both integrators are the same).
  bool integrator_check = true;
  int threads = 0;  // 0: all cores
  // The pair compared, by controller name: [an smc, an smc_clegg]; empty:
  // the first controller of each type in the study.
  std::vector<std::string> controllers;

  // Evidence of settling: a run "tracks" when max ||e|| over its last
  // `tail_window` seconds stays below `tracking_bound`.
  double tail_window = SettleCriterion{}.tail_window;        // s
  double tracking_bound = SettleCriterion{}.tracking_bound;  // m

  StabilityOptions stability;
  GridAxis map_lambda1{1.0, 100.0, 25, true};
  GridAxis map_k_d{0.1, 100.0, 25, true};
  std::optional<double> map_delta;  // nullopt: the SMC controller's delta

  std::vector<double> k_cl{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  std::vector<double> sample_times{0.002, 0.005, 0.01, 0.02, 0.04};   // s
  std::vector<double> noise_levels{0.0, 1e-4, 3e-4, 1e-3, 3e-3};      // m (std of h_ee noise)
  // Saturation: limits = level * saturation_base (|U_i| <= limit_i); a level
  // of 0 means no saturation.
  std::vector<double> saturation_levels{0.0, 2.0, 1.0, 0.5, 0.25};
  std::array<double, kInputSize> saturation_base{1.0, 1.0, 1.0, 1.0, 1.0};  // m/s, rad/s x4
  MonteCarloOptions monte_carlo;

  bool IsValid(std::string* error) const;
};

// One controller's Table 1 run on one variant.
struct Table1Row {
  RunRecord run;
  RunEvidence evidence;
  RunResult result;  // the same run with its log (for the figures)
};

// The two controllers compared, side by side.
template <typename T>
struct ControllerPair {
  T smc;
  T smc_clegg;
};

struct PaperTable1Row {
  std::string metric;  // IAE | ISE | TVu | TVu_D
  double smc, smc_clegg, delta_percent;
};
// The paper's Table 1.
const std::vector<PaperTable1Row>& PaperTable1();

// The metrics of the claims, in the order of PaperTable1().
inline constexpr std::array<const char*, 4> kClaimMetrics = {"IAE", "ISE", "TVu", "TVu_D"};

// "SMC+Clegg lowers <metric>" on one platform variant.
struct Claim {
  std::string platform;
  std::string metric;
  double smc = 0.0;
  double smc_clegg = 0.0;
  double delta_percent = 0.0;        // 100 (smc - smc_clegg) / smc: > 0 is a reduction
  double paper_delta_percent = 0.0;
  bool holds = false;                // both runs ok and smc_clegg < smc
  bool both_track = false;           // both runs settle (RunEvidence::tracks)
  std::string note;                  // why a holding claim means little, etc.
};
// One per kClaimMetrics entry.
using Claims = std::array<Claim, kClaimMetrics.size()>;

struct StabilityRow {
  std::string platform;
  std::string controller;  // gain set (the study's controller name)
  StabilityResult result;
};

// The local stability of the study's gain sets on one variant: SMC between
// resets, SMC+Clegg between resets and SMC+Clegg reset at every sample.
struct GainSetStability {
  StabilityRow smc_flow, smc_clegg_flow, smc_clegg_reset;
};

struct StabilityMapRow {
  std::string platform;
  StabilityMap map;
  double paper_lambda1 = 0.0, paper_k_d = 0.0;  // the point marked
};

// How much of Table 1 is the integrator: the same run with the study's own.
struct IntegratorCheckRow {
  std::string platform, controller;
  Metrics metrics;        // with the study's integrator
  RunStatus status = RunStatus::kOk;
  double max_rel_diff = 0.0;  // over IAE, ISE, TVu, TVu_D, max_error
};

struct IntegratorCheck {
  bool ran = false;
  IntegratorOptions used, study;
  int claims_changed = 0;  // claims whose verdict differs under the study's integrator
};

// The invariance of the non-dynamic variants to B (evidence for running the
// Monte-Carlo on `dynamic` only): Table 1 again with every B_i at (1 + band).
struct BInvariance {
  std::string platform;
  double max_rel_diff = 0.0;
};

// Everything computed on one plant.platform variant.
struct PlatformReproduction {
  PlatformMode platform = PlatformMode::kDynamic;
  ControllerPair<Table1Row> table1;
  Claims claims;
  // The Table 1 runs with the study's own integrator (when IntegratorCheck::ran).
  std::optional<ControllerPair<IntegratorCheckRow>> integrator_check;
  GainSetStability stability;
  // Flow: the SMC law (SMC+Clegg between resets has the same map); reset:
  // reset every sample at the SMC+Clegg controller's K_Cl.
  StabilityMapRow map_flow, map_reset;
  Sweep k_cl;  // SMC+Clegg only (K_Cl = 0 is SMC)
  ControllerPair<Sweep> sample_time, noise, saturation;
  // The pair's delay margins on this platform reading (analysis/delay_margin.h,
  // default options: tracks = ok and max_error <= 0.2 m).
  ControllerPair<DelayMargin> delay_margin;
};

struct Reproduction {
  StudyConfig study;          // as loaded
  ReproduceOptions options;
  ControllerConfig smc, smc_clegg;  // the pair compared
  std::string pair_reason;          // why that pair: "reproduce.controllers" or "the first ... of each type"
  IntegratorOptions integrator;     // what the runs used

  // In options.platforms order; never empty (ReproduceOptions::IsValid).
  std::vector<PlatformReproduction> platforms;
  std::vector<MonteCarloResult> monte_carlo;    // in options.monte_carlo.platforms order
  std::vector<BInvariance> b_invariance;        // the variants of `platforms` without a Monte-Carlo
  IntegratorCheck integrator_check;
  double wall_ms = 0.0;
  int threads = 1;  // per rank
  int ranks = 1;    // processes of a distributed run (docs/distributed.md)
  long runs = 0;  // closed-loop runs made
};

// Progress of a long reproduction in two units that are never added up:
// closed-loop runs (Table 1, the sweeps, the Monte-Carlo, ...) and
// linearisations of the one-step map (the stability studies, a few ms
// each against tens of ms per run). Jobs start in list order, so the counts
// are those of the first finished jobs in that order (off by at most the
// jobs running at once); the totals are exact, and the last report has
// done == total for both.
struct ReproduceProgressReport {
  std::string phase;  // the study running now: "table 1", "stability map", ...
  std::size_t runs_done = 0, runs_total = 0;
  std::size_t linearisations_done = 0, linearisations_total = 0;
};
using ReproduceProgress = std::function<void(const ReproduceProgressReport&)>;
// Whether the jobs of a TaskList phase are linearisations (else runs).
bool IsLinearisationPhase(const std::string& phase);

// Picks the first smc and the first smc_clegg controller of the study;
// throws std::invalid_argument naming what is missing.
void SelectControllerPair(const StudyConfig& study, ControllerConfig* smc, ControllerConfig* smc_clegg);
// The pair named by `names` ([smc, smc_clegg]; empty: as above). Throws
// std::invalid_argument when a name is not a controller of the study (with a
// "did you mean"), when the types are not smc and smc_clegg, or when `names`
// does not hold two names. `reason` (may be null) says how the pair was chosen.
void SelectControllerPair(const StudyConfig& study, const std::vector<std::string>& names, ControllerConfig* smc,
                          ControllerConfig* smc_clegg, std::string* reason);
// Why a ReproduceOptions::controllers list is not usable for `study` ("" when it is).
std::string ControllerPairError(const StudyConfig& study, const std::vector<std::string>& names);

// Runs everything. Throws std::invalid_argument for invalid options or a
// study without an smc + smc_clegg pair; numerical outcomes (diverged runs)
// are reported, never thrown.
// The runs go to `executor` (null: ProcessExecutor(), the MPI ranks of a
// distributed run; every rank then calls this and ends with the same
// Reproduction).
Reproduction RunReproduction(const StudyConfig& study, const ReproduceOptions& options,
                             const ReproduceProgress& progress = {}, TaskExecutor* executor = nullptr);

// Pieces, for tests and other callers (ComputeEvidence: sim/settling.h).
// One Table 1 run: `controller` on `scenario` with its log, and its evidence.
Table1Row RunTable1Row(const Scenario& scenario, const ControllerConfig& controller, double tail_window,
                       double tracking_bound);
// The claims of one variant from its two Table 1 runs; `tail_window` (s)
// is quoted in the note of a claim between loops that do not settle.
Claims CompareClaims(const ControllerPair<Table1Row>& table1, double tail_window);

}  // namespace cleggtune
