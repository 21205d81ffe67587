// Writers for closed-loop runs: the per-sample CSV log and the metrics JSON
// of SPEC §5. Strings in, strings out; the CLI decides where they go.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cleggtune/common/file_name.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/simulation_study.h"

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

// The files of `cleggtune simulate --out DIR` as one set (a transaction of
// `dir`): <controller>.csv per logged run, config.yaml (the resolved study),
// metrics.json. Throws Cancelled (nothing replaced) on Ctrl-C.
void WriteSimulation(const SimulationResult& result, OutputDirectory& dir);

// A fixed-width text table: controller, IAE, ISE, TVu, TVu_D, max error,
// resets, status.
std::string SimulationTable(const std::vector<RunResult>& runs);


}  // namespace cleggtune
