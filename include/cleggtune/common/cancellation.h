// The one cancellation mechanism of cleggtune. The CLI sets the flag from its
// SIGINT handler (or a test sets it); every long loop of the library polls
// it (cheaply: one relaxed atomic load) and ends early:
//   - a closed-loop run stops with RunStatus kCancelled;
//   - loops over many runs (ParallelFor, tuning rounds, reproduce studies,
//     log reading, identification) stop starting new work and the workflow
//     throws Cancelled, which main() turns into exit code 130;
//   - nothing is written under a final name after a cancellation.
// Library code never installs signal handlers; main() does.
#pragma once

#include <atomic>
#include <stdexcept>

namespace cleggtune {

// The process-wide flag (async-signal-safe to set: a lock-free atomic).
std::atomic<bool>& CancellationFlag();
inline bool CancellationRequested() {
  return CancellationFlag().load(std::memory_order_relaxed);
}
inline void RequestCancellation() { CancellationFlag().store(true, std::memory_order_relaxed); }
// For tests that cancel and then run again in the same process.
inline void ResetCancellation() { CancellationFlag().store(false, std::memory_order_relaxed); }

// Thrown by workflows when the flag is set; main() exits 130.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled (interrupt)") {}
};
inline void ThrowIfCancelled() {
  if (CancellationRequested()) throw Cancelled();
}

}  // namespace cleggtune
