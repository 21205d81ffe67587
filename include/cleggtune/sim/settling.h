// Does a closed-loop run settle? The evidence that `cleggtune reproduce`
// reports per Table 1 run and `cleggtune simulate` warns about: the largest
// and RMS tracking error over the last `tail_window` seconds of the run, and
// the strongest oscillation of e there. A run settles when it ended `ok` and
// max ||e|| over that tail stays below `tracking_bound`.
//
// The tail comes from the run's full log (RunOptions::record_log) or, for a
// run without one, from RunResult::tail (RunOptions::tail_seconds): both give
// the same numbers.
#pragma once

#include <cstddef>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

// The strongest oscillation is found by a direct DFT of each axis over the
// tail, O(n^2): above this many tail samples it is skipped (dominant_hz = 0).
// The reproduction's shortest sample time (2 ms) gives 5000 over 10 s.
inline constexpr std::size_t kMaxOscillationSamples = 16384;

// The defaults of both commands.
struct SettleCriterion {
  double tail_window = 10.0;     // s, the end of the run examined
  double tracking_bound = 0.05;  // m, max ||e|| over the tail below this: settled
  // The search for the strongest oscillation (a DFT, O(n^2) in the tail's
  // samples) costs more than the run itself (about 20 ms against 8 ms for a
  // 1000-sample tail); `simulate` only needs it for the warning of a run
  // that does not settle, and skips it above this many tail samples.
  std::size_t max_oscillation_samples = 4096;
};

// What a run shows beyond its metrics (from its log or tail).
struct RunEvidence {
  bool available = false;       // the run had a log or tail to examine
  double tail_start = 0.0;      // s
  double tail_max_error = 0.0;  // m, max ||e|| over [tail_start, end)
  double tail_rms_error = 0.0;  // m
  double dominant_hz = 0.0;     // strongest frequency of e over the tail (0: none)
  double dominant_amplitude = 0.0;  // m, its amplitude on the strongest axis
  bool tracks = false;          // status ok and tail_max_error < tracking_bound
};

enum class OscillationSearch {
  kAlways,         // every run (the reproduction reports it for each Table 1 run)
  kIfNotSettled,   // only when the run does not settle (what a warning quotes)
};

// From result.log when there is one, else from result.tail; an empty
// evidence (available = false, tracks = false) when the run has neither.
// The oscillation is searched per `search`, and never above
// `max_oscillation_samples` tail samples (dominant_hz = 0 then).
RunEvidence ComputeEvidence(const RunResult& result, double tail_window, double tracking_bound,
                            OscillationSearch search = OscillationSearch::kAlways,
                            std::size_t max_oscillation_samples = kMaxOscillationSamples);
// What `simulate` uses: the criterion's window, bound and sample cap, the
// oscillation only for a run that does not settle.
inline RunEvidence ComputeEvidence(const RunResult& result, const SettleCriterion& c) {
  return ComputeEvidence(result, c.tail_window, c.tracking_bound, OscillationSearch::kIfNotSettled,
                         c.max_oscillation_samples);
}

}  // namespace cleggtune
