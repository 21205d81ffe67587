#include "cleggtune/tuning/front_search.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cleggtune/common/number_format.h"
#include "cleggtune/common/rng.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/tuning/design.h"
#include "cleggtune/tuning/surrogate.h"
#include "tuning/archive_codec.h"
#include "tuning/nlopt_search.h"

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

const char* ToString(SearchKind kind) { return kind == SearchKind::kSurrogate ? "surrogate" : "classic"; }

bool ParseSearchKind(const std::string& name, SearchKind* kind) {
  if (name == "surrogate") *kind = SearchKind::kSurrogate;
  else if (name == "classic") *kind = SearchKind::kClassic;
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

// ---- EvaluationCache ----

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

std::vector<ObjectivePoint> FrontPoints(const FrontSearchResult& result) {
  std::vector<ObjectivePoint> points;
  for (std::size_t i : result.front) points.push_back(result.archive[i].objectives);
  return points;
}

namespace {

using Clock = std::chrono::steady_clock;
using internal::NloptAlgorithm;
using internal::NloptMinimise;
using internal::NloptProblem;

// Penalty of a run that stopped early, in normalised objective units (the
// front spans [0, 1]): far worse than any front point, and decreasing with
// the fraction of the run completed.
constexpr double kPenalty = 10.0;
// Augmented Tchebycheff: utopia z = ideal - kUtopiaOffset, augmentation rho.
constexpr double kUtopiaOffset = 0.01;
constexpr double kRho = 0.01;
// Two starts of one subproblem are at least this far apart (max-norm in x).
constexpr double kDistinctStart = 0.15;

// ---- the surrogate search ----
// At most this many archive points train a model (the posterior costs n^2
// per prediction): the design, then those nearest the current front.
constexpr std::size_t kMaxTrainingPoints = 300;
// Hyperparameters are refitted when the training set grew by this factor
// since their last fit (and reused, with a new posterior, otherwise).
constexpr double kRefitGrowth = 1.2;
// A completed run's latent "failure" coordinate, and a failed run's.
constexpr double kCompletedLabel = -1.0;
constexpr double kFailedLabel = 1.0;
// Caps of the modelled values (see FitModels).
constexpr double kObjectiveCap = 1.5;
constexpr double kConstraintCap = 2.0;
// The local searches' share of a round: at first, and its bounds.
constexpr double kInitialLocalShare = 0.3;
constexpr double kMinLocalShare = 0.2;
constexpr double kMaxLocalShare = 0.8;

double Penalty(const Evaluation& e) {
  const double p = FailureProgress(e);
  return kPenalty + kPenalty * (1.0 - std::clamp(std::isfinite(p) ? p : 1.0, 0.0, 1.0));
}

double Chebyshev(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// One bound of a constraint: g = sign (value - bound) / scale <= 0.
struct Bound {
  int metric = 0;
  double bound = 0.0;
  double sign = 1.0;  // +1 for max, -1 for min
  double scale = 1.0;
};

enum class SubKind { kObjective, kEpsilon, kTchebycheff };

// One scalar subproblem, fixed before its round.
struct Subproblem {
  SubKind kind = SubKind::kObjective;
  int objective = 0;  // the minimised objective (kObjective, kEpsilon)
  double epsilon = 0.0;  // kEpsilon: f~_{1 - objective} <= epsilon
  ObjectivePoint weights{0.5, 0.5};  // kTchebycheff
  Normalisation norm;
};

struct Task {
  enum class Kind { kEvaluate, kLocal, kGlobalThenLocal };
  Kind kind = Kind::kEvaluate;
  std::string label;
  std::vector<std::vector<double>> points;  // kEvaluate
  Subproblem sub;
  ArchiveEntry start;        // kLocal / kGlobalThenLocal: the start point
  long budget = 0;           // objective queries
  long global_budget = 0;    // kGlobalThenLocal: DIRECT's share
  double initial_step = 0.1;
  double direct_worst = 1.0;  // kGlobalThenLocal: worst feasible f~ before the round

  std::vector<ArchiveEntry> evals;
  std::vector<bool> computed;  // evals[i] was computed by this task (not found in the cache)
  long queries = 0;
  std::vector<std::string> nlopt_results;
  std::exception_ptr error;
  TaskContext* context = nullptr;  // while the task runs (exec/task_executor.h)
};

class Search {
 public:
  Search(const Problem& problem, const FrontSearchOptions& options, EvaluationCache* cache,
         const FrontSearchCallbacks& callbacks)
      : problem_(problem), options_(options), callbacks_(callbacks), d_(problem.Dimension()) {
    std::string error;
    if (!options_.IsValid(problem_, &error)) throw std::invalid_argument("front search: " + error);
    cache_ = cache ? cache : &own_cache_;
    const std::vector<std::string> names = problem_.MetricNames();
    auto index = [&](const std::string& m) {
      return static_cast<int>(std::find(names.begin(), names.end(), m) - names.begin());
    };
    objective_[0] = index(options_.objectives[0]);
    objective_[1] = index(options_.objectives[1]);
    for (const MetricConstraint& c : options_.constraints) {
      if (c.max) bounds_.push_back({index(c.metric), *c.max, 1.0, *c.max != 0 ? std::abs(*c.max) : 1.0});
      if (c.min) bounds_.push_back({index(c.metric), *c.min, -1.0, *c.min != 0 ? std::abs(*c.min) : 1.0});
    }
    limits_ = LimitsOf(options_, problem_);
    threads_ = options_.threads > 0 ? options_.threads
                                    : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    executor_ = options_.executor ? options_.executor : &ProcessExecutor();
    remaining_ = options_.max_evaluations;
  }

  FrontSearchResult Run();

 private:
  // ---- evaluation ----
  ArchiveEntry MakeEntry(const std::vector<double>& x, std::vector<double> parameters,
                         const Evaluation& e) const;
  bool Query(Task& task, const double* x, ArchiveEntry* out);
  bool Stopping() const { return time_up_ || interrupted_; }
  double SecondsLeft() const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_time_).count();
    return options_.max_seconds - elapsed;
  }
  // Gives an NLopt call what is left of the study's time budget; false (and
  // the study marked as out of time) when nothing is left.
  bool SetTimeLimit(NloptProblem* p) {
    const double left = SecondsLeft();
    if (left <= 0) {
      time_up_ = true;
      return false;
    }
    p->max_seconds = std::max(left, 1e-3);
    return true;
  }

  // ---- scoring ----
  ObjectivePoint Normalised(const ArchiveEntry& e, const Normalisation& n) const {
    if (!e.evaluation.completed || !std::isfinite(e.violation)) {
      const double p = Penalty(e.evaluation);
      return {p, p};
    }
    return n.Apply(e.objectives);
  }
  std::vector<double> ConstraintValues(const ArchiveEntry& e) const;
  double SubValue(const ArchiveEntry& e, const Subproblem& s) const;
  std::pair<double, double> Merit(const ArchiveEntry& e, const Subproblem& s) const;
  std::vector<std::size_t> SelectStarts(const Subproblem& s, int count) const;

  // ---- tasks and rounds ----
  void RunTask(Task& task);
  void RunCobyla(Task& task, const ArchiveEntry& start, long budget);
  void RunDirect(Task& task, long budget);
  void RunRound(std::vector<Task>& tasks, const std::string& phase);
  // On the root, for each evaluation a task computed (on any rank).
  bool OnRecord(const std::string& record);
  Task LocalTask(std::string label, const Subproblem& s, std::size_t start, long budget,
                 double initial_step) const;

  // ---- the front ----
  std::vector<std::size_t> CurrentFront() const;
  Normalisation SearchNormalisation() const;

  void Design();
  void Design(long n_design);
  void Anchors();
  void Sweep();
  enum class RefineOutcome { kRan, kNoBudget, kNoGap };
  RefineOutcome Refine();  // one refinement round
  FrontSearchResult Finish();

  // ---- the surrogate search (SearchKind::kSurrogate, docs/tuning.md) ----
  struct MetricModel {
    GaussianProcess gp;
    bool log_scale = false;  // the GP models ln(metric)
  };
  struct Models {
    std::array<MetricModel, 2> objectives;
    std::vector<MetricModel> constraints;  // latent t <= 0 where feasible
  };
  std::vector<std::size_t> TrainingRows() const;
  Models FitModels();
  bool SurrogateRound(long batch);
  void SurrogateSearch();
  // Previous hyperparameters per model and the training size they were fitted on.
  std::map<std::string, std::pair<GpHyperparameters, long>> warm_;
  long design_size_ = 0;
  double model_ms_ = 0.0;
  // The share of each round's budget given to local searches, the unspent
  // part of it, and the smoothed hypervolume gain per query of [0] the EHVI
  // batch and [1] the local searches (-1: not measured yet).
  double local_share_ = kInitialLocalShare;
  double local_credit_ = 0.0;
  double gain_rate_[2] = {-1.0, -1.0};

  const Problem& problem_;
  FrontSearchOptions options_;
  FrontSearchCallbacks callbacks_;
  EvaluationCache own_cache_;
  EvaluationCache* cache_ = nullptr;
  int d_;
  int objective_[2] = {0, 1};
  std::vector<Bound> bounds_;
  EvaluationLimits limits_;  // the `max` bounds, given to every evaluation
  int threads_ = 1;
  TaskExecutor* executor_ = nullptr;

  std::vector<ArchiveEntry> archive_;
  std::map<EvaluationCache::Key, std::size_t> archive_index_;
  long remaining_ = 0;  // queries left
  long queries_ = 0;
  int rounds_ = 0;
  std::map<std::string, long> nlopt_results_;
  std::set<std::pair<std::size_t, std::size_t>> tried_gaps_;
  std::set<std::size_t> polished_ends_;

  Clock::time_point start_time_;
  std::atomic<bool> time_up_{false};
  std::atomic<bool> interrupted_{false};
  std::atomic<long> new_evaluations_{0};
  std::atomic<long> simulations_{0};
  // Keys computed in this session (simulations_ counts them once, however
  // many ranks computed one), and (root) those already passed to
  // on_new_evaluation.
  std::set<EvaluationCache::Key> computed_keys_;
  std::set<EvaluationCache::Key> recorded_keys_;
  std::string message_;
};

// ---------------------------------------------------------------------------

std::vector<double> Search::ConstraintValues(const ArchiveEntry& e) const {
  std::vector<double> g(bounds_.size());
  const bool failed = !e.evaluation.completed || !std::isfinite(e.violation);
  for (std::size_t k = 0; k < bounds_.size(); ++k) {
    if (failed) {
      g[k] = Penalty(e.evaluation);
      continue;
    }
    const Bound& b = bounds_[k];
    const double v = e.evaluation.metrics[static_cast<std::size_t>(b.metric)];
    g[k] = std::isfinite(v) ? b.sign * (v - b.bound) / b.scale : kPenalty;
  }
  return g;
}

ArchiveEntry Search::MakeEntry(const std::vector<double>& x, std::vector<double> parameters,
                               const Evaluation& e) const {
  ArchiveEntry a;
  a.x = x;
  a.parameters = std::move(parameters);
  a.evaluation = e;
  const auto metric = [&](int i) {
    return static_cast<std::size_t>(i) < e.metrics.size() ? e.metrics[static_cast<std::size_t>(i)]
                                                          : std::numeric_limits<double>::quiet_NaN();
  };
  a.objectives = {metric(objective_[0]), metric(objective_[1])};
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

bool Search::Query(Task& task, const double* xp, ArchiveEntry* out) {
  if (task.queries >= task.budget) return false;
  if (options_.stop && options_.stop->load()) interrupted_ = true;
  if (task.context && task.context->StopRequested()) interrupted_ = true;
  if (Stopping()) return false;
  if (SecondsLeft() <= 0) {
    time_up_ = true;
    return false;
  }
  std::vector<double> x(xp, xp + d_);
  for (double& v : x) v = std::clamp(v, 0.0, 1.0);
  std::vector<double> parameters = problem_.Parameters(x);
  const EvaluationCache::Key key = EvaluationCache::MakeKey(parameters);
  Evaluation e;
  bool preloaded = false;
  bool computed = false;
  if (!cache_->FindOrReserve(key, &e, &preloaded)) {
    // This thread computes the key; others asking for it wait, so every
    // distinct evaluation is computed once whatever the number of threads.
    if (options_.max_new_evaluations >= 0 && new_evaluations_.fetch_add(1) >= options_.max_new_evaluations) {
      interrupted_ = true;
      cache_->Release(key);
      return false;
    }
    try {
      e = problem_.EvaluateWithin(x, limits_);
      // To the root's OnRecord at once (evaluations.csv is appended as they come).
      if (task.context && (callbacks_.on_new_evaluation || executor_->ranks() > 1)) {
        ArchiveEntry fresh = MakeEntry(x, parameters, e);
        fresh.subproblem = task.label;
        task.context->Emit(Encode(fresh));
      }
    } catch (...) {
      cache_->Release(key);
      throw;
    }
    cache_->Fulfil(key, e);
    computed = true;
  }
  ++task.queries;
  ArchiveEntry entry = MakeEntry(x, std::move(parameters), e);
  entry.subproblem = task.label;
  entry.replayed = preloaded;
  task.evals.push_back(entry);
  task.computed.push_back(computed);
  if (out) *out = std::move(entry);
  return true;
}

double Search::SubValue(const ArchiveEntry& e, const Subproblem& s) const {
  const ObjectivePoint f = Normalised(e, s.norm);
  if (s.kind == SubKind::kTchebycheff) {
    const double z = -kUtopiaOffset;
    return std::max(s.weights[0] * (f[0] - z), s.weights[1] * (f[1] - z)) +
           kRho * (s.weights[0] * f[0] + s.weights[1] * f[1]);
  }
  return f[static_cast<std::size_t>(s.objective)];
}

std::pair<double, double> Search::Merit(const ArchiveEntry& e, const Subproblem& s) const {
  double violation = e.violation;
  if (s.kind == SubKind::kEpsilon && std::isfinite(violation)) {
    const ObjectivePoint f = Normalised(e, s.norm);
    violation += std::max(0.0, f[static_cast<std::size_t>(1 - s.objective)] - s.epsilon);
  }
  return {violation, SubValue(e, s)};
}

std::vector<std::size_t> Search::SelectStarts(const Subproblem& s, int count) const {
  std::vector<std::pair<std::pair<double, double>, std::size_t>> ranked;
  ranked.reserve(archive_.size());
  for (std::size_t i = 0; i < archive_.size(); ++i) ranked.push_back({Merit(archive_[i], s), i});
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::size_t> chosen;
  for (const auto& [merit, i] : ranked) {
    if (static_cast<int>(chosen.size()) >= count) break;
    bool distinct = true;
    for (std::size_t c : chosen) distinct = distinct && Chebyshev(archive_[i].x, archive_[c].x) >= kDistinctStart;
    if (distinct) chosen.push_back(i);
  }
  return chosen;
}

Task Search::LocalTask(std::string label, const Subproblem& s, std::size_t start, long budget,
                       double initial_step) const {
  Task t;
  t.kind = Task::Kind::kLocal;
  t.label = std::move(label);
  t.sub = s;
  t.start = archive_[start];
  t.budget = budget;
  t.initial_step = initial_step;
  return t;
}

void Search::RunCobyla(Task& task, const ArchiveEntry& start, long budget) {
  if (budget <= 0 || Stopping()) return;
  const Subproblem& s = task.sub;
  const bool tchebycheff = s.kind == SubKind::kTchebycheff;
  const int n = d_ + (tchebycheff ? 1 : 0);
  const int m_extra = s.kind == SubKind::kEpsilon ? 1 : tchebycheff ? 2 : 0;
  const int m = static_cast<int>(bounds_.size()) + m_extra;

  NloptProblem p;
  p.algorithm = NloptAlgorithm::kCobyla;
  p.lower.assign(static_cast<std::size_t>(n), 0.0);
  p.upper.assign(static_cast<std::size_t>(n), 1.0);
  p.x0 = start.x;
  p.constraints = m;
  p.initial_step = task.initial_step;
  p.max_evaluations = budget;
  if (!SetTimeLimit(&p)) return;
  const double z = -kUtopiaOffset;
  if (tchebycheff) {
    // Epigraph of the augmented Tchebycheff function: minimise
    // t + rho (w . f~) subject to w_i (f~_i - z_i) <= t.
    const ObjectivePoint f0 = Normalised(start, s.norm);
    const double t0 = std::max(s.weights[0] * (f0[0] - z), s.weights[1] * (f0[1] - z));
    p.lower.back() = -1.0;
    p.upper.back() = 4.0 * kPenalty;
    p.x0.push_back(std::clamp(t0, p.lower.back(), p.upper.back()));
  }
  p.function = [&](const double* x, double* f, double* c) {
    ArchiveEntry e;
    if (!Query(task, x, &e)) return false;
    const ObjectivePoint fn = Normalised(e, s.norm);
    const std::vector<double> g = ConstraintValues(e);
    std::copy(g.begin(), g.end(), c);
    if (s.kind == SubKind::kObjective) {
      *f = fn[static_cast<std::size_t>(s.objective)];
    } else if (s.kind == SubKind::kEpsilon) {
      *f = fn[static_cast<std::size_t>(s.objective)];
      c[g.size()] = fn[static_cast<std::size_t>(1 - s.objective)] - s.epsilon;
    } else {
      const double t = x[d_];
      *f = t + kRho * (s.weights[0] * fn[0] + s.weights[1] * fn[1]);
      c[g.size()] = s.weights[0] * (fn[0] - z) - t;
      c[g.size() + 1] = s.weights[1] * (fn[1] - z) - t;
    }
    return true;
  };
  const internal::NloptOutcome outcome = NloptMinimise(p);
  task.nlopt_results.push_back(outcome.algorithm + " " + outcome.result);
}

void Search::RunDirect(Task& task, long budget) {
  if (budget <= 0 || Stopping()) return;
  const Subproblem& s = task.sub;
  NloptProblem p;
  p.algorithm = NloptAlgorithm::kDirectL;
  p.lower.assign(static_cast<std::size_t>(d_), 0.0);
  p.upper.assign(static_cast<std::size_t>(d_), 1.0);
  p.x0.assign(static_cast<std::size_t>(d_), 0.5);
  p.max_evaluations = budget;
  if (!SetTimeLimit(&p)) return;
  // DIRECT takes bounds only: every infeasible point ranks after the worst
  // feasible one known, then by its violation.
  p.function = [&](const double* x, double* f, double*) {
    ArchiveEntry e;
    if (!Query(task, x, &e)) return false;
    const double value = SubValue(e, s);
    if (e.feasible) {
      *f = value;
    } else if (std::isfinite(e.violation)) {
      *f = std::max(value, task.direct_worst) + 1.0 + 10.0 * e.violation;
    } else {
      *f = task.direct_worst + 1.0 + 10.0 * Penalty(e.evaluation);
    }
    return true;
  };
  const internal::NloptOutcome outcome = NloptMinimise(p);
  task.nlopt_results.push_back(outcome.algorithm + " " + outcome.result);
}

void Search::RunTask(Task& task) {
  try {
    switch (task.kind) {
      case Task::Kind::kEvaluate:
        for (const auto& x : task.points) {
          if (!Query(task, x.data(), nullptr)) break;
        }
        break;
      case Task::Kind::kLocal:
        RunCobyla(task, task.start, task.budget);
        break;
      case Task::Kind::kGlobalThenLocal: {
        RunDirect(task, task.global_budget);
        // Refine the best of the start and everything DIRECT saw.
        const ArchiveEntry* best = &task.start;
        auto better = [&](const ArchiveEntry& a, const ArchiveEntry& b) {
          return Merit(a, task.sub) < Merit(b, task.sub);
        };
        for (const ArchiveEntry& e : task.evals) {
          if (better(e, *best)) best = &e;
        }
        const ArchiveEntry start = *best;
        RunCobyla(task, start, task.budget - task.queries);
        break;
      }
    }
  } catch (...) {
    task.error = std::current_exception();
  }
}

void Search::RunRound(std::vector<Task>& tasks, const std::string& phase) {
  if (tasks.empty()) return;
  ++rounds_;
  // The executor (exec/task_executor.h) runs the tasks on this process's
  // threads or on the ranks of an MPI run, largest budgets first (LPT
  // scheduling, so that no thread is left with a long task at the end); each
  // task's result (its evaluations, queries and NLopt outcomes) comes back
  // into its Task on every rank, and nothing below depends on where or in
  // which order the tasks ran.
  std::vector<ExecutorTask> jobs(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    Task& t = tasks[i];
    jobs[i].cost = static_cast<double>(t.budget);
    jobs[i].run = [this, &t](TaskContext& context) {
      t.context = &context;
      RunTask(t);
      t.context = nullptr;
      if (t.error) std::rethrow_exception(t.error);
    };
    jobs[i].result = [&t](ByteCodec& c) { CodeAll(c, t.evals, t.computed, t.queries, t.nlopt_results); };
  }
  RunSpec spec;
  spec.threads = threads_;
  spec.stop_on_cancel = false;  // Query polls the flag: the round ends as interrupted
  spec.on_record = [this](const std::string& record) { return OnRecord(record); };
  executor_->Run(jobs, spec);

  // Merge in task order: the archive does not depend on which thread ran what.
  for (Task& t : tasks) {
    queries_ += t.queries;
    remaining_ -= t.queries;
    for (const std::string& r : t.nlopt_results) ++nlopt_results_[r];
    for (std::size_t k = 0; k < t.evals.size(); ++k) {
      ArchiveEntry& e = t.evals[k];
      EvaluationCache::Key key = EvaluationCache::MakeKey(e.parameters);
      // Evaluations another rank computed answer this rank's later queries.
      cache_->Insert(key, e.evaluation);
      if (t.computed[k] && computed_keys_.insert(key).second) ++simulations_;
      if (archive_index_.emplace(std::move(key), archive_.size()).second) archive_.push_back(std::move(e));
    }
    t.evals.clear();
  }
  // A stop or the end of the time budget seen by one rank's tasks ends the
  // search on every rank after the same round.
  const std::vector<std::string> flags =
      executor_->AllGather(std::string{static_cast<char>(interrupted_.load()), static_cast<char>(time_up_.load())});
  for (const std::string& f : flags) {
    if (f.size() == 2 && f[0]) interrupted_ = true;
    if (f.size() == 2 && f[1]) time_up_ = true;
  }
  if (callbacks_.on_progress) {
    SearchProgress progress;
    progress.phase = phase;
    progress.queries = queries_;
    progress.budget = options_.max_evaluations;
    progress.simulations = simulations_.load();
    progress.front_size = CurrentFront().size();
    callbacks_.on_progress(progress);
  }
}

bool Search::OnRecord(const std::string& record) {
  ArchiveEntry e;
  Decode(record, &e);
  // Two ranks may compute the same point in one round: it is recorded once.
  if (!recorded_keys_.insert(EvaluationCache::MakeKey(e.parameters)).second) return true;
  if (callbacks_.on_new_evaluation) callbacks_.on_new_evaluation(e);
  // Across ranks the root counts the new evaluations for max_new_evaluations
  // (in one process Query counts them exactly): the round stops once the
  // limit is reached, with the evaluations already running finished.
  if (executor_->ranks() > 1 && options_.max_new_evaluations >= 0 &&
      static_cast<long>(recorded_keys_.size()) >= options_.max_new_evaluations)
    return false;
  return true;
}

std::vector<std::size_t> Search::CurrentFront() const {
  std::vector<ObjectivePoint> points;
  std::vector<std::size_t> feasible;
  for (std::size_t i = 0; i < archive_.size(); ++i) {
    if (!archive_[i].feasible) continue;
    feasible.push_back(i);
    points.push_back(archive_[i].objectives);
  }
  std::vector<std::size_t> front;
  for (std::size_t k : NonDominatedIndices(points)) front.push_back(feasible[k]);
  return front;
}

Normalisation Search::SearchNormalisation() const {
  const std::vector<std::size_t> front = CurrentFront();
  if (front.size() >= 2) {
    Normalisation n;
    n.ideal = {archive_[front.front()].objectives[0], archive_[front.back()].objectives[1]};
    n.nadir = {archive_[front.back()].objectives[0], archive_[front.front()].objectives[1]};
    return n;
  }
  // Too few feasible points for a front: the range of what completed.
  Normalisation n;
  bool any = false;
  for (const ArchiveEntry& e : archive_) {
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

// ---- phases ----

void Search::Design() {
  Design(std::min<long>(
      remaining_, std::clamp<long>(options_.max_evaluations / 10, std::min<long>(2L * d_ + 2, remaining_), 512)));
}

void Search::Design(long n_design) {
  std::vector<std::vector<double>> points = options_.initial_points;
  const long n_sobol = std::max<long>(0, n_design - static_cast<long>(points.size()));
  for (auto& x : SobolDesign(static_cast<int>(n_sobol), d_, options_.seed)) points.push_back(std::move(x));
  if (static_cast<long>(points.size()) > remaining_) points.resize(static_cast<std::size_t>(remaining_));
  // One task per point: evaluations are independent, so any thread may take any.
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Task t;
    t.kind = Task::Kind::kEvaluate;
    t.label = i < options_.initial_points.size() ? "start" : "design";
    t.points = {points[i]};
    t.budget = 1;
    tasks.push_back(std::move(t));
  }
  RunRound(tasks, "design");
}

void Search::Anchors() {
  const long per_objective = std::min(remaining_, options_.max_evaluations / 5) / 2;
  if (per_objective < d_ + 2) return;
  const Normalisation norm = SearchNormalisation();
  const int starts = options_.starts;
  // With several starts, half of each objective's share goes to the global
  // search (DIRECT then COBYLA), the other half to COBYLA from other starts.
  const long global = starts > 1 ? per_objective / 2 : per_objective;
  const long local = starts > 1 ? (per_objective - global) / (starts - 1) : 0;
  std::vector<Task> tasks;
  for (int i = 0; i < 2; ++i) {
    Subproblem s;
    s.kind = SubKind::kObjective;
    s.objective = i;
    s.norm = norm;
    const std::vector<std::size_t> chosen = SelectStarts(s, starts);
    if (chosen.empty()) continue;
    const std::string name = "anchor " + options_.objectives[static_cast<std::size_t>(i)];
    Task g;
    g.kind = Task::Kind::kGlobalThenLocal;
    g.label = name + " (DIRECT_L+COBYLA)";
    g.sub = s;
    g.start = archive_[chosen[0]];
    g.budget = global;
    g.global_budget = global * 2 / 3;
    g.initial_step = 0.1;
    double worst = 0.0;
    for (const ArchiveEntry& e : archive_) {
      if (e.feasible) worst = std::max(worst, SubValue(e, s));
    }
    g.direct_worst = archive_.empty() ? 1.0 : std::max(worst, 1.0);
    tasks.push_back(std::move(g));
    if (local >= d_ + 2) {
      for (std::size_t k = 1; k < chosen.size(); ++k)
        tasks.push_back(LocalTask(name + " start " + std::to_string(k + 1), s, chosen[k], local, 0.1));
    }
  }
  RunRound(tasks, "anchors");
}

void Search::Sweep() {
  const long share = std::min(remaining_, options_.max_evaluations * 35 / 100);
  const long min_task = 5L * (d_ + 1);
  int points = options_.points;
  int starts = options_.starts;
  // Fewer starts, then fewer points, when the share cannot give each local
  // search a useful budget.
  while (starts > 1 && share / (static_cast<long>(points) * starts) < min_task) --starts;
  while (points > 2 && share / points < min_task) --points;
  const long per_task = share / (static_cast<long>(points) * starts);
  if (per_task < d_ + 2) return;
  const Normalisation norm = SearchNormalisation();
  std::vector<Task> tasks;
  for (int j = 0; j < points; ++j) {
    const double u = static_cast<double>(j) / (points - 1);
    Subproblem s;
    s.norm = norm;
    std::string label;
    if (options_.method == FrontMethod::kEpsilonConstraint) {
      s.kind = SubKind::kEpsilon;
      s.objective = 0;
      s.epsilon = u;
      label = "eps " + std::to_string(j + 1) + "/" + std::to_string(points);
    } else {
      // The direction from the utopia point through (u, 1 - u).
      s.kind = SubKind::kTchebycheff;
      const double z = -kUtopiaOffset;
      const ObjectivePoint w{1.0 / (u - z), 1.0 / (1.0 - u - z)};
      s.weights = {w[0] / (w[0] + w[1]), w[1] / (w[0] + w[1])};
      label = "tch " + std::to_string(j + 1) + "/" + std::to_string(points);
    }
    const std::vector<std::size_t> chosen = SelectStarts(s, starts);
    for (std::size_t k = 0; k < chosen.size(); ++k)
      tasks.push_back(LocalTask(label + " start " + std::to_string(k + 1), s, chosen[k], per_task, 0.1));
  }
  RunRound(tasks, "sweep");
}

Search::RefineOutcome Search::Refine() {
  const long min_task = d_ + 2;
  const long per_task = std::min<long>(remaining_, 4L * (d_ + 1));
  if (per_task < min_task) return RefineOutcome::kNoBudget;
  const std::vector<std::size_t> front = CurrentFront();
  if (front.empty()) return RefineOutcome::kNoGap;
  const Normalisation norm = SearchNormalisation();
  const int max_tasks = std::max(8, options_.points);

  struct Candidate {
    double priority;
    std::size_t a, b;  // archive indices (a = b: an end to polish)
    int kind;          // 0 gap, 1 polish the min-f1 end, 2 polish the min-f2 end
  };
  std::vector<Candidate> candidates;
  // The ends first: polishing an extreme lexicographically moves the nadir.
  if (!polished_ends_.count(front.front())) candidates.push_back({1e300, front.front(), front.front(), 1});
  if (front.size() > 1 && !polished_ends_.count(front.back()))
    candidates.push_back({1e300, front.back(), front.back(), 2});
  for (std::size_t k = 0; k + 1 < front.size(); ++k) {
    const std::size_t a = front[k], b = front[k + 1];
    if (tried_gaps_.count({a, b})) continue;
    const ObjectivePoint fa = norm.Apply(archive_[a].objectives);
    const ObjectivePoint fb = norm.Apply(archive_[b].objectives);
    const double area = (fb[0] - fa[0]) * (fa[1] - fb[1]);
    if (!(area > 1e-12)) continue;
    // The length of the gap, not its area: a gap along a flat or steep part
    // of the front has a thin rectangle but may hide a large improvement.
    const double priority = std::hypot(fb[0] - fa[0], fa[1] - fb[1]);
    candidates.push_back({priority, a, b, 0});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.priority > y.priority; });
  if (candidates.size() > static_cast<std::size_t>(max_tasks)) candidates.resize(static_cast<std::size_t>(max_tasks));
  if (candidates.empty()) return RefineOutcome::kNoGap;

  std::vector<Task> tasks;
  long allotted = 0;
  for (const Candidate& c : candidates) {
    if (allotted + per_task > remaining_) break;
    Subproblem s;
    s.norm = norm;
    const ObjectivePoint fa = norm.Apply(archive_[c.a].objectives);
    const ObjectivePoint fb = norm.Apply(archive_[c.b].objectives);
    std::size_t start = c.a;
    double step = 0.05;
    std::string label;
    if (c.kind == 1) {
      // min f2 s.t. f1 <= f1 of the min-f1 end.
      polished_ends_.insert(c.a);
      s.kind = SubKind::kEpsilon;
      s.objective = 1;
      s.epsilon = fa[0];
      label = "polish end " + options_.objectives[0];
    } else if (c.kind == 2) {
      polished_ends_.insert(c.a);
      s.kind = SubKind::kEpsilon;
      s.objective = 0;
      s.epsilon = fa[1];
      label = "polish end " + options_.objectives[1];
    } else {
      tried_gaps_.insert({c.a, c.b});
      step = std::clamp(Chebyshev(archive_[c.a].x, archive_[c.b].x), 0.01, 0.1);
      const ObjectivePoint mid{(fa[0] + fb[0]) / 2, (fa[1] + fb[1]) / 2};
      if (options_.method == FrontMethod::kEpsilonConstraint) {
        s.kind = SubKind::kEpsilon;
        if (fa[1] - fb[1] > fb[0] - fa[0]) {
          // The gap spans f2 more: fix f1 at the middle, minimise f2 from a.
          s.objective = 1;
          s.epsilon = mid[0];
          start = c.a;
        } else {
          s.objective = 0;
          s.epsilon = mid[1];
          start = c.b;
        }
        label = "refine eps";
      } else {
        s.kind = SubKind::kTchebycheff;
        const double z = -kUtopiaOffset;
        const ObjectivePoint w{1.0 / (mid[0] - z), 1.0 / (mid[1] - z)};
        s.weights = {w[0] / (w[0] + w[1]), w[1] / (w[0] + w[1])};
        start = SubValue(archive_[c.a], s) <= SubValue(archive_[c.b], s) ? c.a : c.b;
        label = "refine tch";
      }
    }
    tasks.push_back(LocalTask(label + " r" + std::to_string(rounds_ + 1), s, start, per_task, step));
    allotted += per_task;
  }
  if (tasks.empty()) return RefineOutcome::kNoBudget;
  RunRound(tasks, "refine");
  return RefineOutcome::kRan;
}

namespace {

double EpsilonDistance(const ObjectivePoint& f, const std::vector<ObjectivePoint>& front) {
  double best = std::numeric_limits<double>::infinity();
  for (const ObjectivePoint& p : front) best = std::min(best, std::max(f[0] - p[0], f[1] - p[1]));
  return best;
}

}  // namespace

std::vector<std::size_t> Search::TrainingRows() const {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < archive_.size(); ++i) {
    const ArchiveEntry& e = archive_[i];
    if (!std::isfinite(FailureProgress(e.evaluation)) && std::isfinite(e.objectives[0]) &&
        std::isfinite(e.objectives[1]))
      rows.push_back(i);
  }
  if (rows.size() <= kMaxTrainingPoints) return rows;
  // The design (the archive's first entries) keeps the model global; the
  // rest are the points nearest the front (additive epsilon distance in
  // normalised units), ties by archive order; then back to archive order.
  const Normalisation norm = SearchNormalisation();
  std::vector<ObjectivePoint> front;
  for (std::size_t i : CurrentFront()) front.push_back(norm.Apply(archive_[i].objectives));
  std::vector<std::size_t> kept, rest;
  for (std::size_t i : rows) (static_cast<long>(i) < design_size_ ? kept : rest).push_back(i);
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t i : rest) ranked.push_back({EpsilonDistance(norm.Apply(archive_[i].objectives), front), i});
  std::sort(ranked.begin(), ranked.end());
  for (const auto& [distance, i] : ranked) {
    if (kept.size() >= kMaxTrainingPoints) break;
    kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

Search::Models Search::FitModels() {
  const std::vector<std::size_t> rows = TrainingRows();
  // Runs that stopped early train the constraint models only (their metrics
  // are partial): as at least as infeasible as the worst completed run.
  std::vector<std::size_t> failed;
  for (std::size_t i = 0; i < archive_.size() && failed.size() < kMaxTrainingPoints / 3; ++i) {
    if (!archive_[i].evaluation.completed || !std::isfinite(archive_[i].violation)) failed.push_back(i);
  }
  struct Target {
    std::string name;
    const std::vector<std::size_t>* rows;
    Eigen::VectorXd y;
    bool log_scale = false;
  };
  std::vector<Target> targets;
  const auto metric = [&](std::size_t i, int m) {
    return archive_[i].evaluation.metrics[static_cast<std::size_t>(m)];
  };
  // Values far worse than the front (e.g. a loop that oscillates: IAE 100
  // times the front's) are compressed beyond f~ = kObjectiveCap (in the
  // front's normalised units): v -> c + s log(1 + (v - c) / s), c the cap, s
  // the front's range, before the log scale. A stationary GP cannot fit such
  // a cliff without short length scales everywhere; the compressed values
  // keep their order, so the model still sees the way down.
  const Normalisation norm = SearchNormalisation();
  for (int k = 0; k < 2; ++k) {
    Target t{"objective " + std::to_string(k), &rows, Eigen::VectorXd(static_cast<Eigen::Index>(rows.size()))};
    t.log_scale = true;
    for (std::size_t i : rows) t.log_scale = t.log_scale && archive_[i].objectives[static_cast<std::size_t>(k)] > 0;
    const double cap = norm.ideal[k] + kObjectiveCap * norm.Scale(k), scale = norm.Scale(k);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      double v = archive_[rows[r]].objectives[static_cast<std::size_t>(k)];
      if (v > cap) v = cap + scale * std::log1p((v - cap) / scale);
      t.y[static_cast<Eigen::Index>(r)] = t.log_scale ? std::log(v) : v;
    }
    targets.push_back(std::move(t));
  }
  std::vector<std::size_t> with_failed = rows;
  with_failed.insert(with_failed.end(), failed.begin(), failed.end());
  std::sort(with_failed.begin(), with_failed.end());
  with_failed.erase(std::unique(with_failed.begin(), with_failed.end()), with_failed.end());
  const auto is_failed = [&](std::size_t i) {
    return !archive_[i].evaluation.completed || !std::isfinite(archive_[i].violation);
  };
  for (std::size_t k = 0; k < bounds_.size(); ++k) {
    const Bound& b = bounds_[k];
    Target t{"constraint " + std::to_string(k), &with_failed,
             Eigen::VectorXd(static_cast<Eigen::Index>(with_failed.size()))};
    // t = sign (ln v - ln bound) on a log scale when the bound and every
    // value are positive, sign (v - bound) / scale otherwise; t <= 0 feasible.
    t.log_scale = b.bound > 0;
    for (std::size_t i : with_failed) {
      if (!is_failed(i)) t.log_scale = t.log_scale && metric(i, b.metric) > 0;
    }
    double worst = 0.0;
    std::vector<double> values(with_failed.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t r = 0; r < with_failed.size(); ++r) {
      const std::size_t i = with_failed[r];
      if (is_failed(i)) continue;
      const double v = metric(i, b.metric);
      values[r] = std::min(kConstraintCap, t.log_scale ? b.sign * (std::log(v) - std::log(b.bound))
                                                        : b.sign * (v - b.bound) / b.scale);
      worst = std::max(worst, values[r]);
    }
    for (std::size_t r = 0; r < with_failed.size(); ++r)
      t.y[static_cast<Eigen::Index>(r)] = std::isfinite(values[r]) ? values[r] : worst + 0.5;
    t.log_scale = false;  // the latent t is Gaussian
    targets.push_back(std::move(t));
  }
  if (bounds_.empty() && !failed.empty()) {
    Target t{"completion", &with_failed, Eigen::VectorXd(static_cast<Eigen::Index>(with_failed.size()))};
    for (std::size_t r = 0; r < with_failed.size(); ++r)
      t.y[static_cast<Eigen::Index>(r)] = is_failed(with_failed[r]) ? kFailedLabel : kCompletedLabel;
    targets.push_back(std::move(t));
  }

  // The fits are independent: in parallel, each written by index.
  std::vector<MetricModel> fitted(targets.size());
  std::vector<std::pair<GpHyperparameters, long>> refits(targets.size());
  std::vector<bool> refitted(targets.size(), false);
  ParallelFor(targets.size(), threads_, [&](std::size_t j) {
    const Target& t = targets[j];
    Eigen::MatrixXd x(static_cast<Eigen::Index>(t.rows->size()), d_);
    for (std::size_t r = 0; r < t.rows->size(); ++r)
      for (int c = 0; c < d_; ++c) x(static_cast<Eigen::Index>(r), c) = archive_[(*t.rows)[r]].x[static_cast<std::size_t>(c)];
    const auto it = warm_.find(t.name);
    const long n = static_cast<long>(t.rows->size());
    if (it != warm_.end() && static_cast<double>(n) < kRefitGrowth * static_cast<double>(it->second.second)) {
      fitted[j].gp = GaussianProcess(x, t.y, it->second.first);
    } else {
      fitted[j].gp = GaussianProcess::Fit(x, t.y, GpFitOptions{}, it != warm_.end() ? &it->second.first : nullptr);
      refits[j] = {fitted[j].gp.hyperparameters(), n};
      refitted[j] = true;
    }
    fitted[j].log_scale = t.log_scale;
  });
  for (std::size_t j = 0; j < targets.size(); ++j) {
    if (refitted[j]) warm_[targets[j].name] = refits[j];

  }
  Models models;
  models.objectives = {std::move(fitted[0]), std::move(fitted[1])};
  for (std::size_t j = 2; j < fitted.size(); ++j) models.constraints.push_back(std::move(fitted[j]));
  return models;
}

bool Search::SurrogateRound(long batch) {
  const auto t0 = Clock::now();
  const Models models = FitModels();
  const std::size_t n_models = 2 + models.constraints.size();
  auto model = [&](std::size_t k) -> const MetricModel& {
    return k < 2 ? models.objectives[k] : models.constraints[k - 2];
  };
  const Normalisation norm = SearchNormalisation();
  const ObjectivePoint reference{1.0 + kReferenceMargin, 1.0 + kReferenceMargin};
  std::vector<ObjectivePoint> front;
  const std::vector<std::size_t> front_rows = CurrentFront();
  for (std::size_t i : front_rows) front.push_back(norm.Apply(archive_[i].objectives));
  front = EhviFront(front, reference);

  // ---- candidates: a fresh Sobol block, perturbations of front points, the
  // front points with one coordinate on a bound, and neighbour midpoints ----
  std::vector<std::vector<double>> candidates;
  std::vector<const char*> origin;  // which generator made each candidate (the evaluations' label)
  const char* making = "sobol";
  std::set<EvaluationCache::Key> seen;
  auto add = [&](std::vector<double> x) {
    for (double& v : x) v = std::clamp(v, 0.0, 1.0);
    EvaluationCache::Key key = EvaluationCache::MakeKey(problem_.Parameters(x));
    if (archive_index_.count(key) || !seen.insert(std::move(key)).second) return;
    candidates.push_back(std::move(x));
    origin.push_back(making);
  };
  std::uint64_t state = options_.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(rounds_);
  for (auto& x : SobolDesign(256, d_, SplitMix64(&state))) add(std::move(x));
  std::vector<std::size_t> anchors;  // at most 48 front points, evenly along the front
  const std::size_t shown = std::min<std::size_t>(front_rows.size(), 48);
  for (std::size_t k = 0; k < shown; ++k) anchors.push_back(front_rows[shown > 1 ? k * (front_rows.size() - 1) / (shown - 1) : 0]);
  auto gaussian = [&]() {
    const double u1 = UniformFromBits(SplitMix64(&state)) + 1e-300, u2 = UniformFromBits(SplitMix64(&state));
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * 3.14159265358979323846 * u2);
  };
  // Fronts of box-constrained gains often run along faces and edges of the
  // box: the bound patterns (which coordinates sit on which bound) of the
  // front points are carried over to the others, the coordinates near a
  // bound are snapped to it in every combination, and perturbations move
  // the free coordinates only as well as all of them.
  constexpr double kOnBound = 1e-9;
  constexpr double kNearBound = 0.2;
  std::map<std::vector<int>, int> patterns;  // -1 free, 0 lower, 1 upper -> count on the front
  for (std::size_t i : front_rows) {
    std::vector<int> pattern(static_cast<std::size_t>(d_), -1);
    bool any = false;
    for (int c = 0; c < d_; ++c) {
      const double v = archive_[i].x[static_cast<std::size_t>(c)];
      if (v <= kOnBound) pattern[static_cast<std::size_t>(c)] = 0;
      else if (v >= 1.0 - kOnBound) pattern[static_cast<std::size_t>(c)] = 1;
      any = any || pattern[static_cast<std::size_t>(c)] >= 0;
    }
    if (any) ++patterns[pattern];
  }
  std::vector<std::pair<int, std::vector<int>>> common;
  for (const auto& [pattern, count] : patterns) common.push_back({-count, pattern});
  std::sort(common.begin(), common.end());  // most frequent first, ties by pattern
  if (common.size() > 4) common.resize(4);
  making = "near front";
  for (std::size_t a : anchors) {
    const std::vector<double>& x0 = archive_[a].x;
    for (double scale : {0.01, 0.03, 0.1}) {
      for (int rep = 0; rep < 2; ++rep) {
        std::vector<double> x = x0, free = x0;
        for (int c = 0; c < d_; ++c) {
          const double step = scale * gaussian();
          x[static_cast<std::size_t>(c)] += step;
          const double v = x0[static_cast<std::size_t>(c)];
          if (v > kOnBound && v < 1.0 - kOnBound) free[static_cast<std::size_t>(c)] += step;
        }
        add(std::move(x));
        add(std::move(free));
      }
    }
    for (const auto& [count, pattern] : common) {
      std::vector<double> x = x0;
      for (int c = 0; c < d_; ++c) {
        if (pattern[static_cast<std::size_t>(c)] >= 0) x[static_cast<std::size_t>(c)] = pattern[static_cast<std::size_t>(c)];
      }
      add(std::move(x));
    }
    std::vector<int> near;  // coordinates within kNearBound of a bound, not on it
    for (int c = 0; c < d_ && near.size() < 6; ++c) {
      const double v = x0[static_cast<std::size_t>(c)];
      if ((v > kOnBound && v < kNearBound) || (v < 1.0 - kOnBound && v > 1.0 - kNearBound)) near.push_back(c);
    }
    for (unsigned mask = 1; mask < (1u << near.size()); ++mask) {
      std::vector<double> x = x0;
      for (std::size_t k = 0; k < near.size(); ++k) {
        if (mask & (1u << k)) x[static_cast<std::size_t>(near[k])] = x0[static_cast<std::size_t>(near[k])] < 0.5 ? 0.0 : 1.0;
      }
      add(std::move(x));
    }
    for (int i = 0; i < d_; ++i) {
      for (double bound : {0.0, 1.0}) {
        if (std::abs(x0[static_cast<std::size_t>(i)] - bound) < 1e-12) continue;
        std::vector<double> x = x0;
        x[static_cast<std::size_t>(i)] = bound;
        add(std::move(x));
      }
    }
  }
  making = "midpoint";
  for (std::size_t k = 0; k + 1 < front_rows.size(); ++k) {
    std::vector<double> x = archive_[front_rows[k]].x;
    for (int i = 0; i < d_; ++i)
      x[static_cast<std::size_t>(i)] = 0.5 * (x[static_cast<std::size_t>(i)] + archive_[front_rows[k + 1]].x[static_cast<std::size_t>(i)]);
    add(std::move(x));
  }

  // ---- predictions and the acquisition EHVI x P(feasible) ----
  auto acquisition = [&](const double* mean, const double* var, const std::vector<ObjectivePoint>& f) {
    PredictiveMarginal m[2];
    for (int k = 0; k < 2; ++k) {
      m[k].log_normal = models.objectives[static_cast<std::size_t>(k)].log_scale;
      m[k].mu = mean[k];
      m[k].sigma = std::sqrt(std::max(var[k], 0.0));
      m[k].shift = norm.ideal[k];
      m[k].scale = norm.Scale(k);
    }
    double a = ExpectedHypervolumeImprovementSorted(f, reference, m[0], m[1]);
    for (std::size_t k = 2; k < n_models; ++k)
      a *= NormalCdf(-mean[k] / std::sqrt(std::max(var[k], 1e-12)));
    return a;
  };
  // The predicted front: epsilon-constraint subproblems on the posterior
  // means, aimed at the middles of the longest gaps of the current front
  // (as the classic refinement, but solved on the surrogate), each by COBYLA
  // from the gap end; their solutions are candidates like the others.
  struct Gap {
    double length;
    std::size_t a, b;
    int bounded = 0;       // the objective bounded at the gap's middle
    double epsilon = 0.0;  // its bound (normalised)
  };
  std::vector<Gap> gaps;
  std::vector<std::vector<double>> solved;
  {
    for (std::size_t k = 0; k + 1 < front_rows.size(); ++k) {
      const ObjectivePoint fa = norm.Apply(archive_[front_rows[k]].objectives);
      const ObjectivePoint fb = norm.Apply(archive_[front_rows[k + 1]].objectives);
      gaps.push_back({std::hypot(fb[0] - fa[0], fa[1] - fb[1]), front_rows[k], front_rows[k + 1]});
    }
    std::stable_sort(gaps.begin(), gaps.end(), [](const Gap& x, const Gap& y) { return x.length > y.length; });
    if (gaps.size() > 12) gaps.resize(12);
    solved.resize(gaps.size());
    for (Gap& g : gaps) {
      const ObjectivePoint fa = norm.Apply(archive_[g.a].objectives);
      const ObjectivePoint fb = norm.Apply(archive_[g.b].objectives);
      // Bound the objective that spans the gap more at its middle; minimise the other.
      g.bounded = fa[1] - fb[1] > fb[0] - fa[0] ? 0 : 1;
      g.epsilon = 0.5 * (fa[static_cast<std::size_t>(g.bounded)] + fb[static_cast<std::size_t>(g.bounded)]);
    }
    ParallelFor(gaps.size(), threads_, [&](std::size_t g) {
      const int bounded = gaps[g].bounded;
      const double epsilon = gaps[g].epsilon;
      NloptProblem p;
      p.algorithm = NloptAlgorithm::kCobyla;
      p.lower.assign(static_cast<std::size_t>(d_), 0.0);
      p.upper.assign(static_cast<std::size_t>(d_), 1.0);
      p.x0 = archive_[bounded == 0 ? gaps[g].a : gaps[g].b].x;
      p.constraints = static_cast<int>(n_models) - 1;
      p.initial_step = std::clamp(Chebyshev(archive_[gaps[g].a].x, archive_[gaps[g].b].x), 0.01, 0.1);
      p.max_evaluations = 60;
      p.max_seconds = 10.0;
      p.xtol_abs = 1e-5;
      std::vector<double> mu(n_models), s2(n_models);
      std::vector<double> best_x;
      double best = std::numeric_limits<double>::infinity();
      p.function = [&](const double* x, double* f, double* c) {
        for (std::size_t k = 0; k < n_models; ++k) mu[k] = model(k).gp.PredictMean(x);
        ObjectivePoint t;
        for (int k = 0; k < 2; ++k) {
          const double y = models.objectives[static_cast<std::size_t>(k)].log_scale
                               ? std::exp(std::min(mu[static_cast<std::size_t>(k)], 700.0))
                               : mu[static_cast<std::size_t>(k)];
          t[static_cast<std::size_t>(k)] = (y - norm.ideal[k]) / norm.Scale(k);
        }
        // COBYLA may never return from non-finite values: keep them finite.
        auto finite = [](double v) { return std::isfinite(v) ? std::clamp(v, -1e10, 1e10) : 1e10; };
        *f = finite(t[static_cast<std::size_t>(1 - bounded)]);
        c[0] = finite(t[static_cast<std::size_t>(bounded)] - epsilon);
        for (std::size_t k = 2; k < n_models; ++k) c[k - 1] = finite(mu[k]);
        bool ok = c[0] <= 0;
        for (std::size_t k = 2; k < n_models; ++k) ok = ok && mu[k] <= 0;
        if (ok && *f < best) {
          best = *f;
          best_x.assign(x, x + d_);
        }
        return true;
      };
      NloptMinimise(p);
      solved[g] = best_x;
    });
    making = "predicted front";
    for (const auto& x : solved) {
      if (!x.empty()) add(x);
    }
  }

  // Predictions, with L^-1 k for the batch's variance updates.
  const std::size_t m = candidates.size();
  std::vector<std::vector<double>> mean(m, std::vector<double>(n_models)), var(m, std::vector<double>(n_models));
  std::vector<std::vector<Eigen::VectorXd>> v(m, std::vector<Eigen::VectorXd>(n_models));
  ParallelFor(m, threads_, [&](std::size_t j) {
    for (std::size_t k = 0; k < n_models; ++k) model(k).gp.Predict(candidates[j].data(), &mean[j][k], &var[j][k], &v[j][k]);
  });
  if (m == 0) return false;

  // ---- local searches on the true problem: COBYLA on the epsilon
  // subproblems of the longest untried gaps, started from the surrogate's
  // solution of the same subproblem (or the gap end), as many as the local
  // share of the round's budget pays for (the remainder carried over) ----
  std::vector<Task> local;
  const long local_budget = 2L * (d_ + 1);
  local_credit_ += local_share_ * static_cast<double>(batch);
  for (std::size_t g = 0; g < gaps.size() && local_credit_ >= static_cast<double>(local_budget) &&
                          batch - static_cast<long>(local.size() + 1) * local_budget >= 2;
       ++g) {
    if (!tried_gaps_.insert({gaps[g].a, gaps[g].b}).second) continue;
    Subproblem sub;
    sub.kind = SubKind::kEpsilon;
    sub.objective = 1 - gaps[g].bounded;
    sub.epsilon = gaps[g].epsilon;
    sub.norm = norm;
    Task t = LocalTask("local eps r" + std::to_string(rounds_ + 1), sub, gaps[g].bounded == 0 ? gaps[g].a : gaps[g].b,
                       local_budget, std::clamp(Chebyshev(archive_[gaps[g].a].x, archive_[gaps[g].b].x), 0.01, 0.05));
    if (!solved[g].empty()) t.start.x = solved[g];
    local.push_back(std::move(t));
    local_credit_ -= static_cast<double>(local_budget);
  }
  if (local.empty()) local_credit_ = std::min(local_credit_, static_cast<double>(local_budget));
  batch -= static_cast<long>(local.size()) * local_budget;

  // ---- the batch: greedy EHVI with a Kriging believer (the fantasy value is
  // the posterior mean, so means stay and variances shrink by the rank-one
  // update cov(j, c)^2 / var(c); the front takes the believed point) ----
  std::vector<ObjectivePoint> believed = front;
  std::vector<std::size_t> picks;
  // cov_l[k][j]: posterior covariance (after picks < l) of candidate j with pick l, model k.
  std::vector<std::vector<std::vector<double>>> covs;
  std::vector<double> score(m);
  std::vector<bool> taken(m, false);
  // One slot of each round for the expected improvement of one extreme of
  // the front (objective k below the front's minimum, times P(feasible)),
  // alternating k: the hypervolume counts improvements inside the
  // reference box of the current front only, so a front whose end lies
  // beyond it (a disconnected part, a longer tail) is found this way.
  const int extreme = rounds_ % 2;
  auto extreme_score = [&](std::size_t j) {
    PredictiveMarginal mk{models.objectives[static_cast<std::size_t>(extreme)].log_scale, mean[j][static_cast<std::size_t>(extreme)],
                          std::sqrt(std::max(var[j][static_cast<std::size_t>(extreme)], 0.0)), norm.ideal[extreme], norm.Scale(extreme)};
    double a = mk.ExpectedShortfall(0.0);
    for (std::size_t k = 2; k < n_models; ++k) a *= NormalCdf(-mean[j][k] / std::sqrt(std::max(var[j][k], 1e-12)));
    return a;
  };
  bool extreme_pick = false;
  for (long b = 0; b < batch && static_cast<std::size_t>(b) < m; ++b) {
    const bool extreme_slot = b == 0 && batch > 1 && !front.empty();
    extreme_pick = extreme_pick || extreme_slot;
    ParallelFor(m, threads_, [&](std::size_t j) {
      score[j] = taken[j] ? -1.0 : extreme_slot ? extreme_score(j) : acquisition(mean[j].data(), var[j].data(), believed);
    });
    std::size_t c = 0;
    for (std::size_t j = 1; j < m; ++j) {
      if (score[j] > score[c]) c = j;
    }
    if (taken[c]) break;
    taken[c] = true;
    picks.push_back(c);
    double pof = 1.0;
    for (std::size_t k = 2; k < n_models; ++k) pof *= NormalCdf(-mean[c][k] / std::sqrt(std::max(var[c][k], 1e-12)));
    if (pof >= 0.5) {
      PredictiveMarginal m1{models.objectives[0].log_scale, mean[c][0], 0.0, norm.ideal[0], norm.Scale(0)};
      PredictiveMarginal m2{models.objectives[1].log_scale, mean[c][1], 0.0, norm.ideal[1], norm.Scale(1)};
      believed.push_back({m1.Median(), m2.Median()});
      believed = EhviFront(believed, reference);
    }
    // Condition every model on the pick.
    std::vector<std::vector<double>> cov(n_models, std::vector<double>(m));
    ParallelFor(m, threads_, [&](std::size_t j) {
      for (std::size_t k = 0; k < n_models; ++k) {
        double cjc = model(k).gp.PosteriorCovariance(candidates[j].data(), v[j][k], candidates[c].data(), v[c][k]);
        for (std::size_t l = 0; l < covs.size(); ++l) {
          const std::size_t pl = picks[l];
          const double vl = covs[l][k][pl];
          if (vl > 1e-300) cjc -= covs[l][k][j] * covs[l][k][c] / vl;
        }
        cov[k][j] = cjc;
      }
    });
    for (std::size_t k = 0; k < n_models; ++k) {
      const double vc = cov[k][c];
      if (!(vc > 1e-300)) continue;
      for (std::size_t j = 0; j < m; ++j) var[j][k] = std::max(0.0, var[j][k] - cov[k][j] * cov[k][j] / vc);
    }
    covs.push_back(std::move(cov));
  }
  model_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  std::vector<Task> tasks;
  for (const Task& t : local) tasks.push_back(t);
  for (std::size_t c : picks) {
    Task t;
    t.kind = Task::Kind::kEvaluate;
    t.label = std::string(c == picks.front() && extreme_pick ? "extreme" : "ehvi") + " (" + origin[c] + ") r" +
              std::to_string(rounds_ + 1);
    t.points = {candidates[c]};
    t.budget = 1;
    tasks.push_back(std::move(t));
  }
  if (tasks.empty()) return false;
  const std::size_t first_new = archive_.size();
  RunRound(tasks, "surrogate");

  // What each kind of step bought: the hypervolume gained (on this round's
  // normalisation) per query, smoothed over rounds; the local searches'
  // share of the next rounds follows the ratio of the two rates.
  long queries[2] = {0, 0};  // [0] EHVI batch, [1] local searches
  for (const Task& t : tasks) queries[t.kind == Task::Kind::kLocal ? 1 : 0] += t.queries;
  std::vector<ObjectivePoint> with[2] = {front, front};
  for (std::size_t i = first_new; i < archive_.size(); ++i) {
    if (!archive_[i].feasible) continue;
    const bool is_local = archive_[i].subproblem.rfind("local", 0) == 0;
    with[is_local ? 1 : 0].push_back(norm.Apply(archive_[i].objectives));
  }
  const double hv0 = Hypervolume2D(front, reference);
  for (int k = 0; k < 2; ++k) {
    if (queries[k] == 0) continue;
    const double rate = (Hypervolume2D(with[k], reference) - hv0) / static_cast<double>(queries[k]);
    gain_rate_[k] = gain_rate_[k] < 0 ? rate : 0.5 * gain_rate_[k] + 0.5 * rate;
  }
  if (local_share_ > 0 && gain_rate_[0] >= 0 && gain_rate_[1] >= 0 && gain_rate_[0] + gain_rate_[1] > 0)
    local_share_ = std::clamp(gain_rate_[1] / (gain_rate_[0] + gain_rate_[1]), kMinLocalShare, kMaxLocalShare);
  return true;
}

void Search::SurrogateSearch() {
  const long e = options_.max_evaluations;
  Design(std::min<long>(remaining_, std::clamp<long>(e / 12, 2L * d_ + 2, 10L * d_)));
  design_size_ = static_cast<long>(archive_.size());
  // E/40 per round up to 24 (E = 960); beyond E = 1920, E/80 (fewer,
  // larger rounds: the model's cost per round grows with the archive).
  const long batch = std::clamp<long>(std::max(std::min<long>(e / 40, 24), e / 80), 4, 64);
  while (!Stopping() && remaining_ > 0) {
    // Every rank of a distributed search takes the same branch.
    if (executor_->AnyRank(SecondsLeft() <= 0)) {
      time_up_ = true;
      break;
    }
    if (!SurrogateRound(std::min(batch, remaining_))) {
      message_ = "no candidate left; " + std::to_string(remaining_) + " queries of the budget unused";
      break;
    }
  }
}

FrontSearchResult Search::Finish() {
  FrontSearchResult r;
  r.front = CurrentFront();
  if (!r.front.empty()) {
    std::vector<ObjectivePoint> points;
    for (std::size_t i : r.front) points.push_back(archive_[i].objectives);
    r.knee = r.front[KneeIndex(points)];
    r.anchors = {r.front.front(), r.front.back()};
  }
  for (const ArchiveEntry& e : archive_) {
    if (!e.feasible) ++r.infeasible;
    bool exceeded = false;
    for (double p : e.evaluation.exceeded) exceeded = exceeded || !std::isnan(p);
    if (exceeded) ++r.exceeded;
    else if (!e.evaluation.completed) ++r.not_completed;
    if (e.evaluation.status == "constraint") ++r.stopped_early;
    if (e.replayed) ++r.replayed;
  }
  r.queries = queries_;
  r.simulations = simulations_.load();
  r.rounds = rounds_;
  r.threads = threads_;
  r.nlopt_results = nlopt_results_;
  if (interrupted_) {
    r.status = SearchStatus::kInterrupted;
    r.message = "interrupted after " + std::to_string(r.simulations) + " new evaluations";
  } else if (time_up_) {
    r.status = SearchStatus::kTimeLimit;
    r.message = "stopped by the time budget (" + std::to_string(options_.max_seconds) + " s) after " +
                std::to_string(queries_) + " of " + std::to_string(options_.max_evaluations) + " queries";
  } else {
    r.status = SearchStatus::kCompleted;
    r.message = message_;
  }
  if (r.front.empty()) r.message += std::string(r.message.empty() ? "" : "; ") + "no feasible evaluation";
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - start_time_).count();
  r.surrogate_ms = model_ms_;
  r.archive = std::move(archive_);
  return r;
}

FrontSearchResult Search::Run() {
  start_time_ = Clock::now();
  if (options_.search == SearchKind::kSurrogate) {
    SurrogateSearch();
    return Finish();
  }
  Design();
  if (!Stopping()) Anchors();
  if (!Stopping()) Sweep();
  while (!Stopping() && remaining_ > 0) {
    const RefineOutcome outcome = Refine();
    if (outcome == RefineOutcome::kRan) continue;
    if (outcome == RefineOutcome::kNoGap)
      message_ = "no gap left to refine; " + std::to_string(remaining_) + " queries of the budget unused";
    break;
  }
  return Finish();
}

}  // namespace

FrontSearchResult SearchFront(const Problem& problem, const FrontSearchOptions& options,
                              EvaluationCache* cache, const FrontSearchCallbacks& callbacks) {
  Search search(problem, options, cache, callbacks);
  return search.Run();
}

}  // namespace cleggtune::tuning
