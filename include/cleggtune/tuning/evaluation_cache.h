// The evaluation cache of a front search (front_search.h): one entry per
// distinct Problem::Parameters(x), so that no evaluation is computed twice in
// a search, whatever its number of threads, and none is repeated on --resume.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include "cleggtune/tuning/problem.h"

namespace cleggtune::tuning {

// Evaluations by the exact bit patterns of Problem::Parameters(x), shared by
// the tasks of a search and, for --resume, filled from evaluations.csv.
// Thread-safe; a key is computed by one thread only: the others wait for it.
class EvaluationCache {
 public:
  using Key = std::vector<std::uint64_t>;
  static Key MakeKey(const std::vector<double>& parameters);

  // `preloaded`: the entry comes from an earlier session (Preload).
  bool Find(const Key& key, Evaluation* out, bool* preloaded = nullptr) const;
  // Found: *out holds the entry (after waiting while another thread computes
  // it) and true is returned. Otherwise false: the caller now computes the
  // key and must call Fulfil, or Release if it does not.
  bool FindOrReserve(const Key& key, Evaluation* out, bool* preloaded = nullptr);
  void Fulfil(const Key& key, const Evaluation& evaluation);
  void Release(const Key& key);
  // False (and nothing changes) when the key is present.
  bool Insert(const Key& key, const Evaluation& evaluation);
  void Preload(const Key& key, const Evaluation& evaluation);
  std::size_t size() const;

 private:
  struct Entry {
    Evaluation evaluation;
    bool preloaded = false;
  };
  mutable std::mutex mutex_;
  std::condition_variable computed_;
  std::map<Key, Entry> entries_;
  std::set<Key> in_flight_;
};

}  // namespace cleggtune::tuning
