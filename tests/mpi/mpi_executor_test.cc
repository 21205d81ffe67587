// The MPI task executor, on three ranks of this very program: the test
// below launches `mpirun -n 3` of this binary with CLEGGTUNE_MPI_WORLD set,
// which runs MpiWorld.Protocol on every rank. Each rank checks that every
// task ran once and its result reached every rank bit for bit, that tasks
// were spread over the ranks, that records reach the root only, that a
// task's exception is rethrown everywhere as the same kind and message,
// that the collectives agree, that a stop asked by the root and a Ctrl-C on
// one rank reach all, and that a rank whose program ends while the root
// waits for it makes the root's wait fail (no hang) and every rank exit
// with the root's code.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/exec/mpi_session.h"
#include "cleggtune/exec/task_executor.h"
#include "test_util/cli_runner.h"
#include "mpi/mpi_util.h"

namespace cleggtune {
namespace {
namespace fs = std::filesystem;

void Sleep(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// A marker file that the ranks share: in the directory the launching test
// made (CLEGGTUNE_MPI_MARKERS), so that one rank can wait for what another did.
fs::path Marker(const std::string& name) {
  const char* dir = std::getenv("CLEGGTUNE_MPI_MARKERS");
  return fs::path(dir ? dir : ".") / name;
}

// Waits until marker `name` exists, at most `seconds` (a hang guard, not a
// timing assumption).
void WaitForFile(const std::string& name, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(Marker(name)) &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds)
    Sleep(2);
}

TEST(MpiExecutor, ThreeRanksOfThisProgramPassTheProtocolChecks) {
  const std::string why = testing_util::MpiUnavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-mpi-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const testing_util::Output o = testing_util::RunCommand(
      "CLEGGTUNE_MPI_WORLD=1 CLEGGTUNE_MPI_MARKERS='" + dir.string() + "' " + testing_util::Mpirun(3) +
          " -x CLEGGTUNE_MPI_WORLD -x CLEGGTUNE_MPI_MARKERS /proc/" +
          std::to_string(getpid()) + "/exe --gtest_filter=MpiWorld.Protocol --gtest_color=no",
      dir);
  fs::remove_all(dir);
  // Rank 0's report (the others' output goes to /dev/null); any rank's
  // failure makes mpirun's exit code non-zero.
  EXPECT_EQ(o.code, 0) << o.out << o.err;
  EXPECT_NE(o.out.find("[  PASSED  ] 1 test"), std::string::npos) << o.out << o.err;
}

TEST(MpiWorld, Protocol) {
  if (!std::getenv("CLEGGTUNE_MPI_WORLD")) GTEST_SKIP() << "runs on the ranks of MpiExecutor's mpirun";
  std::unique_ptr<DistributedSession> session = DistributedSession::Start(nullptr, nullptr);
  ASSERT_TRUE(session);
  ASSERT_EQ(session->ranks(), 3);
  TaskExecutor& ex = session->executor();
  const int me = ex.rank();
  EXPECT_EQ(ex.ranks(), 3);

  // 1. Every task once, its result on every rank, spread over the ranks
  // (each task takes 5 ms, so the root's two threads cannot take them all),
  // records to the root only.
  {
    const std::size_t n = 60;
    std::vector<double> value(n, -1.0);
    std::vector<int> where(n, -1);
    std::vector<ExecutorTask> tasks(n);
    for (std::size_t i = 0; i < n; ++i) {
      tasks[i].cost = static_cast<double>(i % 5);
      tasks[i].run = [&, i](TaskContext& context) {
        // The root's tasks wait (once, with a hang guard) until another
        // rank has run one, so that a loaded machine, where ranks 1 and 2
        // start late, cannot leave every task to the root.
        if (me == 0) WaitForFile("ran_on_another_rank", 60);
        if (me != 0) std::ofstream(Marker("ran_on_another_rank")) << me;
        Sleep(5);
        value[i] = std::sqrt(static_cast<double>(i)) / 3.0;
        where[i] = me;
        context.Emit("task " + std::to_string(i));
      };
      tasks[i].result = [&, i](ByteCodec& c) { CodeAll(c, value[i], where[i]); };
    }
    std::multiset<std::string> records;
    std::vector<std::size_t> done;
    RunSpec spec;
    spec.threads = 2;
    spec.on_record = [&](const std::string& r) {
      records.insert(r);
      return true;
    };
    spec.on_done = [&](std::size_t finished, std::size_t total) {
      EXPECT_EQ(total, n);
      done.push_back(finished);
    };
    ex.Run(tasks, spec);
    std::set<int> ranks_used;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(value[i], std::sqrt(static_cast<double>(i)) / 3.0) << i;
      EXPECT_GE(where[i], 0);
      EXPECT_LT(where[i], 3);
      ranks_used.insert(where[i]);
    }
    EXPECT_GE(ranks_used.size(), 2u);
    if (me == 0) {
      EXPECT_EQ(records.size(), n);
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(records.count("task " + std::to_string(i)), 1u) << i;
      ASSERT_EQ(done.size(), n);
      EXPECT_EQ(done.back(), n);
    } else {
      EXPECT_TRUE(records.empty());
      EXPECT_TRUE(done.empty());
    }
  }

  // 2. A task's exception, on whichever rank it ran, on every rank.
  {
    std::vector<ExecutorTask> tasks(12);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      tasks[i].run = [i](TaskContext&) {
        Sleep(3);
        if (i == 7) throw std::invalid_argument("task seven failed");
      };
      tasks[i].result = [](ByteCodec&) {};
    }
    RunSpec spec;
    spec.threads = 1;
    try {
      ex.Run(tasks, spec);
      ADD_FAILURE() << "rank " << me << ": expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(), "task seven failed");
    }
  }

  // 3. The collectives.
  EXPECT_EQ(ex.AllGather(std::to_string(me * 10)), (std::vector<std::string>{"0", "10", "20"}));
  EXPECT_TRUE(ex.AnyRank(me == 2));
  EXPECT_FALSE(ex.AnyRank(false));
  std::string text = me == 0 ? "from the root" : "stale";
  ex.Broadcast(&text);
  EXPECT_EQ(text, "from the root");

  // 4. The root's on_record refuses the 10th record: every task, on every
  // rank, then sees StopRequested.
  {
    const std::size_t n = 9;
    std::vector<int> saw_stop(n, 0);
    std::vector<ExecutorTask> tasks(n);
    for (std::size_t i = 0; i < n; ++i) {
      tasks[i].run = [&, i](TaskContext& context) {
        for (int k = 0; k < 400; ++k) {
          if (context.StopRequested()) {
            saw_stop[i] = 1;
            return;
          }
          context.Emit("r");
          Sleep(5);
        }
      };
      tasks[i].result = [&, i](ByteCodec& c) { Code(c, saw_stop[i]); };
    }
    int records = 0;
    RunSpec spec;
    spec.threads = 2;
    spec.on_record = [&](const std::string&) { return ++records < 10; };
    ex.Run(tasks, spec);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(saw_stop[i], 1) << "task " << i;
    if (me == 0) {
      EXPECT_LT(records, 400);
    }
  }

  // 5. Ctrl-C on rank 2 only (its tasks set the flag): the task list stops
  // on every rank, with Cancelled, and the flag is set everywhere.
  {
    std::vector<ExecutorTask> tasks(30);
    for (auto& t : tasks) {
      t.run = [me](TaskContext&) {
        if (me == 2) RequestCancellation();
        Sleep(20);
      };
      t.result = [](ByteCodec&) {};
    }
    RunSpec spec;
    spec.threads = 1;
    spec.stop_on_cancel = true;
    EXPECT_THROW(ex.Run(tasks, spec), Cancelled);
    EXPECT_TRUE(CancellationRequested());
    ex.AllGather("");
    ResetCancellation();
    ex.AllGather("");
  }

  // 6. Rank 2's program ends (exit code 3) while the root and rank 1 enter a
  // round: the root's Run fails naming rank 2, the root ends the run with
  // exit code 5, rank 1's Run reports that the root ended it, and all three
  // exit with the root's code.
  int code = -1;
  if (me == 2) {
    std::ofstream(Marker("rank2_finishing")) << "boom";
    code = session->Finish(3, "boom");
  } else {
    std::vector<ExecutorTask> tasks(50);
    for (auto& t : tasks) {
      t.run = [](TaskContext&) { Sleep(10); };
      t.result = [](ByteCodec&) {};
    }
    RunSpec spec;
    spec.threads = 1;
    if (me == 0) {
      // Rank 2's message is there first: it is sent right after the marker.
      WaitForFile("rank2_finishing", 60);
      Sleep(300);
      try {
        ex.Run(tasks, spec);
        ADD_FAILURE() << "expected RankLost";
      } catch (const RankLost& e) {
        EXPECT_NE(std::string(e.what()).find("rank 2 ended its program (exit code 3: boom)"), std::string::npos)
            << e.what();
      }
      code = session->Finish(5, "");
    } else {
      try {
        ex.Run(tasks, spec);
        ADD_FAILURE() << "expected RootEnded";
      } catch (const RootEnded& e) {
        EXPECT_EQ(e.exit_code(), 5);
      }
      code = session->Finish(1, "root ended");
    }
  }
  EXPECT_EQ(code, 5) << "rank " << me;
}

}  // namespace
}  // namespace cleggtune
