// Front quality per evaluation (a benchmark, not a test; the table goes to
// docs/tuning.md): the front search on each benchmark study at budgets of
// 150, 300, 600 and 1500 evaluations, seeds 1-3, with the surrogate search
// and the classic schedule; the hypervolume of each front as a fraction of
// the committed dense reference front's (tests/bench/fronts/<study>.csv,
// made by dense_front_bench.cc), both on the dense front's normalisation
// (reference point 1.1, 1.1). Prints one Google Benchmark line per run
// (counters hv_fraction, evaluations, surrogate_ms) and then the table.
//
//   cmake --build build --target front_quality_bench
//   build/tests/bench/front_quality_bench [--benchmark_filter=clegg20/surrogate]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "front_quality.h"

namespace cleggtune::tuning::bench {
namespace {

const std::string kSource = CLEGGTUNE_SOURCE_DIR;
const std::vector<std::string> kStudies = {"bench_clegg20", "bench_compensated20"};
const std::vector<long> kBudgets = {150, 300, 600, 1500};
const std::vector<int> kSeeds = {1, 2, 3};
const std::vector<SearchKind> kKinds = {SearchKind::kSurrogate, SearchKind::kClassic};

struct Outcome {
  double fraction = 0.0;
  double wall_s = 0.0;
  double surrogate_s = 0.0;
  int rounds = 0;
};
// (study, kind, budget, seed) -> outcome
std::map<std::tuple<std::string, std::string, long, int>, Outcome> outcomes;

const BenchProblem& Problem(const std::string& study) {
  static std::map<std::string, BenchProblem> problems;
  auto it = problems.find(study);
  if (it == problems.end()) it = problems.emplace(study, LoadBenchProblem(kSource + "/studies/" + study + ".yaml")).first;
  return it->second;
}

const std::vector<ObjectivePoint>& Reference(const std::string& study) {
  static std::map<std::string, std::vector<ObjectivePoint>> fronts;
  auto it = fronts.find(study);
  if (it == fronts.end()) {
    const BenchProblem& b = Problem(study);
    it = fronts.emplace(study, ReadReferenceFront(kSource + "/tests/bench/fronts/" + study + ".csv",
                                                  b.options.objectives[0], b.options.objectives[1])).first;
  }
  return it->second;
}

void Run(benchmark::State& state, const std::string& study, SearchKind kind, long budget, int seed) {
  const BenchProblem& b = Problem(study);
  FrontSearchOptions o = b.options;
  o.search = kind;
  o.max_evaluations = budget;
  o.seed = static_cast<std::uint64_t>(seed);
  o.threads = 2;
  FrontSearchResult r;
  for (auto _ : state) r = SearchFront(*b.problem, o);
  Outcome out;
  out.fraction = HypervolumeFraction(FrontPoints(r), Reference(study));
  out.wall_s = r.wall_ms / 1000.0;
  out.surrogate_s = r.surrogate_ms / 1000.0;
  out.rounds = r.rounds;
  outcomes[{study, ToString(kind), budget, seed}] = out;
  state.counters["hv_fraction"] = out.fraction;
  state.counters["evaluations"] = static_cast<double>(r.archive.size());
  state.counters["front_points"] = static_cast<double>(r.front.size());
  state.counters["rounds"] = r.rounds;
  state.counters["surrogate_s"] = out.surrogate_s;
}

void PrintTable() {
  std::printf("\nHypervolume as a fraction of the dense front's (seeds 1 / 2 / 3, mean); wall s (surrogate s) of seed 1\n");
  for (const std::string& study : kStudies) {
    std::printf("\n%s\n| budget |", study.c_str());
    for (SearchKind k : kKinds) std::printf(" %s | mean | wall s (model s) |", ToString(k));
    std::printf("\n|---|");
    for (std::size_t k = 0; k < kKinds.size(); ++k) std::printf("---|---|---|");
    std::printf("\n");
    for (long budget : kBudgets) {
      bool any = false;
      std::string line = "| " + std::to_string(budget) + " |";
      for (SearchKind k : kKinds) {
        double sum = 0.0;
        int n = 0;
        std::string seeds;
        for (int seed : kSeeds) {
          const auto it = outcomes.find({study, ToString(k), budget, seed});
          char cell[32];
          if (it == outcomes.end()) {
            std::snprintf(cell, sizeof cell, "-");
          } else {
            std::snprintf(cell, sizeof cell, "%.4f", it->second.fraction);
            sum += it->second.fraction;
            ++n;
          }
          seeds += (seeds.empty() ? "" : " / ") + std::string(cell);
        }
        char tail[96];
        const auto first = outcomes.find({study, ToString(k), budget, kSeeds.front()});
        if (n > 0 && first != outcomes.end())
          std::snprintf(tail, sizeof tail, " %.4f | %.1f (%.1f) |", sum / n, first->second.wall_s, first->second.surrogate_s);
        else
          std::snprintf(tail, sizeof tail, " - | - |");
        line += " " + seeds + " |" + tail;
        any = any || n > 0;
      }
      if (any) std::printf("%s\n", line.c_str());
    }
  }
}

}  // namespace
}  // namespace cleggtune::tuning::bench

int main(int argc, char** argv) {
  using namespace cleggtune::tuning;
  using namespace cleggtune::tuning::bench;
  for (const std::string& study : kStudies) {
    for (SearchKind kind : kKinds) {
      for (long budget : kBudgets) {
        for (int seed : kSeeds) {
          const std::string name = study.substr(6) + "/" + ToString(kind) + "/" + std::to_string(budget) + "/seed:" +
                                   std::to_string(seed);
          benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& s) { Run(s, study, kind, budget, seed); })
              ->Iterations(1)
              ->Unit(benchmark::kSecond)
              ->UseRealTime();
        }
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  PrintTable();
  return 0;
}
