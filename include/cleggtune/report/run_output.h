// Writers for closed-loop runs: the per-sample CSV log and the metrics JSON
// of SPEC §5. Strings in, strings out; the CLI decides where they go.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

// Header and one row per sample; the columns and units are listed in the
// README ("Log columns"). Requires result.log.
std::string RunLogCsv(const RunResult& result);
const std::vector<std::string>& RunLogColumns();

// SPEC §5's object {"study": ..., "runs": [...]} with extra keys (status
// message, samples, stop_time, damped_samples, integrator statistics).
std::string SimulationJson(const std::string& study, const std::vector<RunResult>& runs,
                           int indent = 2);

// A fixed-width text table: controller, IAE, ISE, TVu, TVu_D, max error,
// resets, status.
std::string SimulationTable(const std::vector<RunResult>& runs);

// File-name-safe version of a controller name ("SMC+Clegg" -> "SMC_Clegg").
std::string SafeFileName(const std::string& name);

}  // namespace cleggtune
