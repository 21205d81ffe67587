// Private: how a front search spends its budget (FrontSearchOptions::search).
// A strategy decides, round after round, which Tasks to run from the archive
// as it stands; the round machinery (front_rounds.h) runs them, merges the
// evaluations, keeps the budgets and makes the result. Determinism follows
// from that split: a strategy reads only the archive, its own state and the
// options, and its rounds' inputs are fixed before each round.
//
// The strategies are a catalogue (front_strategy.cc): "surrogate"
// (surrogate_strategy.cc) and "classic" (classic_strategy.cc). A new one is a
// new file defining a FrontStrategy and its factory, plus one entry in
// kBuiltInStrategies (or a RegisterFrontStrategy call); the recipe key
// front.search accepts every registered name.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tuning/front_rounds.h"

namespace cleggtune::tuning::internal {

// Why a strategy ended, beyond what the round machinery knows (budget used,
// time up, interrupted).
struct StrategyOutcome {
  std::string message;        // e.g. "no gap left to refine; 12 queries of the budget unused"
  double surrogate_ms = 0.0;  // wall time spent on models (FrontSearchResult::surrogate_ms)
};

class FrontStrategy {
 public:
  virtual ~FrontStrategy() = default;
  // Runs rounds until the budget is used (rounds.remaining() == 0), the
  // search stops (rounds.Stopping()) or the strategy has nothing left to
  // try. Every rank of a distributed search calls it with the same archive
  // and must take the same decisions.
  virtual StrategyOutcome Run(SearchRounds& rounds) = 0;
};

using FrontStrategyFactory = std::unique_ptr<FrontStrategy> (*)();

struct FrontStrategyEntry {
  std::string name;  // the recipe's front.search
  std::string doc;   // one line, for the recipe key's documentation
  FrontStrategyFactory make = nullptr;
};

// The built-in strategies' factories (one file each).
std::unique_ptr<FrontStrategy> MakeSurrogateStrategy();
std::unique_ptr<FrontStrategy> MakeClassicStrategy();

// The registered strategy of that name, or null. Thread-safe.
const FrontStrategyEntry* FindFrontStrategy(std::string_view name);
// Adds a strategy (e.g. from a test, or a plug-in linked in); throws
// std::invalid_argument when the name is empty or already registered.
void RegisterFrontStrategy(FrontStrategyEntry entry);

}  // namespace cleggtune::tuning::internal
