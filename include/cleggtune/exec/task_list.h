// A list of independent jobs run together on a few threads, then finishing
// steps run in order on the calling thread.
//
// A study adds its jobs (and the step that summarises their results) to a
// list and the caller runs it; a workflow made of several studies adds all
// of them to one list, so that one pool balances every job and no study
// waits for the slowest job of the one before. Each job writes its result to
// a place fixed when it was added (by index, never by arrival), so what the
// list computes does not depend on the thread count.
//
// A job added with a result codec (common/byte_codec.h) can run on another
// process of a distributed run (exec/task_executor.h): it runs on one rank
// and the codec reads its result into the same place on every other rank;
// a job without one runs on every rank.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cleggtune/common/byte_codec.h"

namespace cleggtune {

class TaskExecutor;

class TaskList {
 public:
  // After each finished job: the phase of job `done` - 1 in list order (jobs
  // start in list order, so this names what is running now), the number
  // finished and the total. Called from the worker threads under a lock.
  using Progress = std::function<void(const std::string& phase, std::size_t done, std::size_t total)>;

  // `phase` names the job's study in progress reports ("K_Cl sweep", ...).
  void Add(std::string phase, std::function<void()> job);
  // `result` writes or reads what `job` computes (the places it assigns).
  void Add(std::string phase, std::function<void()> job, std::function<void(ByteCodec&)> result);
  // A step that needs the results of the jobs added before it (a summary).
  void Then(std::function<void()> step);

  std::size_t size() const { return jobs_.size(); }
  // Jobs added so far whose phase is `phase`.
  std::size_t Count(const std::string& phase) const;
  // The phase of job i (in list order), i < size().
  const std::string& PhaseOf(std::size_t i) const { return jobs_[i].phase; }

  // Runs every job on `threads` threads (exec/thread_pool.h's ParallelFor:
  // <= 0 means all cores), then every step in the order added, and empties
  // the list. A job's exception is rethrown (the steps do not run); Ctrl-C
  // throws Cancelled once the running jobs have returned.
  void Run(int threads, const Progress& progress = {});
  // The same through `executor` (e.g. the ranks of an MPI run: every rank
  // runs the same list, and `progress` is called on the root only).
  void Run(TaskExecutor& executor, int threads, const Progress& progress = {});

 private:
  struct Job {
    std::string phase;
    std::function<void()> run;
    std::function<void(ByteCodec&)> result;
  };
  std::vector<Job> jobs_;
  std::vector<std::function<void()>> steps_;
};

}  // namespace cleggtune
