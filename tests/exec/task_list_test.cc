// TaskList: every job runs once with its result by index whatever the
// thread count, the steps run after all jobs in the order added, progress
// counts to the total, a job's error stops the list before its steps.
#include "cleggtune/exec/task_list.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

TEST(TaskList, RunsEveryJobOnceThenTheStepsInOrderWhateverTheThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<long> squares(50, -1);
    std::atomic<int> calls{0};
    std::vector<std::string> order;
    long sum = 0;
    TaskList tasks;
    for (std::size_t i = 0; i < squares.size(); ++i)
      tasks.Add(i < 20 ? "a" : "b", [&, i] {
        squares[i] = static_cast<long>(i * i);
        ++calls;
      });
    tasks.Then([&] {
      order.push_back("sum");
      for (long s : squares) sum += s;
    });
    tasks.Then([&] { order.push_back("second"); });
    EXPECT_EQ(tasks.size(), 50u);
    EXPECT_EQ(tasks.Count("a"), 20u);
    EXPECT_EQ(tasks.Count("b"), 30u);
    EXPECT_EQ(tasks.Count("c"), 0u);
    tasks.Run(threads);
    EXPECT_EQ(calls.load(), 50) << threads;
    for (std::size_t i = 0; i < squares.size(); ++i) EXPECT_EQ(squares[i], static_cast<long>(i * i));
    EXPECT_EQ(sum, 49L * 50 * 99 / 6);  // sum of i^2 for i < 50, seen by the step
    EXPECT_EQ(order, (std::vector<std::string>{"sum", "second"}));
    EXPECT_EQ(tasks.size(), 0u);  // run once
  }
}

TEST(TaskList, ProgressCountsToTheTotalAndNamesAPhase) {
  TaskList tasks;
  for (int i = 0; i < 6; ++i) tasks.Add(i < 3 ? "first" : "second", [] {});
  std::vector<std::size_t> done;
  std::vector<std::string> phases;
  tasks.Run(1, [&](const std::string& phase, std::size_t d, std::size_t total) {
    EXPECT_EQ(total, 6u);
    done.push_back(d);
    phases.push_back(phase);
  });
  EXPECT_EQ(done, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6}));
  // On one thread job d - 1 is the one just finished.
  EXPECT_EQ(phases, (std::vector<std::string>{"first", "first", "first", "second", "second", "second"}));
}

TEST(TaskList, AJobsErrorIsRethrownAndTheStepsDoNotRun) {
  TaskList tasks;
  bool step = false;
  tasks.Add("x", [] {});
  tasks.Add("x", [] { throw std::runtime_error("job 1 failed"); });
  tasks.Then([&] { step = true; });
  try {
    tasks.Run(2);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 1 failed");
  }
  EXPECT_FALSE(step);
}

TEST(TaskList, AnEmptyListRunsItsSteps) {
  TaskList tasks;
  int steps = 0;
  tasks.Then([&] { ++steps; });
  tasks.Run(2);
  EXPECT_EQ(steps, 1);
}

}  // namespace
}  // namespace cleggtune
