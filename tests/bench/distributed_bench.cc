// What limits a distributed study (a benchmark, not a test; the numbers go
// to docs/distributed.md): the CI study (studies/pareto_ci.yaml, both
// controllers, the recipe's 500 evaluations each; classic or surrogate
// search), a robust study (studies/robust_paper.yaml cut to 160 evaluations
// per controller) and the paper's reproduction (studies/paper.yaml) run in one
// process on one thread through a timing TaskExecutor, which splits the
// run's CPU time (and its wall time: *_wall counters) into
//   work      the rounds' tasks (what the ranks share),
//   serial    everything else, which every rank does itself: building the
//             rounds, merging their results, the surrogate's models, the
//             configured gains' runs;
// and records each round's longest task (a round cannot end before it).
// CPU time (one thread does everything) does not depend on how much of a
// shared machine the run gets; wall time does. Counters: cpu_s, work_s,
// serial_s, serial_fraction, critical_s (sum over rounds of the longest
// task), rounds, tasks, wall_s, serial_fraction_wall, and two estimates of
// the speed-up on P single-threaded ranks (from CPU time):
//   amdahl_P  = 1 / (s + (1 - s) / P)                (s = serial_fraction)
//   rounds_P  = wall / (serial + sum_r max(longest_r, work_r / P))
// the second also counting that a round with fewer tasks than ranks, or one
// long task, leaves ranks idle.
//
//   cmake --build build --target distributed_bench && build/tests/bench/distributed_bench
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "cleggtune/exec/task_executor.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/report/reproduce.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {
namespace {

const std::string kSource = CLEGGTUNE_SOURCE_DIR;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// CPU time of the calling thread (s): with one thread, the tasks and
// everything between them run on it.
double ThreadCpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

class TimingExecutor final : public TaskExecutor {
 public:
  struct Round {
    double work = 0.0, longest = 0.0;
    std::size_t tasks = 0;
  };
  int rank() const override { return 0; }
  int ranks() const override { return 1; }
  void Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) override {
    const Clock::time_point t0 = Clock::now();
    std::vector<double> took(tasks.size(), 0.0);
    std::vector<ExecutorTask> timed = tasks;
    for (std::size_t i = 0; i < timed.size(); ++i) {
      timed[i].run = [&tasks, &took, &took_wall = took_wall_, i](TaskContext& context) {
        const double a = ThreadCpu();
        const Clock::time_point w = Clock::now();
        tasks[i].run(context);
        took[i] = ThreadCpu() - a;
        took_wall += Seconds(w, Clock::now());
      };
    }
    RunSpec one = spec;
    one.threads = 1;
    inner_.Run(timed, one);
    in_run_ += Seconds(t0, Clock::now());
    Round r;
    r.tasks = tasks.size();
    for (double t : took) {
      r.work += t;
      r.longest = std::max(r.longest, t);
    }
    rounds_.push_back(r);
  }
  std::vector<std::string> AllGather(std::string mine) override { return {std::move(mine)}; }

  double in_run() const { return in_run_; }
  double work_wall() const { return took_wall_; }
  const std::vector<Round>& rounds() const { return rounds_; }

 private:
  ThreadPoolExecutor inner_;
  double in_run_ = 0.0;
  double took_wall_ = 0.0;
  std::vector<Round> rounds_;
};

void Report(benchmark::State& state, const TimingExecutor& timing, double cpu, double wall) {
  double work = 0.0, critical = 0.0;
  std::size_t tasks = 0;
  for (const auto& r : timing.rounds()) {
    work += r.work;
    critical += r.longest;
    tasks += r.tasks;
  }
  const double serial = cpu - work;
  const double s = serial / cpu;
  state.counters["cpu_s"] = cpu;
  state.counters["work_s"] = work;
  state.counters["serial_s"] = serial;
  state.counters["serial_fraction"] = s;
  state.counters["critical_s"] = critical;
  state.counters["rounds"] = static_cast<double>(timing.rounds().size());
  state.counters["tasks"] = static_cast<double>(tasks);
  state.counters["wall_s"] = wall;
  state.counters["serial_fraction_wall"] = (wall - timing.work_wall()) / wall;
  for (int p : {2, 8, 64}) {
    double t = serial;
    for (const auto& r : timing.rounds()) t += std::max(r.longest, r.work / p);
    state.counters["amdahl_" + std::to_string(p)] = 1.0 / (s + (1.0 - s) / p);
    state.counters["rounds_" + std::to_string(p)] = cpu / t;
  }
}

// Argument: 0 the CI recipe's classic search, 1 its surrogate search, 2 the
// robust study studies/robust_paper.yaml (16 plant samples per candidate,
// the surrogate search, and its nominal front) cut to kRobustEvaluations
// evaluations per controller.
constexpr long kRobustEvaluations = 160;

void BM_TuneSerialFraction(benchmark::State& state) {
  const bool robust = state.range(0) == 2;
  TuningStudy study = LoadTuningStudy(kSource + (robust ? "/studies/robust_paper.yaml" : "/studies/pareto_ci.yaml"));
  if (state.range(0) == 1) study.recipe.search = SearchKind::kSurrogate;
  for (auto _ : state) {
    TimingExecutor timing;
    TuneOptions options;
    options.threads = 1;
    options.executor = &timing;
    options.max_seconds = 3600;
    if (robust) options.max_evaluations = kRobustEvaluations;
    const Clock::time_point t0 = Clock::now();
    const double c0 = ThreadCpu();
    const TuningStudyResult result = RunTuning(study, options, TuningSession{});
    Report(state, timing, ThreadCpu() - c0, Seconds(t0, Clock::now()));
    double evaluations = 0;
    for (const auto& c : result.controllers) evaluations += static_cast<double>(c.search.archive.size());
    state.counters["evaluations"] = evaluations;
  }
}
BENCHMARK(BM_TuneSerialFraction)->Arg(0)->Arg(1)->Arg(2)->ArgName("study")->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// The paper's reproduction (studies/paper.yaml, as `cleggtune reproduce
// --no-figures`): one round of every run, then the summaries.
void BM_ReproduceSerialFraction(benchmark::State& state) {
  ReproduceStudy rs = LoadReproduceStudy(kSource + "/studies/paper.yaml");
  rs.options.threads = 1;
  for (auto _ : state) {
    TimingExecutor timing;
    const Clock::time_point t0 = Clock::now();
    const double c0 = ThreadCpu();
    const Reproduction rep = RunReproduction(rs.study, rs.options, {}, &timing);
    Report(state, timing, ThreadCpu() - c0, Seconds(t0, Clock::now()));
    state.counters["runs"] = static_cast<double>(rep.runs);
  }
}
BENCHMARK(BM_ReproduceSerialFraction)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace cleggtune::tuning
