#include "cleggtune/exec/task_list.h"

#include <algorithm>
#include <utility>

#include "cleggtune/exec/task_executor.h"

namespace cleggtune {

void TaskList::Add(std::string phase, std::function<void()> job) {
  jobs_.push_back({std::move(phase), std::move(job), {}});
}

void TaskList::Add(std::string phase, std::function<void()> job, std::function<void(ByteCodec&)> result) {
  jobs_.push_back({std::move(phase), std::move(job), std::move(result)});
}

void TaskList::Then(std::function<void()> step) { steps_.push_back(std::move(step)); }

std::size_t TaskList::Count(const std::string& phase) const {
  return static_cast<std::size_t>(
      std::count_if(jobs_.begin(), jobs_.end(), [&](const Job& j) { return j.phase == phase; }));
}

void TaskList::Run(int threads, const Progress& progress) {
  ThreadPoolExecutor local;
  Run(local, threads, progress);
}

void TaskList::Run(TaskExecutor& executor, int threads, const Progress& progress) {
  std::vector<Job> jobs = std::move(jobs_);
  std::vector<std::function<void()>> steps = std::move(steps_);
  jobs_.clear();
  steps_.clear();
  const std::size_t total = jobs.size();
  // Equal costs: the jobs start in list order.
  std::vector<ExecutorTask> tasks(total);
  for (std::size_t i = 0; i < total; ++i) {
    tasks[i].run = [&job = jobs[i]](TaskContext&) { job.run(); };
    tasks[i].result = jobs[i].result;
  }
  RunSpec spec;
  spec.threads = threads;
  spec.stop_on_cancel = true;
  if (progress) {
    spec.on_done = [&](std::size_t done, std::size_t n) { progress(jobs[std::min(done, n) - 1].phase, done, n); };
  }
  executor.Run(tasks, spec);
  for (const auto& step : steps) step();
}

}  // namespace cleggtune
