// ThreadPoolExecutor: every task runs once, longest first, whatever the
// thread count; records reach on_record one at a time and a false answer is
// seen by the tasks as StopRequested; the first failure in task order is
// rethrown; stop_on_cancel decides whether Ctrl-C skips tasks. A task list's
// result codecs are never called in one process.
#include "cleggtune/exec/task_executor.h"

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/exec/task_list.h"

namespace cleggtune {
namespace {

std::vector<ExecutorTask> Tasks(const std::vector<double>& costs, const std::function<void(std::size_t)>& body) {
  std::vector<ExecutorTask> tasks(costs.size());
  for (std::size_t i = 0; i < costs.size(); ++i) {
    tasks[i].cost = costs[i];
    tasks[i].run = [body, i](TaskContext&) { body(i); };
  }
  return tasks;
}

TEST(TaskExecutor, LongestFirstBreaksTiesInTaskOrder) {
  std::vector<ExecutorTask> tasks(6);
  const double costs[] = {1, 5, 1, 5, 0, 3};
  for (std::size_t i = 0; i < 6; ++i) tasks[i].cost = costs[i];
  EXPECT_EQ(LongestFirst(tasks), (std::vector<std::size_t>{1, 3, 5, 0, 2, 4}));
}

TEST(TaskExecutor, OnOneThreadTasksStartLongestFirst) {
  std::vector<std::size_t> started;
  std::vector<ExecutorTask> tasks = Tasks({2, 7, 2, 9}, [&](std::size_t i) { started.push_back(i); });
  ThreadPoolExecutor executor;
  RunSpec spec;
  spec.threads = 1;
  std::vector<std::size_t> done;
  spec.on_done = [&](std::size_t finished, std::size_t total) {
    EXPECT_EQ(total, 4u);
    done.push_back(finished);
  };
  executor.Run(tasks, spec);
  EXPECT_EQ(started, (std::vector<std::size_t>{3, 1, 0, 2}));
  EXPECT_EQ(done, (std::vector<std::size_t>{1, 2, 3, 4}));
  EXPECT_EQ(executor.ranks(), 1);
  EXPECT_TRUE(executor.is_root());
  EXPECT_TRUE(executor.AnyRank(true));
  EXPECT_FALSE(executor.AnyRank(false));
  std::string data = "root's";
  executor.Broadcast(&data);
  EXPECT_EQ(data, "root's");
}

TEST(TaskExecutor, EveryTaskRunsOnceOnAnyNumberOfThreads) {
  for (int threads : {1, 2, 5, 64}) {
    std::vector<std::atomic<int>> runs(40);
    std::vector<double> costs;
    for (int i = 0; i < 40; ++i) costs.push_back(i % 7);
    std::vector<ExecutorTask> tasks = Tasks(costs, [&](std::size_t i) { ++runs[i]; });
    ThreadPoolExecutor executor;
    RunSpec spec;
    spec.threads = threads;
    executor.Run(tasks, spec);
    for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].load(), 1) << threads << " " << i;
  }
}

TEST(TaskExecutor, RecordsArriveOneAtATimeAndFalseStopsTheRound) {
  // Four threads emit 200 records; on_record refuses the 50th: from then on
  // every task sees StopRequested (and stops emitting).
  std::vector<ExecutorTask> tasks(8);
  std::atomic<int> stopped_tasks{0};
  for (auto& t : tasks) {
    t.run = [&](TaskContext& context) {
      for (int k = 0; k < 25; ++k) {
        if (context.StopRequested()) {
          ++stopped_tasks;
          return;
        }
        context.Emit(std::to_string(k));
      }
    };
  }
  std::atomic<int> inside{0};
  int records = 0;
  bool overlapped = false;
  RunSpec spec;
  spec.threads = 4;
  spec.on_record = [&](const std::string&) {
    overlapped = overlapped || inside.fetch_add(1) != 0;
    ++records;
    inside.fetch_sub(1);
    return records < 50;
  };
  ThreadPoolExecutor executor;
  executor.Run(tasks, spec);
  EXPECT_FALSE(overlapped);
  // At most one record per thread is in flight when the 50th is refused.
  EXPECT_GE(records, 50);
  EXPECT_LE(records, 50 + 3);
  EXPECT_GT(stopped_tasks.load(), 0);
}

TEST(TaskExecutor, TheFirstFailureInTaskOrderIsRethrown) {
  // On one thread, task 2 (cost 9) runs first and fails: no other task starts.
  std::vector<std::size_t> ran;
  std::vector<ExecutorTask> tasks = Tasks({1, 1, 9, 1}, [&](std::size_t i) {
    ran.push_back(i);
    if (i == 2) throw std::invalid_argument("task two");
  });
  ThreadPoolExecutor executor;
  RunSpec spec;
  spec.threads = 1;
  try {
    executor.Run(tasks, spec);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "task two");
  }
  EXPECT_EQ(ran, std::vector<std::size_t>{2});
}

TEST(TaskExecutor, StopOnCancelDecidesWhetherCtrlCSkipsTheRemainingTasks) {
  for (bool stop_on_cancel : {true, false}) {
    ResetCancellation();
    int ran = 0;
    std::vector<ExecutorTask> tasks = Tasks(std::vector<double>(5, 1.0), [&](std::size_t i) {
      ++ran;
      if (i == 1) RequestCancellation();
    });
    ThreadPoolExecutor executor;
    RunSpec spec;
    spec.threads = 1;
    spec.stop_on_cancel = stop_on_cancel;
    if (stop_on_cancel) {
      EXPECT_THROW(executor.Run(tasks, spec), Cancelled);
      EXPECT_EQ(ran, 2);
    } else {
      EXPECT_NO_THROW(executor.Run(tasks, spec));
      EXPECT_EQ(ran, 5);
    }
  }
  ResetCancellation();
}

TEST(TaskExecutor, TaskErrorsTravelAsTheSameKindWithTheSameMessage) {
  auto round_trip = [](std::exception_ptr e) {
    TaskError error = TaskError::From(e);
    TaskError copy;
    Decode(Encode(error), &copy);
    return copy;
  };
  auto thrown = [](auto make) {
    try {
      make();
    } catch (...) {
      return std::current_exception();
    }
    return std::exception_ptr();
  };
  TaskError a = round_trip(thrown([] { throw std::invalid_argument("bad gain"); }));
  EXPECT_EQ(a.kind, TaskError::Kind::kInvalidArgument);
  EXPECT_THROW(a.Throw(), std::invalid_argument);
  TaskError b = round_trip(thrown([] { throw std::runtime_error("disk full"); }));
  try {
    b.Throw();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "disk full");
  }
  EXPECT_THROW(round_trip(thrown([] { throw Cancelled(); })).Throw(), Cancelled);
  EXPECT_THROW(round_trip(thrown([] { throw std::bad_alloc(); })).Throw(), std::bad_alloc);
  EXPECT_EQ(TaskError::From(nullptr).kind, TaskError::Kind::kNone);
}

TEST(TaskExecutor, ATaskListNeverCallsItsCodecsInOneProcess) {
  TaskList list;
  std::vector<int> out(10, 0);
  int codec_calls = 0;
  for (int i = 0; i < 10; ++i)
    list.Add("job", [&out, i] { out[static_cast<std::size_t>(i)] = i * i; }, [&](ByteCodec&) { ++codec_calls; });
  ThreadPoolExecutor executor;
  list.Run(executor, 3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(out[static_cast<std::size_t>(i)], i * i);
  EXPECT_EQ(codec_calls, 0);
  EXPECT_EQ(&ProcessExecutor(), &ProcessExecutor());
  EXPECT_EQ(ProcessExecutor().ranks(), 1);
}

}  // namespace
}  // namespace cleggtune
