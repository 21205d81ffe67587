// Shared by the front-quality programs (front_quality_bench.cc, dense_front_bench.cc):
// a benchmark study loaded as one tuning problem, and the reference-front CSV.
#pragma once

#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/common/number_format.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/pareto.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/tuning/tuning_study.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning::bench {

// The first controller of a study's `tune` list as a problem, with the
// recipe's search options (the configured gains as the initial point, as
// `cleggtune tune` does).
struct BenchProblem {
  TuningStudy study;
  std::unique_ptr<ClosedLoop> loop;
  std::unique_ptr<ClosedLoopProblem> problem;
  FrontSearchOptions options;
};

inline BenchProblem LoadBenchProblem(const std::string& path) {
  BenchProblem b;
  b.study = LoadTuningStudy(path);
  b.loop = std::make_unique<ClosedLoop>(b.study.study.scenario);
  for (const ControllerConfig& c : b.study.study.controllers) {
    if (c.name != b.study.tune.front()) continue;
    b.problem = std::make_unique<ClosedLoopProblem>(*b.loop, c, b.study.recipe.SearchSpaceFor(c));
  }
  if (!b.problem) throw std::runtime_error(path + ": no controller " + b.study.tune.front());
  b.options = b.study.recipe.SearchOptions();
  b.options.initial_points = {b.problem->ScaledOf(b.problem->base())};
  b.options.max_seconds = 1e6;  // budgets in evaluations only
  return b;
}

// Reference fronts: "lambda1,kD,delta,K_Cl,IAE,TVu,max_error" rows (objectives
// in the recipe's order), by objective 1 ascending.
struct FrontRow {
  std::vector<double> parameters;
  std::vector<double> metrics;  // objective 1, objective 2, then the constraints' metrics
};

inline void WriteReferenceFront(const std::string& path, const std::string& header,
                                const std::vector<FrontRow>& rows) {
  std::ostringstream out;
  out << header << "\n";
  for (const FrontRow& r : rows) {
    std::string line;
    for (double v : r.parameters) line += (line.empty() ? "" : ",") + ShortestRoundTrip(v);
    for (double v : r.metrics) line += "," + ShortestRoundTrip(v);
    out << line << "\n";
  }
  std::ofstream file(path, std::ios::binary);
  file << out.str();
  if (!file) throw std::runtime_error("cannot write " + path);
}

// The objective points (columns `objective1`, `objective2`) of a reference front.
inline std::vector<ObjectivePoint> ReadReferenceFront(const std::string& path, const std::string& objective1,
                                                      const std::string& objective2) {
  // The file is a plain CSV (gains, then metrics) written by WriteReferenceFront,
  // not a results front.csv (no rank column): read the two columns by name.
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(file, line);
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::stringstream in(text);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    return cells;
  };
  const std::vector<std::string> header = split(line);
  std::size_t c1 = header.size(), c2 = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == objective1) c1 = i;
    if (header[i] == objective2) c2 = i;
  }
  if (c1 == header.size() || c2 == header.size()) throw std::runtime_error(path + ": no column " + objective1 + " or " + objective2);
  std::vector<ObjectivePoint> points;
  while (std::getline(file, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    points.push_back({std::stod(cells.at(c1)), std::stod(cells.at(c2))});
  }
  return points;
}

// Hypervolume of `front` as a fraction of the reference front's, both on the
// reference front's normalisation (reference point 1.1, 1.1).
inline double HypervolumeFraction(const std::vector<ObjectivePoint>& front,
                                  const std::vector<ObjectivePoint>& reference) {
  const Normalisation n = NormalisationOf(reference);
  return NormalisedHypervolume(front, n).hypervolume / NormalisedHypervolume(reference, n).hypervolume;
}

}  // namespace cleggtune::tuning::bench
