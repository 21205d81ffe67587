// Private: the round machinery of a front search (front_search.h), shared by
// every search strategy (front_strategy.h). A strategy fills a list of
// Tasks (points to evaluate, local or global searches of a Subproblem) from
// the archive as it stands, and RunRound runs them through the TaskExecutor
// (this process's threads or the ranks of an MPI run), each query through
// the evaluation cache, then merges their evaluations into the archive in
// task order, so that the archive does not depend on which thread or rank
// ran what. It also keeps the budgets (queries, wall time, new
// evaluations), the interruption, the progress callbacks and the result.
#pragma once

#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "cleggtune/tuning/evaluation_cache.h"
#include "cleggtune/tuning/front_search.h"
#include "tuning/front_archive.h"
#include "tuning/front_subproblem.h"

namespace cleggtune {
class TaskContext;
}

namespace cleggtune::tuning::internal {

struct NloptProblem;
class Lockstep;

struct Task {
  enum class Kind { kEvaluate, kLocal, kGlobalThenLocal };
  Kind kind = Kind::kEvaluate;
  std::string label;
  std::vector<std::vector<double>> points;  // kEvaluate
  Subproblem sub;
  ArchiveEntry start;        // kLocal / kGlobalThenLocal: the start point
  long budget = 0;           // objective queries
  long global_budget = 0;    // kGlobalThenLocal: DIRECT's share
  double initial_step = 0.1;
  double direct_worst = 1.0;  // kGlobalThenLocal: worst feasible f~ before the round

  std::vector<ArchiveEntry> evals;
  std::vector<bool> computed;  // evals[i] was computed by this task (not found in the cache)
  long queries = 0;
  std::vector<std::string> nlopt_results;
  std::exception_ptr error;
  TaskContext* context = nullptr;  // while the task runs (exec/task_executor.h)
  // While the task runs in a lockstep group (RunRound): its queries go to
  // the group, which evaluates them with the group's other tasks' at once.
  Lockstep* lockstep = nullptr;
  int slot = 0;  // the task's place in its group
};

class SearchRounds {
 public:
  // Throws std::invalid_argument when the options are invalid for the problem.
  SearchRounds(const Problem& problem, const FrontSearchOptions& options, EvaluationCache* cache,
               const FrontSearchCallbacks& callbacks);

  const Problem& problem() const { return problem_; }
  const FrontSearchOptions& options() const { return options_; }
  int dimension() const { return d_; }
  int threads() const { return threads_; }
  TaskExecutor& executor() const { return *executor_; }
  const FrontArchive& archive() const { return archive_; }
  long remaining() const { return remaining_; }  // queries left of the budget
  int rounds() const { return rounds_; }         // rounds run so far

  bool Stopping() const { return time_up_ || interrupted_; }
  double SecondsLeft() const;
  void MarkTimeUp() { time_up_ = true; }
  // The strategy's model time (wall seconds), for the progress.
  void AddModelSeconds(double seconds) { model_seconds_ += seconds; }

  // A kLocal task: COBYLA on `s` from archive entry `start`.
  Task LocalTask(std::string label, const Subproblem& s, std::size_t start, long budget, double initial_step) const;
  // Runs the tasks (one round: `phase` names it in the progress) and merges
  // their evaluations into the archive in task order.
  void RunRound(std::vector<Task>& tasks, const std::string& phase);
  // The first round of a search: the initial points, then a seeded Sobol
  // design up to n_design points (at most the remaining budget), one task each.
  void Design(long n_design);

  // The result, taking the archive: `message` says why a completed search
  // ended before its budget ("" when it did not); `surrogate_ms` the share
  // of the wall time spent on models.
  FrontSearchResult Finish(const std::string& message, double surrogate_ms);

 private:
  using Clock = std::chrono::steady_clock;

  bool Query(Task& task, const double* x, ArchiveEntry* out);
  // The tasks of one lockstep group (RunRound), each on its own thread, their
  // queries answered a generation at a time by EvaluateGeneration.
  void RunGroup(const std::vector<Task*>& group, TaskContext& context);
  void RunLockstepRound(std::vector<Task>& tasks, std::size_t batch);
  void RunTasks(std::vector<Task>& tasks);  // one executor job per task
  void MergeRound(std::vector<Task>& tasks, const std::string& phase);
  void EvaluateGeneration(Lockstep& group, const std::vector<int>& asking, TaskContext& context);
  // Gives an NLopt call what is left of the study's time budget; false (and
  // the study marked as out of time) when nothing is left.
  bool SetTimeLimit(NloptProblem* p);
  void RunTask(Task& task);
  void RunCobyla(Task& task, const ArchiveEntry& start, long budget);
  void RunDirect(Task& task, long budget);
  // On the root, for each evaluation a task computed (on any rank).
  bool OnRecord(const std::string& record);

  const Problem& problem_;
  FrontSearchOptions options_;
  FrontSearchCallbacks callbacks_;
  EvaluationCache own_cache_;
  EvaluationCache* cache_ = nullptr;
  int d_;
  FrontArchive archive_;
  EvaluationLimits limits_;  // the `max` bounds, given to every evaluation
  int threads_ = 1;
  TaskExecutor* executor_ = nullptr;

  double model_seconds_ = 0.0;
  long remaining_ = 0;  // queries left
  long queries_ = 0;
  int rounds_ = 0;
  std::map<std::string, long> nlopt_results_;

  Clock::time_point start_time_;
  double budget_start_ = 0.0;  // options_.clock() at the start (with a clock)
  std::atomic<bool> time_up_{false};
  std::atomic<bool> interrupted_{false};
  std::atomic<long> new_evaluations_{0};
  std::atomic<long> simulations_{0};
  // Keys computed in this session (simulations_ counts them once, however
  // many ranks computed one), and (root) those already passed to
  // on_new_evaluation.
  std::set<EvaluationCache::Key> computed_keys_;
  // Lockstep rounds: the keys some group of this round evaluates, so that
  // max_new_evaluations counts a key two groups evaluated once.
  std::mutex round_mutex_;
  std::set<EvaluationCache::Key> round_keys_;
  std::set<EvaluationCache::Key> recorded_keys_;
};

}  // namespace cleggtune::tuning::internal
