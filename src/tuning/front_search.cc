#include "cleggtune/tuning/front_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cleggtune/common/number_format.h"
#include "tuning/front_rounds.h"
#include "tuning/front_strategy.h"

namespace cleggtune::tuning {

const char* ToString(FrontMethod method) {
  return method == FrontMethod::kEpsilonConstraint ? "epsilon_constraint" : "tchebycheff";
}

bool ParseFrontMethod(const std::string& name, FrontMethod* method) {
  if (name == "epsilon_constraint") *method = FrontMethod::kEpsilonConstraint;
  else if (name == "tchebycheff") *method = FrontMethod::kTchebycheff;
  else return false;
  return true;
}


const char* ToString(SearchStatus status) {
  switch (status) {
    case SearchStatus::kCompleted: return "completed";
    case SearchStatus::kTimeLimit: return "time_limit";
    case SearchStatus::kInterrupted: return "interrupted";
  }
  return "?";
}

bool FrontSearchOptions::IsValid(const Problem& problem, std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  const std::vector<std::string> names = problem.MetricNames();
  auto known = [&](const std::string& m) { return std::find(names.begin(), names.end(), m) != names.end(); };
  for (const std::string& o : objectives) {
    if (!known(o)) return fail("unknown objective metric '" + o + "'");
  }
  if (objectives[0] == objectives[1]) return fail("the two objectives must differ, both are '" + objectives[0] + "'");
  for (const MetricConstraint& c : constraints) {
    if (!known(c.metric)) return fail("unknown constraint metric '" + c.metric + "'");
    if (!c.max && !c.min) return fail("constraint on '" + c.metric + "' has neither max nor min");
    if (c.max && c.min && !(*c.min <= *c.max)) return fail("constraint on '" + c.metric + "' has min > max");
  }
  if (problem.Dimension() < 1) return fail("the problem has no searched coordinate");
  if (points < 2) return fail("points must be >= 2");
  if (max_evaluations <= 0) return fail("max_evaluations must be > 0");
  if (!(max_seconds > 0)) return fail("max_seconds must be > 0");
  if (starts < 1) return fail("starts must be >= 1");
  if (threads < 0) return fail("threads must be >= 0");
  for (const auto& x : initial_points) {
    if (static_cast<int>(x.size()) != problem.Dimension())
      return fail("an initial point has " + std::to_string(x.size()) + " coordinates, the problem " +
                  std::to_string(problem.Dimension()));
  }
  return true;
}

EvaluationLimits LimitsOf(const FrontSearchOptions& options, const Problem& problem) {
  const std::vector<std::string> names = problem.MetricNames();
  EvaluationLimits limits;
  limits.early_stop = options.early_stop;
  for (const MetricConstraint& c : options.constraints) {
    if (!c.max) continue;
    const auto it = std::find(names.begin(), names.end(), c.metric);
    if (it == names.end()) continue;  // IsValid names it
    limits.max_bounds.push_back({static_cast<int>(it - names.begin()), *c.max});
  }
  return limits;
}

std::vector<std::string> MaxBoundLabels(const std::vector<MetricConstraint>& constraints) {
  std::vector<std::string> labels;
  for (const MetricConstraint& c : constraints) {
    if (c.max) labels.push_back(c.metric + "<=" + ShortestRoundTrip(*c.max));
  }
  return labels;
}

double FailureProgress(const Evaluation& e) {
  double p = e.completed ? std::numeric_limits<double>::infinity() : e.progress;
  for (double x : e.exceeded) {
    if (!std::isnan(x)) p = std::min(p, x);
  }
  return p;
}

std::vector<ObjectivePoint> FrontPoints(const FrontSearchResult& result) {
  std::vector<ObjectivePoint> points;
  for (std::size_t i : result.front) points.push_back(result.archive[i].objectives);
  return points;
}

FrontSearchResult SearchFront(const Problem& problem, const FrontSearchOptions& options,
                              EvaluationCache* cache, const FrontSearchCallbacks& callbacks) {
  internal::SearchRounds rounds(problem, options, cache, callbacks);
  const internal::FrontStrategyEntry* strategy = internal::FindFrontStrategy(ToString(options.search));
  if (!strategy) throw std::invalid_argument(std::string("front search: unknown search '") + ToString(options.search) + "'");
  const internal::StrategyOutcome outcome = strategy->make()->Run(rounds);
  return rounds.Finish(outcome.message, outcome.surrogate_ms);
}

}  // namespace cleggtune::tuning
