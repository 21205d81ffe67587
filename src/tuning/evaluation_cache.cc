#include "cleggtune/tuning/evaluation_cache.h"

#include <bit>

namespace cleggtune::tuning {

EvaluationCache::Key EvaluationCache::MakeKey(const std::vector<double>& parameters) {
  Key key(parameters.size());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    // +0.0 and -0.0 are the same gain.
    const double v = parameters[i] == 0.0 ? 0.0 : parameters[i];
    key[i] = std::bit_cast<std::uint64_t>(v);
  }
  return key;
}

bool EvaluationCache::Find(const Key& key, Evaluation* out, bool* preloaded) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = entries_.find(key);
  if (it == entries_.end()) return false;
  if (out) *out = it->second.evaluation;
  if (preloaded) *preloaded = it->second.preloaded;
  return true;
}

bool EvaluationCache::FindOrReserve(const Key& key, Evaluation* out, bool* preloaded) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const auto it = entries_.find(key);
    if (it != entries_.end()) {
      if (out) *out = it->second.evaluation;
      if (preloaded) *preloaded = it->second.preloaded;
      return true;
    }
    if (!in_flight_.count(key)) break;
    computed_.wait(lock);
  }
  in_flight_.insert(key);
  return false;
}

void EvaluationCache::Fulfil(const Key& key, const Evaluation& evaluation) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.emplace(key, Entry{evaluation, false});
    in_flight_.erase(key);
  }
  computed_.notify_all();
}

void EvaluationCache::Release(const Key& key) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    in_flight_.erase(key);
  }
  computed_.notify_all();
}

bool EvaluationCache::Insert(const Key& key, const Evaluation& evaluation) {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.emplace(key, Entry{evaluation, false}).second;
}

void EvaluationCache::Preload(const Key& key, const Evaluation& evaluation) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.insert_or_assign(key, Entry{evaluation, true});
}

std::size_t EvaluationCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace cleggtune::tuning
