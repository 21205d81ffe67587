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
//       tests/bench/fronts/bench_clegg20.csv [E = 30000] [S = 32768] [threads = 2]
//
// The non-dominated union (some 10^4 points) is thinned before it is
// written: the point of least exclusive hypervolume contribution (on the
// union's normalisation, reference point 1.1, 1.1) is dropped, repeatedly,
// while the dropped contributions add up to at most 2e-5 of the union's
// hypervolume; the two extremes are kept. So the committed front is small
// and its hypervolume is the union's to 2e-5.
//   build/tests/bench/dense_front_bench --thin IN.csv OUT.csv   (thinning only)
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/tuning/design.h"
#include "front_quality.h"

using namespace cleggtune;
using namespace cleggtune::tuning;

namespace {

// Thins a front (rows sorted by objective 1, metrics[0..1] the objectives).
std::vector<bench::FrontRow> Thin(std::vector<bench::FrontRow> front, double tolerance = 2e-5) {
  std::vector<ObjectivePoint> points;
  for (const bench::FrontRow& r : front) points.push_back({r.metrics[0], r.metrics[1]});
  const Normalisation n = NormalisationOf(points);
  for (ObjectivePoint& p : points) p = n.Apply(p);
  const double r = 1.0 + kReferenceMargin;
  const double total = Hypervolume2D(points, {r, r});
  // A doubly linked list of the kept points and a set ordered by contribution.
  const std::size_t m = points.size();
  std::vector<std::size_t> prev(m), next(m);
  for (std::size_t i = 0; i < m; ++i) {
    prev[i] = i - 1;  // wraps for i = 0: never used (the ends are kept)
    next[i] = i + 1;
  }
  auto contribution = [&](std::size_t i) {
    // Sorted by f1 ascending, f2 descending: the box between the neighbours.
    return (points[next[i]][0] - points[i][0]) * (points[prev[i]][1] - points[i][1]);
  };
  std::set<std::pair<double, std::size_t>> order;
  for (std::size_t i = 1; i + 1 < m; ++i) order.insert({contribution(i), i});
  std::vector<bool> kept(m, true);
  double dropped = 0.0;
  while (!order.empty()) {
    const auto [c, i] = *order.begin();
    if (dropped + c > tolerance * total) break;
    dropped += c;
    order.erase(order.begin());
    kept[i] = false;
    const std::size_t a = prev[i], b = next[i];
    if (a > 0) order.erase({contribution(a), a});
    if (b + 1 < m) order.erase({contribution(b), b});
    next[a] = b;
    prev[b] = a;
    if (a > 0) order.insert({contribution(a), a});
    if (b + 1 < m) order.insert({contribution(b), b});
  }
  std::vector<bench::FrontRow> out;
  for (std::size_t i = 0; i < m; ++i) {
    if (kept[i]) out.push_back(std::move(front[i]));
  }
  std::fprintf(stderr, "thinned %zu -> %zu points, hypervolume lost %.2e of %.6f\n", m, out.size(), dropped, total);
  return out;
}

std::vector<bench::FrontRow> ReadRows(const std::string& path, std::string* header) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::getline(in, *header);
  std::vector<bench::FrontRow> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
    if (v.size() < 6) continue;
    bench::FrontRow r;
    r.parameters.assign(v.begin(), v.begin() + 4);
    r.metrics.assign(v.begin() + 4, v.end());
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--thin") {
    std::string header;
    const std::vector<bench::FrontRow> rows = ReadRows(argv[2], &header);
    bench::WriteReferenceFront(argv[3], header, Thin(rows));
    return 0;
  }
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s STUDY.yaml OUT.csv [evaluations] [sobol points] [threads]\n", argv[0]);
    return 2;
  }
  const long evaluations = argc > 3 ? std::atol(argv[3]) : 30000;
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
  std::fprintf(stderr, "%zu feasible evaluations, %zu on the dense front -> %s\n", rows.size(), front.size(), argv[2]);
  bench::WriteReferenceFront(argv[2], header, Thin(std::move(front)));
  return 0;
}
