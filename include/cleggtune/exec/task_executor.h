// Where the independent tasks of a round run: the threads of this process,
// or the ranks of an MPI job (each with its own threads). The tuner's rounds
// (tuning/front_search.h) and the reproduction's task list
// (exec/task_list.h) submit their tasks here and need no other code for
// a distributed run (docs/distributed.md).
//
// A distributed run is SPMD: every rank runs the same deterministic program
// and makes the same sequence of calls to the executor (Run, AllGather) with
// the same tasks. Each task runs on one rank; its result is serialised there
// (Task::result in writing mode, common/byte_codec.h) and read back into the
// same place on every other rank, so after Run every rank holds every
// task's result and the program goes on identically everywhere. Only rank 0
// (the root) writes files and prints.
//
// Assignment: tasks start longest first (Task::cost, ties in task order) on
// the root's threads and, on request, on the other ranks' threads (dynamic
// self-scheduling); which rank ran a task never changes its result, and the
// caller merges results in task order.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/common/byte_codec.h"

namespace cleggtune {

// What a running task may use besides its inputs.
class TaskContext {
 public:
  virtual ~TaskContext() = default;
  // Hands `record` to the root's RunSpec::on_record as soon as possible (at
  // once on the root; sent there from other ranks): e.g. one finished
  // evaluation for a log on disk. Thread-safe.
  virtual void Emit(std::string record) = 0;
  // True once the root's on_record asked the round to stop (or it failed):
  // a task that polls this should return soon with what it has.
  virtual bool StopRequested() const = 0;
};

struct ExecutorTask {
  // Estimated run time (any unit): larger starts first.
  double cost = 0.0;
  // Computes the task's result into a place of the caller's.
  std::function<void(TaskContext&)> run;
  // Writes that place (on the rank that ran the task) or reads it (on the
  // others). Never called when the run has a single process. A task without
  // one runs on every rank (its result cannot travel).
  std::function<void(ByteCodec&)> result;
};

struct RunSpec {
  int threads = 0;  // per rank; <= 0: all cores (ResolveThreadCount)
  // true: once the cancellation flag (cancellation.h) is set no new task
  // starts, and Run throws Cancelled after the running ones return (a task
  // list). false: every task runs; the tasks poll the flag themselves (the
  // tuner, which ends a round cleanly and reports itself as interrupted).
  bool stop_on_cancel = true;
  // On the root only, serialised (never two at once): a record a task
  // emitted. Returning false asks the round to stop (StopRequested).
  std::function<bool(const std::string& record)> on_record;
  // On the root only, serialised: after each finished task, the number
  // finished so far and the total.
  std::function<void(std::size_t finished, std::size_t total)> on_done;
};

class TaskExecutor {
 public:
  virtual ~TaskExecutor() = default;
  virtual int rank() const = 0;   // 0 .. ranks() - 1
  virtual int ranks() const = 0;  // processes of the run
  bool is_root() const { return rank() == 0; }

  // Runs every task once (see RunSpec) and returns when every rank holds
  // every result. A task's exception is rethrown on every rank (the first in
  // task order; from another rank as the same kind of exception with the
  // same message) after the running tasks return; no new task starts after
  // one failed. A lost rank throws RankLost.
  virtual void Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) = 0;

  // Collective: every rank passes its bytes and gets everyone's, by rank.
  virtual std::vector<std::string> AllGather(std::string mine) = 0;
  // Collective: true on every rank when `local` is true on some rank (e.g.
  // "my clock says the time budget is used"), so all take the same branch.
  bool AnyRank(bool local);
  // Collective: the root's `*data` on every rank.
  void Broadcast(std::string* data);
};

// Runs everything on this process's threads (ranks() == 1).
class ThreadPoolExecutor final : public TaskExecutor {
 public:
  int rank() const override { return 0; }
  int ranks() const override { return 1; }
  void Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) override;
  std::vector<std::string> AllGather(std::string mine) override { return {std::move(mine)}; }
};

// The executor the tuner and the reproduction use unless told otherwise: a
// ThreadPoolExecutor, or the MPI executor main() installs for a command run
// under an MPI launcher (exec/mpi_session.h). Not owned.
TaskExecutor& ProcessExecutor();
void SetProcessExecutor(TaskExecutor* executor);  // nullptr: back to the thread pool

// A rank stopped answering, or ended while the others needed it: the run
// cannot finish consistently (exit code 1; what was already on disk stays).
class RankLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// On a rank other than the root: the root ended the run (an error, an
// interruption or the end of its work) while this rank waited for it; the
// run's exit code is the root's.
class RootEnded : public std::runtime_error {
 public:
  explicit RootEnded(int exit_code)
      : std::runtime_error("rank 0 ended the run"), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// The order in which tasks start: by cost, largest first, ties in task order.
std::vector<std::size_t> LongestFirst(const std::vector<ExecutorTask>& tasks);

// How a task's exception travels: its kind and message, and the exception
// rebuilt from them on another rank (Cancelled, std::invalid_argument,
// std::bad_alloc, ConfigError as a std::invalid_argument with its message,
// anything else as std::runtime_error).
struct TaskError {
  enum class Kind : std::uint8_t { kNone, kRuntime, kInvalidArgument, kBadAlloc, kCancelled };
  Kind kind = Kind::kNone;
  std::string message;
  static TaskError From(std::exception_ptr error);
  [[noreturn]] void Throw() const;
};
void Code(ByteCodec& c, TaskError& e);

}  // namespace cleggtune
