#include "cleggtune/exec/task_executor.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <new>
#include <numeric>
#include <thread>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/exec/thread_pool.h"

namespace cleggtune {

bool TaskExecutor::AnyRank(bool local) {
  if (ranks() == 1) return local;
  for (const std::string& v : AllGather(local ? "1" : "0")) {
    if (v == "1") return true;
  }
  return false;
}

void TaskExecutor::Broadcast(std::string* data) {
  if (ranks() == 1) return;
  std::vector<std::string> all = AllGather(is_root() ? *data : std::string());
  *data = std::move(all.front());
}

std::vector<std::size_t> LongestFirst(const std::vector<ExecutorTask>& tasks) {
  std::vector<std::size_t> order(tasks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return tasks[a].cost > tasks[b].cost; });
  return order;
}

TaskError TaskError::From(std::exception_ptr error) {
  TaskError e;
  if (!error) return e;
  try {
    std::rethrow_exception(error);
  } catch (const Cancelled& x) {
    e = {Kind::kCancelled, x.what()};
  } catch (const std::bad_alloc& x) {
    e = {Kind::kBadAlloc, x.what()};
  } catch (const ConfigError& x) {
    e = {Kind::kInvalidArgument, x.what()};
  } catch (const std::invalid_argument& x) {
    e = {Kind::kInvalidArgument, x.what()};
  } catch (const std::exception& x) {
    e = {Kind::kRuntime, x.what()};
  } catch (...) {
    e = {Kind::kRuntime, "unknown exception"};
  }
  return e;
}

void TaskError::Throw() const {
  switch (kind) {
    case Kind::kCancelled: throw Cancelled();
    case Kind::kBadAlloc: throw std::bad_alloc();
    case Kind::kInvalidArgument: throw std::invalid_argument(message);
    case Kind::kNone:
    case Kind::kRuntime: break;
  }
  throw std::runtime_error(message);
}

void Code(ByteCodec& c, TaskError& e) { CodeAll(c, e.kind, e.message); }

namespace {

class LocalContext final : public TaskContext {
 public:
  LocalContext(const RunSpec& spec, std::mutex* mutex, std::atomic<bool>* stop)
      : spec_(spec), mutex_(mutex), stop_(stop) {}
  void Emit(std::string record) override {
    if (!spec_.on_record) return;
    std::lock_guard<std::mutex> lock(*mutex_);
    if (!spec_.on_record(record)) stop_->store(true);
  }
  bool StopRequested() const override { return stop_->load(); }

 private:
  const RunSpec& spec_;
  std::mutex* mutex_;
  std::atomic<bool>* stop_;
};

}  // namespace

void ThreadPoolExecutor::Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) {
  const std::size_t n = tasks.size();
  if (n == 0) return;
  const std::vector<std::size_t> order = LongestFirst(tasks);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // the hooks are called under it
  std::vector<std::exception_ptr> errors(n);
  std::size_t finished = 0;
  LocalContext context(spec, &mutex, &stop);

  auto work = [&] {
    for (;;) {
      if (failed.load()) return;
      if (spec.stop_on_cancel && CancellationRequested()) return;
      const std::size_t k = next.fetch_add(1);
      if (k >= n) return;
      const std::size_t i = order[k];
      try {
        tasks[i].run(context);
      } catch (...) {
        errors[i] = std::current_exception();
        failed.store(true);
        stop.store(true);
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++finished;
      if (spec.on_done) spec.on_done(finished, n);
    }
  };
  const std::size_t workers = std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreadCount(spec.threads)));
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  // A task that failed because the run under it was cancelled reports the
  // cancellation, not its own error.
  if (spec.stop_on_cancel) ThrowIfCancelled();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

namespace {
ThreadPoolExecutor& DefaultExecutor() {
  static ThreadPoolExecutor executor;
  return executor;
}
std::atomic<TaskExecutor*> g_executor{nullptr};
}  // namespace

TaskExecutor& ProcessExecutor() {
  TaskExecutor* e = g_executor.load();
  return e ? *e : DefaultExecutor();
}

void SetProcessExecutor(TaskExecutor* executor) { g_executor.store(executor); }

}  // namespace cleggtune
