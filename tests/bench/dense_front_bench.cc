// Computes the committed dense reference front of a benchmark study once,
// offline (tests/bench/fronts/<study>.csv, read by front_quality_bench.cc):
// the non-dominated union of the feasible evaluations of
//   - the classic front search (epsilon_constraint, seed 1) with a budget of E,
//   - the classic front search (tchebycheff, seed 2) with a budget of E,
//   - a Sobol sweep of S points of the gain box (seed 7),
// all on the study's scenario and constraints. Not a benchmark of speed.
//
//   cmake --build build --target dense_front_bench
//   build/tests/bench/dense_front_bench studies/bench_clegg20.yaml \
//       tests/bench/fronts/bench_clegg20.csv [E = 40000] [S = 32768] [threads = 2]
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "cleggtune/common/thread_pool.h"
#include "cleggtune/tuning/design.h"
#include "front_quality.h"

using namespace cleggtune;
using namespace cleggtune::tuning;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s STUDY.yaml OUT.csv [evaluations] [sobol points] [threads]\n", argv[0]);
    return 2;
  }
  const long evaluations = argc > 3 ? std::atol(argv[3]) : 40000;
  const int sobol = argc > 4 ? std::atoi(argv[4]) : 32768;
  const int threads = argc > 5 ? std::atoi(argv[5]) : 2;
  bench::BenchProblem b = bench::LoadBenchProblem(argv[1]);
  const ClosedLoopProblem& problem = *b.problem;
  const auto names = problem.MetricNames();
  auto index = [&](const std::string& m) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == m) return i;
    throw std::runtime_error("no metric " + m);
  };
  std::vector<std::size_t> columns = {index(b.options.objectives[0]), index(b.options.objectives[1])};
  std::string header = "lambda1,kD,delta,K_Cl," + b.options.objectives[0] + "," + b.options.objectives[1];
  for (const MetricConstraint& c : b.options.constraints) {
    columns.push_back(index(c.metric));
    header += "," + c.metric;
  }
  auto feasible = [&](const Evaluation& e) {
    if (!e.completed) return false;
    for (const MetricConstraint& c : b.options.constraints) {
      const double v = e.metrics[index(c.metric)];
      if (c.max && !(v <= *c.max)) return false;
      if (c.min && !(v >= *c.min)) return false;
    }
    return true;
  };

  std::vector<bench::FrontRow> rows;
  auto add = [&](const std::vector<double>& parameters, const Evaluation& e) {
    if (!feasible(e)) return;
    bench::FrontRow r;
    r.parameters = parameters;
    for (std::size_t c : columns) r.metrics.push_back(e.metrics[c]);
    rows.push_back(std::move(r));
  };
  for (int run = 0; run < 2; ++run) {
    FrontSearchOptions o = b.options;
    o.search = SearchKind::kClassic;
    o.method = run == 0 ? FrontMethod::kEpsilonConstraint : FrontMethod::kTchebycheff;
    o.seed = static_cast<std::uint64_t>(run + 1);
    o.max_evaluations = evaluations;
    o.threads = threads;
    const FrontSearchResult r = SearchFront(problem, o);
    for (const ArchiveEntry& e : r.archive) add(e.parameters, e.evaluation);
    std::fprintf(stderr, "%s: %zu evaluations, %zu front points, %.0f s\n", ToString(o.method), r.archive.size(),
                 r.front.size(), r.wall_ms / 1000);
  }
  const auto design = SobolDesign(sobol, problem.Dimension(), 7);
  std::vector<Evaluation> sweep(design.size());
  ParallelFor(design.size(), threads, [&](std::size_t i) { sweep[i] = problem.Evaluate(design[i]); });
  for (std::size_t i = 0; i < design.size(); ++i) add(problem.Parameters(design[i]), sweep[i]);

  std::vector<ObjectivePoint> points;
  for (const bench::FrontRow& r : rows) points.push_back({r.metrics[0], r.metrics[1]});
  std::vector<bench::FrontRow> front;
  for (std::size_t k : NonDominatedIndices(points)) front.push_back(rows[k]);
  bench::WriteReferenceFront(argv[2], header, front);
  std::fprintf(stderr, "%zu feasible evaluations, %zu on the dense front -> %s\n", rows.size(), front.size(), argv[2]);
  return 0;
}
