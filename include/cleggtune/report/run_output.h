// Writers for closed-loop runs: the per-sample CSV log and the metrics JSON
// of SPEC §5. Strings in, strings out; the CLI decides where they go.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cleggtune/common/file_name.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/study/simulation_study.h"

namespace cleggtune {

// Header and one row per sample; the columns and units are listed in the
// README ("Log columns"). Requires result.log.
std::string RunLogCsv(const RunResult& result);
// The same text in chunks of about 1 MB, for writing a long log without
// holding it in memory twice.
void FormatRunLogCsv(const RunResult& result, const std::function<void(const std::string&)>& sink);
const std::vector<std::string>& RunLogColumns();

// SPEC §5's object {"study": ..., "runs": [...]} with extra keys (status
// message, samples, stop_time, damped_samples, integrator statistics).
std::string SimulationJson(const std::string& study, const std::vector<RunResult>& runs,
                           int indent = 2);

// The same object for a simulation with its settling evidence: each run
// also has "settles" (false for a run that did not end ok, or whose max
// ||e|| over the last tail_window seconds reached the tracking bound),
// "tail_max_error" (m), and "warning" when it does not settle.
std::string SimulationJson(const SimulationResult& result, int indent = 2);

// "SMC does not settle: max ||e|| over the last 10 s is 1.08 m (bound
// 0.05 m), strongest oscillation 0.38 m at 0.87 Hz"; "" for a run that
// settles or has no evidence.
std::string SettleWarning(const RunResult& run, const RunEvidence& evidence, const SettleCriterion& criterion);

struct SimulationWriteOptions {
  // figures/errors, figures/control_norms, figures/resets (.svg and .png):
  // the time responses of every logged run (needs gnuplot).
  bool figures = false;
};

// The files of `cleggtune simulate --out DIR` as one set (a transaction of
// `dir`): <controller>.csv per logged run, config.yaml (the resolved study),
// metrics.json, and the figures when asked. Throws Cancelled (nothing
// replaced) on Ctrl-C, std::runtime_error when gnuplot fails.
void WriteSimulation(const SimulationResult& result, OutputDirectory& dir,
                     const SimulationWriteOptions& options = {});
// The names (relative to DIR) that WriteSimulation writes.
std::vector<std::string> SimulationFileNames(const StudyConfig& study, const SimulationWriteOptions& options = {});

// A fixed-width text table: controller, IAE, ISE, TVu, TVu_D, max error,
// resets, status.
std::string SimulationTable(const std::vector<RunResult>& runs);
// The same, with "ok, does not settle" in the status of a run that ended ok
// without settling.
std::string SimulationTable(const SimulationResult& result);


}  // namespace cleggtune
