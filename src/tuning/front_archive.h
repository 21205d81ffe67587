// Private: the archive of a front search (front_search.h): every distinct
// evaluation in the order the rounds merged it, with its feasibility and
// objective point decided here (never taken from NLopt), and the current
// Pareto front and normalisation computed from it.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <vector>

#include "cleggtune/tuning/evaluation_cache.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/pareto.h"

namespace cleggtune::tuning::internal {

// One bound of a constraint: g = sign (value - bound) / scale <= 0.
struct Bound {
  int metric = 0;
  double bound = 0.0;
  double sign = 1.0;  // +1 for max, -1 for min
  double scale = 1.0;
};

class FrontArchive {
 public:
  // `objectives`: the two objectives' indices in Problem::MetricNames();
  // `bounds`: every min and max of the constraints.
  FrontArchive(std::array<int, 2> objectives, std::vector<Bound> bounds)
      : objectives_(objectives), bounds_(std::move(bounds)) {}

  // The entry of evaluation `e` of x (parameters = Problem::Parameters(x)):
  // objectives, violation and feasibility. Does not add it.
  ArchiveEntry MakeEntry(const std::vector<double>& x, std::vector<double> parameters, const Evaluation& e) const;
  // Appends `entry` unless an entry with the same key (EvaluationCache::MakeKey
  // of its parameters) is there; true when appended.
  bool Add(EvaluationCache::Key key, ArchiveEntry entry);
  bool Contains(const EvaluationCache::Key& key) const { return index_.count(key) > 0; }

  const std::vector<ArchiveEntry>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }
  const std::vector<Bound>& bounds() const { return bounds_; }

  // Indices of the feasible non-dominated entries, by f1 ascending.
  std::vector<std::size_t> Front() const;
  // The front's ideal and nadir points; with fewer than two front points,
  // the range of what completed.
  Normalisation SearchNormalisation() const;

  std::vector<ArchiveEntry> TakeEntries() { return std::move(entries_); }

 private:
  std::array<int, 2> objectives_;
  std::vector<Bound> bounds_;
  std::vector<ArchiveEntry> entries_;
  std::map<EvaluationCache::Key, std::size_t> index_;
};

}  // namespace cleggtune::tuning::internal
