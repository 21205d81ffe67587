// `cleggtune reproduce` (issue 5): everything that is computed to say which
// of the paper's claims hold, and under which conditions.
//
//  - Table 1 side by side: SMC and SMC+Clegg with the study's gains on each
//    plant.platform variant, next to the paper's numbers (SPEC §4), one
//    holds / does-not-hold per claim ("SMC+Clegg lowers this metric") and
//    variant, with the evidence when a loop does not settle;
//  - local stability of the sampled loop (report/stability.h) per gain set,
//    and a stability map over (lambda1, kD);
//  - the paper's future work measured: K_Cl sweep, sample-time sweep,
//    measurement-noise levels, input saturation, Monte-Carlo over plant
//    mismatch (B within a band).
//
// Library code: no printing, no files (report/report.h writes them).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/config/study_config.h"
#include "cleggtune/analysis/stability.h"
#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

struct MonteCarloOptions {
  int runs = 100;           // draws of B per platform variant
  double band = 0.2;        // each B_i drawn uniformly in B_i (1 +- band)
  std::uint64_t seed = 1;   // draw n uses its own generator seeded from (seed, n)
  // B enters only the `dynamic` variant: `kinematic` ignores the platform
  // dynamics and `compensated` cancels them with the plant's own B (SPEC §1).
  std::vector<PlatformMode> platforms{PlatformMode::kDynamic};
  bool IsValid(std::string* error) const;
};

struct ReproduceOptions {
  std::vector<PlatformMode> platforms{PlatformMode::kDynamic, PlatformMode::kKinematic,
                                      PlatformMode::kCompensated};
  // Replaces simulation.integrator for every run of the reproduction (the
  // linearisation has its own, StabilityOptions::integrator); nullopt keeps
  // the study's. ARKODE Dormand-Prince at rtol 1e-10 is ~3x faster than
  // CVODE Adams at 1e-8 on this loop and closer to the converged answer.
  std::optional<IntegratorOptions> integrator =
      IntegratorOptions{IntegratorMethod::kErk, 1e-10, 1e-12, 100000};
  // Table 1 again with the study's own integrator, to show how much the
  // numbers depend on it (skipped when both integrators are the same).
  bool integrator_check = true;
  int threads = 0;  // 0: all cores

  // Evidence of settling: a run "tracks" when max ||e|| over its last
  // `tail_window` seconds stays below `tracking_bound`.
  double tail_window = 10.0;     // s
  double tracking_bound = 0.05;  // m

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

// One closed-loop run of a study, as reported.
struct RunRecord {
  std::string platform;    // dynamic | kinematic | compensated
  std::string controller;  // the controller's name
  RunStatus status = RunStatus::kOk;
  std::string message;
  double stop_time = 0.0;
  Metrics metrics;
  long damped_samples = 0;
  double wall_ms = 0.0;
};

// What a run shows beyond its metrics (from its log).
struct RunEvidence {
  double tail_start = 0.0;      // s
  double tail_max_error = 0.0;  // m, max ||e|| over [tail_start, end)
  double tail_rms_error = 0.0;  // m
  double dominant_hz = 0.0;     // strongest frequency of e over the tail (0: none)
  double dominant_amplitude = 0.0;  // m, its amplitude on the strongest axis
  bool tracks = false;          // status ok and tail_max_error < tracking_bound
};

struct Table1Row {
  RunRecord run;
  RunEvidence evidence;
};

struct PaperTable1Row {
  std::string metric;  // IAE | ISE | TVu | TVu_D
  double smc, smc_clegg, delta_percent;
};
// SPEC §4's copy of the paper's Table 1.
const std::vector<PaperTable1Row>& PaperTable1();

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

struct StabilityRow {
  std::string platform;
  std::string controller;  // gain set (the study's controller name)
  StabilityResult result;
};

struct StabilityMapRow {
  std::string platform;
  StabilityMap map;
  double paper_lambda1 = 0.0, paper_k_d = 0.0;  // the point marked
};

struct SweepPoint {
  double value = 0.0;  // the swept parameter
  RunRecord run;
};

struct Sweep {
  std::string name;       // k_cl | sample_time | noise | saturation
  std::string parameter;  // "K_Cl", "Ts (s)", ...
  std::vector<SweepPoint> points;  // in (platform, controller, value) order
};

struct MonteCarloDraw {
  int index = 0;
  std::array<double, 6> B{};
  RunRecord smc, smc_clegg;
};

struct Distribution {
  double mean = 0, std = 0, min = 0, p05 = 0, median = 0, p95 = 0, max = 0;
  int count = 0;  // ok runs
};

struct MonteCarloResult {
  std::string platform;
  std::vector<MonteCarloDraw> draws;
  Distribution smc_IAE, clegg_IAE, smc_TVu, clegg_TVu;
  int diverged_smc = 0, diverged_clegg = 0;
  // Shares over the draws where both runs are ok.
  double share_clegg_better_IAE = 0.0;
  double share_clegg_better_TVu = 0.0;
  double share_clegg_better_both = 0.0;
};

// How much of Table 1 is the integrator: the same runs with the study's own.
struct IntegratorCheckRow {
  std::string platform, controller;
  Metrics metrics;        // with the study's integrator
  RunStatus status = RunStatus::kOk;
  double max_rel_diff = 0.0;  // over IAE, ISE, TVu, TVu_D, max_error
};

struct IntegratorCheck {
  bool ran = false;
  IntegratorOptions used, study;
  std::vector<IntegratorCheckRow> rows;
  int claims_changed = 0;  // claims whose verdict differs under the study's integrator
};

// The invariance of the non-dynamic variants to B (evidence for running the
// Monte-Carlo on `dynamic` only): Table 1 again with every B_i at (1 + band).
struct BInvariance {
  std::string platform;
  double max_rel_diff = 0.0;
};

struct Reproduction {
  StudyConfig study;          // as loaded
  ReproduceOptions options;
  ControllerConfig smc, smc_clegg;  // the pair compared (first of each type in the study)
  IntegratorOptions integrator;     // what the runs used

  std::vector<Table1Row> table1;    // (platform, controller) in options order, SMC first
  std::vector<RunResult> logs;      // the same runs with their logs (for the figures)
  std::vector<Claim> claims;
  std::vector<StabilityRow> stability;  // per platform: SMC flow, SMC+Clegg flow, SMC+Clegg reset
  std::vector<StabilityMapRow> maps_flow, maps_reset;
  Sweep k_cl, sample_time, noise, saturation;
  std::vector<MonteCarloResult> monte_carlo;
  std::vector<BInvariance> b_invariance;
  IntegratorCheck integrator_check;
  double wall_ms = 0.0;
  int threads = 1;
  long runs = 0;  // closed-loop runs made
};

// Progress of a long reproduction: `done` of `total` units (runs and stability
// linearisations), `phase` names the current study.
using ReproduceProgress =
    std::function<void(const std::string& phase, std::size_t done, std::size_t total)>;

// Picks the first smc and the first smc_clegg controller of the study;
// throws std::invalid_argument naming what is missing.
void SelectControllerPair(const StudyConfig& study, ControllerConfig* smc, ControllerConfig* smc_clegg);

// Runs everything. Throws std::invalid_argument for invalid options or a
// study without an smc + smc_clegg pair; numerical outcomes (diverged runs)
// are reported, never thrown.
Reproduction RunReproduction(const StudyConfig& study, const ReproduceOptions& options,
                             const ReproduceProgress& progress = {});

// Pieces, for tests and other callers.
RunRecord ToRecord(const std::string& platform, const RunResult& result);
RunEvidence ComputeEvidence(const RunResult& result, double tail_window, double tracking_bound);
Distribution Summarise(std::vector<double> values);
// The Monte-Carlo on one platform variant (`scenario.plant.platform`).
MonteCarloResult RunMonteCarlo(const Scenario& scenario, const ControllerConfig& smc,
                               const ControllerConfig& smc_clegg, const MonteCarloOptions& options,
                               int threads, const std::function<void(std::size_t)>& done = {});
// Draw `index` of the Monte-Carlo: B_i (1 + band (2 u_i - 1)), u_i uniform in
// [0, 1) from std::mt19937_64 seeded by SplitMix64(seed, index) — the same on
// every platform, independent of threads.
std::array<double, 6> DrawB(const std::array<double, 6>& nominal, double band, std::uint64_t seed,
                            int index);
// The K_Cl sweep on one variant: smc_clegg with each K_Cl of `values`.
Sweep RunKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg,
                  const std::vector<double>& values, int threads);

}  // namespace cleggtune
