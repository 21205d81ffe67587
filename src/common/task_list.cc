#include "cleggtune/common/task_list.h"

#include <algorithm>
#include <utility>

#include "cleggtune/common/thread_pool.h"

namespace cleggtune {

void TaskList::Add(std::string phase, std::function<void()> job) {
  jobs_.push_back({std::move(phase), std::move(job)});
}

void TaskList::Then(std::function<void()> step) { steps_.push_back(std::move(step)); }

std::size_t TaskList::Count(const std::string& phase) const {
  return static_cast<std::size_t>(
      std::count_if(jobs_.begin(), jobs_.end(), [&](const Job& j) { return j.phase == phase; }));
}

void TaskList::Run(int threads, const Progress& progress) {
  std::vector<Job> jobs = std::move(jobs_);
  std::vector<std::function<void()>> steps = std::move(steps_);
  jobs_.clear();
  steps_.clear();
  const std::size_t total = jobs.size();
  ParallelFor(
      total, threads, [&](std::size_t i) { jobs[i].run(); },
      [&](std::size_t done) {
        if (progress) progress(jobs[std::min(done, total) - 1].phase, done, total);
      });
  for (const auto& step : steps) step();
}

}  // namespace cleggtune
