#include "tuning/front_rounds.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "cleggtune/exec/task_executor.h"
#include "cleggtune/tuning/design.h"
#include "tuning/archive_codec.h"
#include "tuning/nlopt_search.h"

namespace cleggtune::tuning::internal {
namespace {

const FrontSearchOptions& Validated(const Problem& problem, const FrontSearchOptions& options) {
  std::string error;
  if (!options.IsValid(problem, &error)) throw std::invalid_argument("front search: " + error);
  return options;
}

int MetricIndex(const std::vector<std::string>& names, const std::string& m) {
  return static_cast<int>(std::find(names.begin(), names.end(), m) - names.begin());
}

FrontArchive MakeArchive(const Problem& problem, const FrontSearchOptions& options) {
  const std::vector<std::string> names = problem.MetricNames();
  std::vector<Bound> bounds;
  for (const MetricConstraint& c : options.constraints) {
    if (c.max) bounds.push_back({MetricIndex(names, c.metric), *c.max, 1.0, *c.max != 0 ? std::abs(*c.max) : 1.0});
    if (c.min) bounds.push_back({MetricIndex(names, c.metric), *c.min, -1.0, *c.min != 0 ? std::abs(*c.min) : 1.0});
  }
  return FrontArchive({MetricIndex(names, options.objectives[0]), MetricIndex(names, options.objectives[1])},
                      std::move(bounds));
}

}  // namespace

// The tasks of one lockstep group and their pending queries: each task runs
// on its own thread and blocks in Query until the group (RunGroup, on the
// executor's thread) has answered every query its tasks asked in this
// generation, all at once (EvaluateGeneration). Only the group's thread
// evaluates, emits and touches the cache; a task's thread only its Task.
class Lockstep {
 public:
  struct Slot {
    Task* task = nullptr;
    // Set by the task's thread.
    bool asking = false;
    bool finished = false;
    std::vector<double> x;
    std::vector<double> parameters;
    EvaluationCache::Key key;
    // Set by the group.
    bool answered = false;
    bool ok = false;
    Evaluation evaluation;
    bool preloaded = false;
    bool computed = false;
    std::exception_ptr error;
  };
  explicit Lockstep(const std::vector<Task*>& tasks) : slots(tasks.size()) {
    for (std::size_t i = 0; i < tasks.size(); ++i) slots[i].task = tasks[i];
  }
  std::mutex mutex;
  std::condition_variable to_group;
  std::condition_variable to_tasks;
  std::vector<Slot> slots;
  std::size_t waiting = 0;  // slots asking or finished
  // What the group evaluated (or replayed) in this round, for its later
  // queries: never another group's values, whose batches may differ.
  std::map<EvaluationCache::Key, std::pair<Evaluation, bool>> local;  // evaluation, preloaded
};

SearchRounds::SearchRounds(const Problem& problem, const FrontSearchOptions& options, EvaluationCache* cache,
                           const FrontSearchCallbacks& callbacks)
    : problem_(problem),
      options_(Validated(problem, options)),
      callbacks_(callbacks),
      d_(problem.Dimension()),
      archive_(MakeArchive(problem, options)) {
  cache_ = cache ? cache : &own_cache_;
  limits_ = LimitsOf(options_, problem_);
  threads_ = options_.threads > 0 ? options_.threads
                                  : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  executor_ = options_.executor ? options_.executor : &ProcessExecutor();
  remaining_ = options_.max_evaluations;
  start_time_ = Clock::now();
  if (options_.clock) budget_start_ = options_.clock();
}

double SearchRounds::SecondsLeft() const {
  const double elapsed = options_.clock ? options_.clock() - budget_start_
                                        : std::chrono::duration<double>(Clock::now() - start_time_).count();
  return options_.max_seconds - elapsed;
}

bool SearchRounds::SetTimeLimit(NloptProblem* p) {
  const double left = SecondsLeft();
  if (left <= 0) {
    time_up_ = true;
    return false;
  }
  p->max_seconds = std::max(left, 1e-3);
  return true;
}

bool SearchRounds::Query(Task& task, const double* xp, ArchiveEntry* out) {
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
  if (task.lockstep) {
    // Ask the group, which answers the generation's queries together.
    Lockstep& g = *task.lockstep;
    Lockstep::Slot& slot = g.slots[static_cast<std::size_t>(task.slot)];
    {
      std::unique_lock<std::mutex> lock(g.mutex);
      slot.x = x;
      slot.parameters = parameters;
      slot.key = key;
      slot.asking = true;
      ++g.waiting;
      g.to_group.notify_one();
      g.to_tasks.wait(lock, [&slot] { return slot.answered; });
      slot.answered = false;
    }
    if (slot.error) {
      std::exception_ptr error = slot.error;
      slot.error = nullptr;
      std::rethrow_exception(error);
    }
    if (!slot.ok) return false;
    e = slot.evaluation;
    preloaded = slot.preloaded;
    computed = slot.computed;
  } else if (!cache_->FindOrReserve(key, &e, &preloaded)) {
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
        ArchiveEntry fresh = archive_.MakeEntry(x, parameters, e);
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
  ArchiveEntry entry = archive_.MakeEntry(x, std::move(parameters), e);
  entry.subproblem = task.label;
  entry.replayed = preloaded;
  task.evals.push_back(entry);
  task.computed.push_back(computed);
  if (out) *out = std::move(entry);
  return true;
}

Task SearchRounds::LocalTask(std::string label, const Subproblem& s, std::size_t start, long budget,
                             double initial_step) const {
  Task t;
  t.kind = Task::Kind::kLocal;
  t.label = std::move(label);
  t.sub = s;
  t.start = archive_.entries()[start];
  t.budget = budget;
  t.initial_step = initial_step;
  return t;
}

void SearchRounds::RunCobyla(Task& task, const ArchiveEntry& start, long budget) {
  if (budget <= 0 || Stopping()) return;
  const Subproblem& s = task.sub;
  const bool tchebycheff = s.kind == SubKind::kTchebycheff;
  const int n = d_ + (tchebycheff ? 1 : 0);
  const int m_extra = s.kind == SubKind::kEpsilon ? 1 : tchebycheff ? 2 : 0;
  const int m = static_cast<int>(archive_.bounds().size()) + m_extra;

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
    const std::vector<double> g = ConstraintValues(e, archive_.bounds());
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
  const NloptOutcome outcome = NloptMinimise(p);
  task.nlopt_results.push_back(outcome.algorithm + " " + outcome.result);
}

void SearchRounds::RunDirect(Task& task, long budget) {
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
  const NloptOutcome outcome = NloptMinimise(p);
  task.nlopt_results.push_back(outcome.algorithm + " " + outcome.result);
}

void SearchRounds::RunTask(Task& task) {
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

void SearchRounds::RunGroup(const std::vector<Task*>& group, TaskContext& context) {
  Lockstep g(group);
  std::vector<std::thread> threads;
  threads.reserve(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) {
    Task& t = *group[i];
    t.lockstep = &g;
    t.slot = static_cast<int>(i);
    t.context = &context;
    threads.emplace_back([this, &t, &g] {
      RunTask(t);  // catches into t.error
      {
        std::lock_guard<std::mutex> lock(g.mutex);
        g.slots[static_cast<std::size_t>(t.slot)].finished = true;
        ++g.waiting;
      }
      g.to_group.notify_one();
    });
  }
  for (;;) {
    std::vector<int> asking;
    {
      std::unique_lock<std::mutex> lock(g.mutex);
      g.to_group.wait(lock, [&g] { return g.waiting == g.slots.size(); });
      for (std::size_t i = 0; i < g.slots.size(); ++i) {
        if (g.slots[i].asking) asking.push_back(static_cast<int>(i));
      }
    }
    if (asking.empty()) break;  // every task finished
    EvaluateGeneration(g, asking, context);
    {
      std::lock_guard<std::mutex> lock(g.mutex);
      for (int i : asking) {
        g.slots[static_cast<std::size_t>(i)].asking = false;
        g.slots[static_cast<std::size_t>(i)].answered = true;
      }
      g.waiting -= asking.size();
    }
    g.to_tasks.notify_all();
  }
  for (std::thread& th : threads) th.join();
  for (Task* t : group) {
    t->lockstep = nullptr;
    t->context = nullptr;
  }
}

void SearchRounds::EvaluateGeneration(Lockstep& g, const std::vector<int>& asking, TaskContext& context) {
  // The distinct keys to evaluate, in slot order: a key the group evaluated
  // earlier in the round, or one the archive held before it (also when
  // replayed from evaluations.csv), is answered as it stands. A replayed key
  // first met in this round is a member of the batch as it was in the
  // session that computed it: when the batch has new members it runs whole
  // and the replayed members take its values, so that a resumed search
  // equals an uninterrupted one; when all are replayed nothing runs.
  struct Member {
    int slot;
    bool preloaded;
    Evaluation replay;
    bool dropped = false;
  };
  std::vector<Member> members;
  std::map<EvaluationCache::Key, std::size_t> member_of;
  std::vector<std::pair<int, std::size_t>> waits;  // slot, member
  for (int i : asking) {
    Lockstep::Slot& s = g.slots[static_cast<std::size_t>(i)];
    s.ok = true;
    s.error = nullptr;
    s.preloaded = false;
    s.computed = false;
    if (const auto it = g.local.find(s.key); it != g.local.end()) {
      s.evaluation = it->second.first;
      s.preloaded = it->second.second;
      continue;
    }
    Evaluation e;
    bool pre = false;
    const bool found = cache_->Find(s.key, &e, &pre);
    if (found && (!pre || archive_.Contains(s.key))) {
      s.evaluation = std::move(e);
      s.preloaded = pre;
      continue;
    }
    const auto [it, fresh] = member_of.emplace(s.key, members.size());
    if (fresh) members.push_back({i, found, found ? std::move(e) : Evaluation{}});
    waits.emplace_back(i, it->second);
  }
  bool any_new = false;
  for (Member& m : members) {
    if (m.preloaded) continue;
    // A key another group of this round evaluates too is evaluated here as
    // well (each group's batches are its own) but counted once.
    bool first = true;
    {
      std::lock_guard<std::mutex> lock(round_mutex_);
      first = round_keys_.insert(g.slots[static_cast<std::size_t>(m.slot)].key).second;
    }
    if (!first) {
      any_new = true;
      continue;
    }
    if (options_.max_new_evaluations >= 0 && new_evaluations_.fetch_add(1) >= options_.max_new_evaluations) {
      interrupted_ = true;
      m.dropped = true;
    } else {
      any_new = true;
    }
  }
  std::vector<Evaluation> values(members.size());
  if (any_new) {
    std::vector<std::vector<double>> xs;
    std::vector<std::size_t> index;
    for (std::size_t m = 0; m < members.size(); ++m) {
      if (members[m].dropped) continue;
      xs.push_back(g.slots[static_cast<std::size_t>(members[m].slot)].x);
      index.push_back(m);
    }
    try {
      std::vector<Evaluation> evaluated = problem_.EvaluateBatchWithin(xs, limits_);
      for (std::size_t j = 0; j < index.size(); ++j) values[index[j]] = std::move(evaluated.at(j));
      for (std::size_t m : index) {
        const Lockstep::Slot& s = g.slots[static_cast<std::size_t>(members[m].slot)];
        // To the root's OnRecord at once (evaluations.csv is appended as they come).
        if (!members[m].preloaded && (callbacks_.on_new_evaluation || executor_->ranks() > 1)) {
          ArchiveEntry fresh = archive_.MakeEntry(s.x, s.parameters, values[m]);
          fresh.subproblem = s.task->label;
          context.Emit(Encode(fresh));
        }
      }
    } catch (...) {
      const std::exception_ptr error = std::current_exception();
      for (const auto& [i, m] : waits) g.slots[static_cast<std::size_t>(i)].error = error;
      return;
    }
  } else {
    for (std::size_t m = 0; m < members.size(); ++m) {
      if (members[m].preloaded) values[m] = members[m].replay;
    }
  }
  for (std::size_t m = 0; m < members.size(); ++m) {
    if (!members[m].dropped) g.local[g.slots[static_cast<std::size_t>(members[m].slot)].key] = {values[m], members[m].preloaded};
  }
  for (const auto& [i, m] : waits) {
    Lockstep::Slot& s = g.slots[static_cast<std::size_t>(i)];
    if (members[m].dropped) {
      s.ok = false;
      continue;
    }
    s.evaluation = values[m];
    s.preloaded = members[m].preloaded;
    s.computed = !members[m].preloaded && members[m].slot == i;
  }
}

void SearchRounds::RunRound(std::vector<Task>& tasks, const std::string& phase) {
  if (tasks.empty()) return;
  ++rounds_;
  const std::size_t batch = static_cast<std::size_t>(std::max(1, problem_.BatchSize()));
  if (batch > 1) {
    RunLockstepRound(tasks, batch);
  } else {
    RunTasks(tasks);
  }
  MergeRound(tasks, phase);
}

void SearchRounds::RunLockstepRound(std::vector<Task>& tasks, std::size_t batch) {
  // The partition is a function of the task list alone: consecutive tasks
  // in task order, ceil(T / batch) groups, but at least two when the round
  // has two tasks (so that a short round still keeps two threads busy),
  // sized evenly. Each group's batches then depend only on its own tasks,
  // whatever thread or rank runs it and whenever.
  round_keys_.clear();
  const std::size_t T = tasks.size();
  const std::size_t n_groups = std::max((T + batch - 1) / batch, std::min<std::size_t>(T, 2));
  const std::size_t per = (T + n_groups - 1) / n_groups;
  std::vector<std::vector<Task*>> groups;
  for (std::size_t first = 0; first < T; first += per) {
    std::vector<Task*> g;
    for (std::size_t i = first; i < std::min(T, first + per); ++i) g.push_back(&tasks[i]);
    groups.push_back(std::move(g));
  }
  std::vector<ExecutorTask> jobs(groups.size());
  for (std::size_t j = 0; j < groups.size(); ++j) {
    const std::vector<Task*>& g = groups[j];
    for (const Task* t : g) jobs[j].cost += static_cast<double>(t->budget);
    jobs[j].run = [this, &g](TaskContext& context) {
      RunGroup(g, context);
      for (Task* t : g) {
        if (t->error) std::rethrow_exception(t->error);
      }
    };
    jobs[j].result = [&g](ByteCodec& c) {
      for (Task* t : g) CodeAll(c, t->evals, t->computed, t->queries, t->nlopt_results);
    };
  }
  RunSpec spec;
  spec.threads = threads_;
  spec.stop_on_cancel = false;  // Query polls the flag: the round ends as interrupted
  spec.on_record = [this](const std::string& record) { return OnRecord(record); };
  executor_->Run(jobs, spec);
}

void SearchRounds::RunTasks(std::vector<Task>& tasks) {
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
}

void SearchRounds::MergeRound(std::vector<Task>& tasks, const std::string& phase) {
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
      // A replayed entry that a lockstep batch evaluated again holds the
      // batch's value: the cache answers later rounds with it too.
      if (e.replayed && !archive_.Contains(key)) cache_->Preload(key, e.evaluation);
      archive_.Add(std::move(key), std::move(e));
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
    progress.front_size = archive_.Front().size();
    progress.model_seconds = model_seconds_;
    callbacks_.on_progress(progress);
  }
}

bool SearchRounds::OnRecord(const std::string& record) {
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

void SearchRounds::Design(long n_design) {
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

FrontSearchResult SearchRounds::Finish(const std::string& message, double surrogate_ms) {
  FrontSearchResult r;
  r.front = archive_.Front();
  if (!r.front.empty()) {
    std::vector<ObjectivePoint> points;
    for (std::size_t i : r.front) points.push_back(archive_.entries()[i].objectives);
    r.knee = r.front[KneeIndex(points)];
    r.anchors = {r.front.front(), r.front.back()};
  }
  for (const ArchiveEntry& e : archive_.entries()) {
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
    r.message = message;
  }
  if (r.front.empty()) r.message += std::string(r.message.empty() ? "" : "; ") + "no feasible evaluation";
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - start_time_).count();
  r.surrogate_ms = surrogate_ms;
  r.archive = archive_.TakeEntries();
  return r;
}

}  // namespace cleggtune::tuning::internal
