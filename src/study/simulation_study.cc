#include "cleggtune/study/simulation_study.h"

#include <unistd.h>

#include <cstdio>
#include <string>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/exec/thread_pool.h"

namespace cleggtune {
namespace {

// One RunLog row: t, six task vectors, three inputs, the state, resets, damped.
constexpr std::uint64_t kLogRowBytes = sizeof(double) + 6 * sizeof(TaskVector) + 3 * sizeof(Input) +
                                       sizeof(State) + sizeof(int) + sizeof(unsigned char);

std::string GiB(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f GiB", static_cast<double>(bytes) / (1024.0 * 1024.0 * 1024.0));
  return text;
}

}  // namespace

std::uint64_t EstimateLogBytes(const StudyConfig& study) {
  const auto n = static_cast<std::uint64_t>(study.scenario.simulation.NumSamples());
  return n * static_cast<std::uint64_t>(study.controllers.size()) * kLogRowBytes;
}

std::uint64_t LogMemoryLimit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return std::uint64_t{4} << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size) / 2;
}

SimulationResult RunSimulation(const StudyConfig& study, const SimulateOptions& options) {
  if (options.record_log) {
    const std::uint64_t need = EstimateLogBytes(study);
    const std::uint64_t limit = LogMemoryLimit();
    if (need > limit) {
      throw ConfigError(study.path, 0, "simulation.duration",
                        "logging " + std::to_string(study.scenario.simulation.NumSamples()) +
                            " samples of " + std::to_string(study.controllers.size()) +
                            " controller(s) needs about " + GiB(need) + " of memory, more than the " +
                            GiB(limit) +
                            " allowed (half of this machine's memory); shorten the run or run it "
                            "without --out");
    }
  }
  const ClosedLoop loop(study.scenario);
  RunOptions run_options;
  run_options.record_log = options.record_log;
  if (!options.record_log) run_options.tail_seconds = options.settle.tail_window;
  SimulationResult result;
  result.study = study;
  result.settle = options.settle;
  result.runs.resize(study.controllers.size());
  // The loop is const and each run owns its state.
  ParallelFor(study.controllers.size(), options.threads,
              [&](std::size_t i) { result.runs[i] = loop.Run(study.controllers[i], run_options); });
  for (const RunResult& r : result.runs) {
    if (r.status == RunStatus::kCancelled) throw Cancelled();
  }
  for (const RunResult& r : result.runs) result.evidence.push_back(ComputeEvidence(r, options.settle));
  return result;
}

}  // namespace cleggtune
