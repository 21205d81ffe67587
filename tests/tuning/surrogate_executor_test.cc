// The surrogate's model work goes through the search's executor (issue 24
// item 5): refits, predicted-front solutions and prediction blocks are
// tasks with result codecs, so that under MPI each runs on one rank and its
// outputs travel. Here an executor plays the part of the other ranks: every
// result is written to bytes and read back into place, as a rank that did
// not run the task does, and the search must be the one of the thread pool.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/byte_codec.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/problem.h"

namespace cleggtune::tuning {
namespace {

class RoundTripExecutor final : public TaskExecutor {
 public:
  int rank() const override { return 0; }
  int ranks() const override { return 1; }
  void Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) override {
    ++runs_;
    inner_.Run(tasks, spec);
    bool coded = false;
    for (ExecutorTask& t : tasks) {
      ASSERT_TRUE(t.result) << "a task without a result codec would run on every rank";
      std::string bytes;
      ByteCodec out(&bytes);
      t.result(out);
      ByteCodec in{std::string_view(bytes)};
      t.result(in);  // read back into place: what a rank that did not run it holds
      std::string again;
      ByteCodec out2(&again);
      t.result(out2);
      EXPECT_EQ(again, bytes) << "a result codec that does not read what it writes";
      coded = true;
      bytes_ += bytes.size();
    }
    if (coded) ++coded_runs_;
  }
  std::vector<std::string> AllGather(std::string mine) override { return {std::move(mine)}; }
  long runs() const { return runs_; }
  long coded_runs() const { return coded_runs_; }
  std::size_t bytes() const { return bytes_; }

 private:
  ThreadPoolExecutor inner_;
  long runs_ = 0, coded_runs_ = 0;
  std::size_t bytes_ = 0;
};

FunctionProblem Zdt() {
  return FunctionProblem(3, {"f1", "f2", "c"}, [](const std::vector<double>& x) {
    const double g = 1.0 + 9.0 * (x[1] + x[2]) / 2.0;
    Evaluation e;
    e.metrics = {x[0], g * (1.0 - std::sqrt(x[0] / g)), x[1]};
    return e;
  });
}

FrontSearchOptions Options(TaskExecutor* executor) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.constraints = {MetricConstraint{"c", 0.8, std::nullopt}};
  o.search = SearchKind::kSurrogate;
  o.max_evaluations = 120;
  o.max_seconds = 600;  // an evaluation budget, never time
  o.threads = 2;
  o.executor = executor;
  return o;
}

TEST(SurrogateExecutor, TheModelsTasksTravelAndTheSearchIsTheThreadPools) {
  const FunctionProblem problem = Zdt();
  const FrontSearchResult plain = SearchFront(problem, Options(nullptr));
  RoundTripExecutor executor;
  const FrontSearchResult travelled = SearchFront(problem, Options(&executor));
  ASSERT_EQ(plain.archive.size(), travelled.archive.size());
  for (std::size_t i = 0; i < plain.archive.size(); ++i) {
    ASSERT_EQ(plain.archive[i].parameters, travelled.archive[i].parameters) << "entry " << i;
    ASSERT_EQ(plain.archive[i].subproblem, travelled.archive[i].subproblem) << "entry " << i;
  }
  EXPECT_EQ(plain.front, travelled.front);
  EXPECT_EQ(plain.queries, travelled.queries);
  // Each surrogate round runs its model's tasks (the predicted front's
  // solutions and the prediction blocks, the refits when due) through the
  // executor besides its evaluations: more than twice as many runs as rounds.
  EXPECT_GT(executor.runs(), 2 * travelled.rounds) << executor.runs() << " runs, " << travelled.rounds << " rounds";
  EXPECT_EQ(executor.coded_runs(), executor.runs());
  EXPECT_GT(executor.bytes(), 0u);
}

}  // namespace
}  // namespace cleggtune::tuning
