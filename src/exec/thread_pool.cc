#include "cleggtune/exec/thread_pool.h"

#include "cleggtune/common/cancellation.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace cleggtune {

int ResolveThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t)>& done) {
  if (n == 0) return;
  const std::size_t workers =
      std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreadCount(threads)));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::exception_ptr error;
  std::size_t finished = 0;

  auto work = [&] {
    for (;;) {
      if (failed.load()) return;
      // Ctrl-C: no new job starts; the ones running finish (a closed-loop
      // run polls the flag itself and ends within a sample).
      if (CancellationRequested()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++finished;
      if (done) done(finished);
    }
  };

  if (workers == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(workers);
    for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  // A job that failed because the run under it was cancelled reports the
  // cancellation, not its own error.
  ThrowIfCancelled();
  if (error) std::rethrow_exception(error);
}

}  // namespace cleggtune
