// Runs independent jobs on a few threads. Results are written by index, so
// what a study computes never depends on the thread count or the order in
// which threads pick jobs up.
#pragma once

#include <cstddef>
#include <functional>

namespace cleggtune {

// `requested` <= 0: all cores (std::thread::hardware_concurrency, at least 1).
int ResolveThreadCount(int requested);

// Calls job(i) for i = 0 .. n-1 on `threads` threads (resolved as above,
// never more than n). Each index is run exactly once. `done` (optional) is
// called after each job from the finishing thread, under a lock, with the
// number of jobs finished so far. The first exception thrown by a job is
// rethrown here after all threads have stopped; remaining jobs are skipped.
// When the cancellation flag (cancellation.h) is set, no new job starts and
// Cancelled is thrown once the running ones have returned.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t)>& done = {});

}  // namespace cleggtune
