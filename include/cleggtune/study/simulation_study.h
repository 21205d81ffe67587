// The `simulate` workflow: a study (StudyConfig, study/study_config.h) ->
// RunSimulation (pure computation: no files, no printing) -> SimulationResult
// -> WriteSimulation (report/run_output.h: the files, as one consistent set).
#pragma once

#include <cstdint>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/settling.h"

namespace cleggtune {

struct SimulateOptions {
  bool record_log = false;  // per-sample logs (for CSV files and figures)
  int threads = 0;          // 0: all cores; runs are independent
  // Whether each run settles (sim/settling.h), from its log or, without
  // one, from the tail of tail_window seconds that every run keeps.
  SettleCriterion settle;
};

struct SimulationResult {
  StudyConfig study;
  std::vector<RunResult> runs;  // one per controller, in study order
  SettleCriterion settle;
  std::vector<RunEvidence> evidence;  // one per run
};

// Memory the per-sample logs of a study's runs take (bytes): N samples x
// controllers x the bytes of one RunLog row.
std::uint64_t EstimateLogBytes(const StudyConfig& study);
// What RunSimulation allows for logs: half of this machine's physical memory.
std::uint64_t LogMemoryLimit();

// Runs every controller of the study. Throws ConfigError (naming the study
// file and the duration) when logs are asked for and would exceed
// LogMemoryLimit(), before anything is allocated; throws Cancelled when the
// cancellation flag stopped the runs (a cut-off run is not a result).
SimulationResult RunSimulation(const StudyConfig& study, const SimulateOptions& options = {});

}  // namespace cleggtune
