#include "tuning/front_strategy.h"

#include <deque>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace cleggtune::tuning {
namespace internal {
namespace {

struct Registry {
  std::mutex mutex;
  // A deque: entries never move, so SearchKind may point at their names.
  std::deque<FrontStrategyEntry> entries;
};

Registry& TheRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    // The built-in strategies, the default first.
    r->entries.push_back({"surrogate", "Gaussian-process models, batches by expected hypervolume improvement",
                          &MakeSurrogateStrategy});
    r->entries.push_back({"classic", "design, anchors, a sweep of subproblems, then refinement of the front's gaps",
                          &MakeClassicStrategy});
    return r;
  }();
  return *registry;
}

}  // namespace

const FrontStrategyEntry* FindFrontStrategy(std::string_view name) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const FrontStrategyEntry& e : r.entries) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

void RegisterFrontStrategy(FrontStrategyEntry entry) {
  if (entry.name.empty() || !entry.make) throw std::invalid_argument("a front strategy needs a name and a factory");
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const FrontStrategyEntry& e : r.entries) {
    if (e.name == entry.name) throw std::invalid_argument("front strategy '" + entry.name + "' is already registered");
  }
  r.entries.push_back(std::move(entry));
}

std::vector<std::string> StrategyNames() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const FrontStrategyEntry& e : r.entries) names.push_back(e.name);
  return names;
}

}  // namespace internal

std::vector<std::string> SearchKindNames() { return internal::StrategyNames(); }

bool ParseSearchKind(const std::string& name, SearchKind* kind) {
  const internal::FrontStrategyEntry* e = internal::FindFrontStrategy(name);
  if (!e) return false;
  *kind = SearchKind(e->name.c_str());
  return true;
}

}  // namespace cleggtune::tuning
