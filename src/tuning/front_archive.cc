#include "tuning/front_archive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace cleggtune::tuning::internal {

ArchiveEntry FrontArchive::MakeEntry(const std::vector<double>& x, std::vector<double> parameters,
                                     const Evaluation& e) const {
  ArchiveEntry a;
  a.x = x;
  a.parameters = std::move(parameters);
  a.evaluation = e;
  const auto metric = [&](int i) {
    return static_cast<std::size_t>(i) < e.metrics.size() ? e.metrics[static_cast<std::size_t>(i)]
                                                          : std::numeric_limits<double>::quiet_NaN();
  };
  a.objectives = {metric(objectives_[0]), metric(objectives_[1])};
  if (std::isfinite(FailureProgress(e)) || !std::isfinite(a.objectives[0]) || !std::isfinite(a.objectives[1])) {
    a.violation = std::numeric_limits<double>::infinity();
    a.feasible = false;
    return a;
  }
  double violation = 0.0;
  for (const Bound& b : bounds_) {
    const double v = metric(b.metric);
    if (!std::isfinite(v)) {
      violation = std::numeric_limits<double>::infinity();
      break;
    }
    violation += std::max(0.0, b.sign * (v - b.bound) / b.scale);
  }
  a.violation = violation;
  a.feasible = violation == 0.0;
  return a;
}

bool FrontArchive::Add(EvaluationCache::Key key, ArchiveEntry entry) {
  if (!index_.emplace(std::move(key), entries_.size()).second) return false;
  entries_.push_back(std::move(entry));
  return true;
}

std::vector<std::size_t> FrontArchive::Front() const {
  std::vector<ObjectivePoint> points;
  std::vector<std::size_t> feasible;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (!entries_[i].feasible) continue;
    feasible.push_back(i);
    points.push_back(entries_[i].objectives);
  }
  std::vector<std::size_t> front;
  for (std::size_t k : NonDominatedIndices(points)) front.push_back(feasible[k]);
  return front;
}

Normalisation FrontArchive::SearchNormalisation() const {
  const std::vector<std::size_t> front = Front();
  if (front.size() >= 2) {
    Normalisation n;
    n.ideal = {entries_[front.front()].objectives[0], entries_[front.back()].objectives[1]};
    n.nadir = {entries_[front.back()].objectives[0], entries_[front.front()].objectives[1]};
    return n;
  }
  // Too few feasible points for a front: the range of what completed.
  Normalisation n;
  bool any = false;
  for (const ArchiveEntry& e : entries_) {
    if (!std::isfinite(e.violation)) continue;
    if (!e.feasible && front.size() == 1) continue;
    for (int i = 0; i < 2; ++i) {
      n.ideal[i] = any ? std::min(n.ideal[i], e.objectives[i]) : e.objectives[i];
      n.nadir[i] = any ? std::max(n.nadir[i], e.objectives[i]) : e.objectives[i];
    }
    any = true;
  }
  if (!any) return Normalisation{};
  return n;
}

}  // namespace cleggtune::tuning::internal
