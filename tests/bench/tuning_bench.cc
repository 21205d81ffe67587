// Tuning performance (a benchmark, not a test; numbers go to docs/tuning.md):
//   BM_Evaluations/threads:T/adams:A  closed-loop evaluations per second of
//                              the paper scenario (40 s; erk, or CVODE adams
//                              when A = 1) on T threads
//   BM_FrontSearchAnalytic     the search machinery alone (analytic problem)
//   BM_ParetoPaperStudy        wall time of studies/pareto_paper.yaml (both
//                              controllers, recipe budget, 2 threads)
//
//   cmake --build build --target tuning_bench && build/tests/bench/tuning_bench
#include <benchmark/benchmark.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/design.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/app/tune_workflow.h"

namespace cleggtune::tuning {
namespace {

const std::string kSource = CLEGGTUNE_SOURCE_DIR;

// Gains spread over SPEC §7's box, as a search visits them (some diverge).
// Second argument: 0 = the study's integrator (erk), 1 = CVODE adams (the
// code default, rtol 1e-8).
void BM_Evaluations(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  StudyConfig study = LoadStudyConfig(kSource + "/studies/paper.yaml");
  if (state.range(1) == 1) study.scenario.simulation.integrator.method = IntegratorMethod::kAdams;
  const ClosedLoop loop(study.scenario);
  const TuningRecipe recipe;
  const ControllerConfig clegg = study.controllers[1];
  const ClosedLoopProblem problem(loop, clegg, recipe.SearchSpaceFor(clegg));
  const auto design = SobolDesign(64, problem.Dimension(), 1);
  long evaluations = 0;
  for (auto _ : state) {
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i = next++; i < design.size(); i = next++) benchmark::DoNotOptimize(problem.Evaluate(design[i]));
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    evaluations += static_cast<long>(design.size());
  }
  state.SetItemsProcessed(evaluations);
  state.counters["evaluations_per_s"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Evaluations)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "adams"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_FrontSearchAnalytic(benchmark::State& state) {
  const FunctionProblem problem(4, {"f1", "f2"}, [](const std::vector<double>& x) {
    const double g = 1.0 + 3.0 * (x[1] + x[2] + x[3]);
    Evaluation e;
    e.metrics = {x[0], g * (1.0 - std::sqrt(x[0] / g))};
    return e;
  });
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.search = SearchKind::kClassic;  // the surrogate's cost: front_quality_bench
  o.max_evaluations = 3000;
  o.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(SearchFront(problem, o));
  state.SetItemsProcessed(state.iterations() * o.max_evaluations);
}
BENCHMARK(BM_FrontSearchAnalytic)->Unit(benchmark::kMillisecond);

void BM_ParetoPaperStudy(benchmark::State& state) {
  const TuningStudy study = LoadTuningStudy(kSource + "/studies/pareto_paper.yaml");
  const std::string out = (std::filesystem::temp_directory_path() / "cleggtune-bench-pareto_paper").string();
  TuneOptions options;
  options.out_dir = out;
  options.threads = 2;
  options.draw_figure = false;
  TuningStudyResult result;
  for (auto _ : state) result = RunTuningStudy(study, options);
  std::filesystem::remove_all(out);
  for (const ControllerTuning& c : result.controllers) {
    state.counters[c.configured.name + "_s"] = c.wall_ms / 1000.0;
    state.counters[c.configured.name + "_hv_common"] = c.common_hypervolume;
    state.counters[c.configured.name + "_evaluations"] = static_cast<double>(c.search.archive.size());
  }
}
BENCHMARK(BM_ParetoPaperStudy)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace cleggtune::tuning
