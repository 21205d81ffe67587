// The classic strategy (front_search.h, docs/tuning.md): a design, then the
// anchors of the two objectives, a sweep of `points` scalar subproblems
// (epsilon-constraint or augmented Tchebycheff) and refinement rounds of the
// front's longest gaps and its ends, each a fixed share of the budget.
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "tuning/front_strategy.h"

namespace cleggtune::tuning::internal {
namespace {

// Two starts of one subproblem are at least this far apart (max-norm in x).
constexpr double kDistinctStart = 0.15;

class ClassicStrategy : public FrontStrategy {
 public:
  StrategyOutcome Run(SearchRounds& rounds) override;

 private:
  std::vector<std::size_t> SelectStarts(const Subproblem& s, int count) const;
  void Design();
  void Anchors();
  void Sweep();
  enum class RefineOutcome { kRan, kNoBudget, kNoGap };
  RefineOutcome Refine();  // one refinement round

  const std::vector<ArchiveEntry>& archive() const { return search_->archive().entries(); }
  int d() const { return search_->dimension(); }
  const FrontSearchOptions& options() const { return search_->options(); }

  SearchRounds* search_ = nullptr;
  std::set<std::pair<std::size_t, std::size_t>> tried_gaps_;
  std::set<std::size_t> polished_ends_;
};

StrategyOutcome ClassicStrategy::Run(SearchRounds& rounds) {
  search_ = &rounds;
  StrategyOutcome outcome;
  Design();
  if (!rounds.Stopping()) Anchors();
  if (!rounds.Stopping()) Sweep();
  while (!rounds.Stopping() && rounds.remaining() > 0) {
    const RefineOutcome refined = Refine();
    if (refined == RefineOutcome::kRan) continue;
    if (refined == RefineOutcome::kNoGap)
      outcome.message = "no gap left to refine; " + std::to_string(rounds.remaining()) + " queries of the budget unused";
    break;
  }
  return outcome;
}

std::vector<std::size_t> ClassicStrategy::SelectStarts(const Subproblem& s, int count) const {
  std::vector<std::pair<std::pair<double, double>, std::size_t>> ranked;
  ranked.reserve(archive().size());
  for (std::size_t i = 0; i < archive().size(); ++i) ranked.push_back({Merit(archive()[i], s), i});
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::size_t> chosen;
  for (const auto& [merit, i] : ranked) {
    if (static_cast<int>(chosen.size()) >= count) break;
    bool distinct = true;
    for (std::size_t c : chosen) distinct = distinct && Chebyshev(archive()[i].x, archive()[c].x) >= kDistinctStart;
    if (distinct) chosen.push_back(i);
  }
  return chosen;
}

void ClassicStrategy::Design() {
  const long remaining = search_->remaining();
  const int d = search_->dimension();
  search_->Design(std::min<long>(
      remaining, std::clamp<long>(options().max_evaluations / 10, std::min<long>(2L * d + 2, remaining), 512)));
}

void ClassicStrategy::Anchors() {
  const long per_objective = std::min(search_->remaining(), options().max_evaluations / 5) / 2;
  if (per_objective < d() + 2) return;
  const Normalisation norm = search_->archive().SearchNormalisation();
  const int starts = options().starts;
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
    const std::string name = "anchor " + options().objectives[static_cast<std::size_t>(i)];
    Task g;
    g.kind = Task::Kind::kGlobalThenLocal;
    g.label = name + " (DIRECT_L+COBYLA)";
    g.sub = s;
    g.start = archive()[chosen[0]];
    g.budget = global;
    g.global_budget = global * 2 / 3;
    g.initial_step = 0.1;
    double worst = 0.0;
    for (const ArchiveEntry& e : archive()) {
      if (e.feasible) worst = std::max(worst, SubValue(e, s));
    }
    g.direct_worst = archive().empty() ? 1.0 : std::max(worst, 1.0);
    tasks.push_back(std::move(g));
    if (local >= d() + 2) {
      for (std::size_t k = 1; k < chosen.size(); ++k)
        tasks.push_back(search_->LocalTask(name + " start " + std::to_string(k + 1), s, chosen[k], local, 0.1));
    }
  }
  search_->RunRound(tasks, "anchors");
}

void ClassicStrategy::Sweep() {
  const long share = std::min(search_->remaining(), options().max_evaluations * 35 / 100);
  const long min_task = 5L * (d() + 1);
  int points = options().points;
  int starts = options().starts;
  // Fewer starts, then fewer points, when the share cannot give each local
  // search a useful budget.
  while (starts > 1 && share / (static_cast<long>(points) * starts) < min_task) --starts;
  while (points > 2 && share / points < min_task) --points;
  const long per_task = share / (static_cast<long>(points) * starts);
  if (per_task < d() + 2) return;
  const Normalisation norm = search_->archive().SearchNormalisation();
  std::vector<Task> tasks;
  for (int j = 0; j < points; ++j) {
    const double u = static_cast<double>(j) / (points - 1);
    Subproblem s;
    s.norm = norm;
    std::string label;
    if (options().method == FrontMethod::kEpsilonConstraint) {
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
      tasks.push_back(search_->LocalTask(label + " start " + std::to_string(k + 1), s, chosen[k], per_task, 0.1));
  }
  search_->RunRound(tasks, "sweep");
}

ClassicStrategy::RefineOutcome ClassicStrategy::Refine() {
  const long min_task = d() + 2;
  const long per_task = std::min<long>(search_->remaining(), 4L * (d() + 1));
  if (per_task < min_task) return RefineOutcome::kNoBudget;
  const std::vector<std::size_t> front = search_->archive().Front();
  if (front.empty()) return RefineOutcome::kNoGap;
  const Normalisation norm = search_->archive().SearchNormalisation();
  const int max_tasks = std::max(8, options().points);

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
    const ObjectivePoint fa = norm.Apply(archive()[a].objectives);
    const ObjectivePoint fb = norm.Apply(archive()[b].objectives);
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
    if (allotted + per_task > search_->remaining()) break;
    Subproblem s;
    s.norm = norm;
    const ObjectivePoint fa = norm.Apply(archive()[c.a].objectives);
    const ObjectivePoint fb = norm.Apply(archive()[c.b].objectives);
    std::size_t start = c.a;
    double step = 0.05;
    std::string label;
    if (c.kind == 1) {
      // min f2 s.t. f1 <= f1 of the min-f1 end.
      polished_ends_.insert(c.a);
      s.kind = SubKind::kEpsilon;
      s.objective = 1;
      s.epsilon = fa[0];
      label = "polish end " + options().objectives[0];
    } else if (c.kind == 2) {
      polished_ends_.insert(c.a);
      s.kind = SubKind::kEpsilon;
      s.objective = 0;
      s.epsilon = fa[1];
      label = "polish end " + options().objectives[1];
    } else {
      tried_gaps_.insert({c.a, c.b});
      step = std::clamp(Chebyshev(archive()[c.a].x, archive()[c.b].x), 0.01, 0.1);
      const ObjectivePoint mid{(fa[0] + fb[0]) / 2, (fa[1] + fb[1]) / 2};
      if (options().method == FrontMethod::kEpsilonConstraint) {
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
        start = SubValue(archive()[c.a], s) <= SubValue(archive()[c.b], s) ? c.a : c.b;
        label = "refine tch";
      }
    }
    tasks.push_back(search_->LocalTask(label + " r" + std::to_string(search_->rounds() + 1), s, start, per_task, step));
    allotted += per_task;
  }
  if (tasks.empty()) return RefineOutcome::kNoBudget;
  search_->RunRound(tasks, "refine");
  return RefineOutcome::kRan;
}

}  // namespace

std::unique_ptr<FrontStrategy> MakeClassicStrategy() { return std::make_unique<ClassicStrategy>(); }

}  // namespace cleggtune::tuning::internal
