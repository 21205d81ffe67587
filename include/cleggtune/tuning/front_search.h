// Pareto-front search for two objectives of a Problem (problem.h).
//
// Two searches (FrontSearchOptions::search, docs/tuning.md):
//  - kSurrogate (the default): a design, then rounds of a batch of
//    evaluations chosen on Gaussian-process models of the objectives and
//    constraints (surrogate.h) refitted from the archive each round: the
//    batch maximises expected hypervolume improvement times the probability
//    of feasibility (greedily, with a Kriging believer), one slot per round
//    goes to an extreme of the front, and, when a round can pay for them,
//    local COBYLA searches of the front's longest gaps start from the
//    surrogate's solutions, with a budget share that follows the
//    hypervolume each kind of step gained per evaluation.
//  - kClassic: the fixed schedule below.
//
// Classic method (the numbers are fractions of the evaluation budget E; f~ are the
// objectives normalised by the current front's ideal and nadir points):
//  1. design (10 %, at most 512): the initial points (e.g. the configured
//     gains) and a seeded, digitally shifted Sobol design;
//  2. anchors (20 %): for each objective, a global GN_DIRECT_L search of the
//     penalised objective refined by LN_COBYLA with the constraints, plus
//     (starts - 1) COBYLA runs from diverse good archive points;
//  3. sweep (35 %): `points` subproblems, each from `starts` diverse archive
//     points (fewer starts, then fewer points, when the share cannot give
//     each local search 5 (d + 1) evaluations).
//     epsilon_constraint: minimise f1~ subject to f2~ <= eps_j,
//     eps_j = j / (points - 1), j = 0 .. points - 1.
//     tchebycheff (augmented, the second method): minimise
//     max_i w_i (f~_i - z_i) + rho sum_i w_i f~_i, z = -0.01, rho = 0.01,
//     in epigraph form for COBYLA, the weights pointing from z through
//     evenly spaced points of the chord between the anchors;
//  4. refinement (the rest): rounds of max(8, points) subproblems of 4 (d + 1)
//     evaluations aimed at the longest normalised gaps between neighbours of
//     the current front, warm-started from a gap end; epsilon_constraint puts
//     the bound at the gap's middle on whichever objective spans the gap more,
//     tchebycheff aims its weights at the gap's middle. The two extremes are
//     polished lexicographically (min f2 s.t. f1 <= f1 of the min-f1 end, and
//     the converse) whenever they change. Each gap is tried once; the search
//     ends when the budget is used or no untried gap is left.
//
// Every evaluation goes into the archive; feasibility (run completed and
// every MetricConstraint satisfied) is decided here, never taken from NLopt;
// the front is the non-dominated filter of the feasible archive. A run that
// stopped early or exceeded a `max` bound is infeasible and penalised
// (f~ = g~ = 10 + 10 (1 - FailureProgress)).
//
// Determinism: subproblems of a round are independent tasks whose inputs are
// fixed before the round (starts from the archive, normalisation; for the
// surrogate search every model, candidate and share, computed from the
// archive in its canonical order) and whose
// budgets are counted in objective queries (a cache hit counts), so the
// results do not depend on the number of threads or on timing; the tasks'
// evaluations are merged into the archive in task order. The one allowed
// nondeterminism is the wall-time budget: when it stops a search, the
// result's status says so.
//
// The tasks of a round go to a TaskExecutor (exec/task_executor.h): this
// process's threads, or the ranks of an MPI run, each of which runs the same
// search and merges every task's results (docs/distributed.md); the result
// is the same bit for bit.
//
// Where it lives: the archive (src/tuning/front_archive.h), the subproblems
// and their scores (front_subproblem.h), the rounds, their tasks, the
// budgets and the result (front_rounds.h), and one file per strategy behind
// one interface (front_strategy.h: surrogate_strategy.cc,
// classic_strategy.cc); the evaluation cache is evaluation_cache.h.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "cleggtune/tuning/evaluation_cache.h"
#include "cleggtune/tuning/pareto.h"
#include "cleggtune/tuning/problem.h"

namespace cleggtune {
class TaskExecutor;
}

namespace cleggtune::tuning {

enum class FrontMethod { kEpsilonConstraint, kTchebycheff };
const char* ToString(FrontMethod method);  // "epsilon_constraint", "tchebycheff"
bool ParseFrontMethod(const std::string& name, FrontMethod* method);

// How the budget is spent (docs/tuning.md): the search strategy by its
// registered name. kClassic is the fixed schedule above; kSurrogate learns
// from the archive (surrogate.h); others may be registered (see
// src/tuning/front_strategy.h: a strategy is one file and one registration).
class SearchKind {
 public:
  constexpr SearchKind() = default;  // kSurrogate
  static const SearchKind kSurrogate;
  static const SearchKind kClassic;
  constexpr const char* name() const { return name_; }
  friend constexpr bool operator==(SearchKind a, SearchKind b) {
    return std::string_view(a.name_) == std::string_view(b.name_);
  }

 private:
  friend bool ParseSearchKind(const std::string& name, SearchKind* kind);
  // `name` outlives every SearchKind: a literal or a registered name.
  explicit constexpr SearchKind(const char* name) : name_(name) {}
  const char* name_ = "surrogate";
};
inline constexpr SearchKind SearchKind::kSurrogate{"surrogate"};
inline constexpr SearchKind SearchKind::kClassic{"classic"};
inline const char* ToString(SearchKind kind) { return kind.name(); }  // "surrogate", "classic", ...
// False when no strategy of that name is registered.
bool ParseSearchKind(const std::string& name, SearchKind* kind);
// Every registered name, the built-in ones first ("surrogate", "classic").
std::vector<std::string> SearchKindNames();

// metric <= max and/or metric >= min, checked on every evaluation.
struct MetricConstraint {
  std::string metric;
  std::optional<double> max;
  std::optional<double> min;
};

struct FrontSearchOptions {
  std::array<std::string, 2> objectives{"IAE", "TVu"};  // both minimised
  std::vector<MetricConstraint> constraints;
  FrontMethod method = FrontMethod::kEpsilonConstraint;
  SearchKind search = SearchKind::kSurrogate;
  int points = 15;              // subproblems of the first sweep (>= 2)
  long max_evaluations = 3000;  // objective queries, cache hits included (> 0)
  double max_seconds = 120.0;   // wall time (> 0)
  // The clock max_seconds is measured on (seconds, any origin); null: the
  // steady clock. A test drives the time budget with a fake clock.
  std::function<double()> clock;
  int starts = 4;               // local searches per anchor / sweep subproblem (>= 1)
  std::uint64_t seed = 1;
  int threads = 0;              // 0: all cores
  // Points in [0, 1]^d evaluated before the design (e.g. the configured gains).
  std::vector<std::vector<double>> initial_points;
  // Interruption (for tests of --resume, and SIGINT): the search ends with
  // status kInterrupted once this many evaluations were computed in this
  // session (-1: no limit), or when *stop becomes true.
  long max_new_evaluations = -1;
  const std::atomic<bool>* stop = nullptr;
  // Where the rounds' tasks run; null: ProcessExecutor() (the threads of
  // this process, or the MPI ranks of a distributed run).
  TaskExecutor* executor = nullptr;
  // Let a problem end a run once it exceeds a `max` constraint
  // (EvaluationLimits::early_stop). The search sees the same information
  // either way (FailureProgress), so the archive and the fronts do not
  // depend on it; only the metrics and status of the stopped runs do.
  bool early_stop = true;

  // Names the first problem found (unknown metric, bad budget, ...).
  bool IsValid(const Problem& problem, std::string* error) const;
};

// The limits the search gives a problem: the `max` bounds of `constraints`
// in their order (metric indices in problem.MetricNames()) and early_stop.
EvaluationLimits LimitsOf(const FrontSearchOptions& options, const Problem& problem);
// A label per `max` bound of `constraints`, in the same order:
// "max_error<=0.2" (the exceeded columns of evaluations.csv).
std::vector<std::string> MaxBoundLabels(const std::vector<MetricConstraint>& constraints);

// Where an evaluation's fate was decided: the progress at which the run
// stopped early or first exceeded a `max` bound (Evaluation::exceeded),
// whichever came first; +infinity when neither happened. An evaluation
// with a finite FailureProgress is infeasible, and everything the search
// makes of it (its penalty 10 + 10 (1 - FailureProgress), its place in the
// constraint models, its absence from the objective models) comes from this
// number only: a run stopped at its first exceeded bound and one that ran
// on to the end look the same. A problem that does not watch the bounds
// (empty `exceeded`) keeps the graded violation of its final metrics.
double FailureProgress(const Evaluation& e);

struct ArchiveEntry {
  std::vector<double> x;           // in [0, 1]^d
  std::vector<double> parameters;  // Problem::Parameters(x)
  Evaluation evaluation;
  ObjectivePoint objectives{0.0, 0.0};  // the two objective metrics
  bool feasible = false;   // completed and every constraint satisfied
  double violation = 0.0;  // sum of relative constraint violations; inf when not completed
  std::string subproblem;  // the step of the search that asked for it first
  bool replayed = false;   // answered from a preloaded cache entry (resume)
};

enum class SearchStatus {
  kCompleted,    // budget used (or nothing left to refine)
  kTimeLimit,    // max_seconds stopped it: the one timing-dependent outcome
  kInterrupted,  // max_new_evaluations or *stop
};
const char* ToString(SearchStatus status);  // "completed", "time_limit", "interrupted"

struct FrontSearchResult {
  std::vector<ArchiveEntry> archive;  // every distinct evaluation, deterministic order
  std::vector<std::size_t> front;     // archive indices: feasible non-dominated, by f1 ascending
  std::optional<std::size_t> knee;    // archive index (KneeIndex of the front)
  // Archive indices of the front's ends: [0] min f1, [1] min f2.
  std::array<std::optional<std::size_t>, 2> anchors;
  long queries = 0;      // objective queries made (<= max_evaluations)
  long simulations = 0;  // distinct evaluations computed in this session (by any rank)
  long replayed = 0;     // archive entries answered from preloaded cache entries
  long infeasible = 0;   // archive entries that are not feasible (incl. not completed)
  // Runs that stopped early for another reason than an exceeded bound
  // (diverged, non-finite, integrator failure) before any bound was exceeded.
  long not_completed = 0;
  long exceeded = 0;       // entries that exceeded a `max` bound (Evaluation::exceeded)
  long stopped_early = 0;  // of those, runs ended there by early_stop (status "constraint")
  SearchStatus status = SearchStatus::kCompleted;
  std::string message;   // e.g. "no feasible evaluation" or why it stopped
  int rounds = 0;
  int threads = 1;
  std::map<std::string, long> nlopt_results;  // "LN_COBYLA XTOL_REACHED" -> count
  double wall_ms = 0.0;
  double surrogate_ms = 0.0;  // of wall_ms: fitting and querying the surrogate
};

struct SearchProgress {
  std::string phase;  // "design", "anchors", "sweep", "refine"
  long queries = 0;
  long budget = 0;
  long simulations = 0;
  std::size_t front_size = 0;
  // Wall seconds this search has spent so far on its models (the
  // surrogate's fits and candidate selection; 0 for the classic search):
  // what grows with the evaluations, apart from the evaluations themselves.
  double model_seconds = 0.0;
};

struct FrontSearchCallbacks {
  // Once per evaluation computed in this session, serialised (called under a
  // lock from worker threads, and in a distributed search on the root only,
  // for the evaluations of every rank as they arrive): e.g. appending it to
  // evaluations.csv at once.
  std::function<void(const ArchiveEntry&)> on_new_evaluation;
  // From the calling thread, after each round.
  std::function<void(const SearchProgress&)> on_progress;
};

// Throws std::invalid_argument when the options are invalid for the
// problem; rethrows what Problem::Evaluate throws. `cache` may be null.
FrontSearchResult SearchFront(const Problem& problem, const FrontSearchOptions& options,
                              EvaluationCache* cache = nullptr,
                              const FrontSearchCallbacks& callbacks = {});

// The objective points of the front of `result` (in front order).
std::vector<ObjectivePoint> FrontPoints(const FrontSearchResult& result);

}  // namespace cleggtune::tuning
