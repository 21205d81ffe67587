// The surrogate strategy (front_search.h, docs/tuning.md): a design, then
// rounds of a batch chosen on Gaussian-process models of the objectives and
// constraints (surrogate.h) refitted from the archive each round, greedily
// by expected hypervolume improvement times the probability of feasibility
// (Kriging believer), one slot per round for an extreme of the front, and
// local COBYLA searches of the front's longest gaps started from the
// surrogate's solutions, with a budget share that follows the hypervolume
// each kind of step gained per evaluation.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/byte_codec.h"
#include "cleggtune/common/rng.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/tuning/design.h"
#include "cleggtune/tuning/surrogate.h"
#include "tuning/front_strategy.h"
#include "tuning/nlopt_search.h"

namespace cleggtune::tuning::internal {
namespace {

using Clock = std::chrono::steady_clock;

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

// The batch is chosen greedily among the candidates of highest acquisition
// before the first pick (the shortlist): this many per pick of the batch,
// at least kMinShortlist. The acquisition of the others is scored once.
constexpr std::size_t kShortlistPerPick = 2;
constexpr std::size_t kMinShortlist = 64;
// Midpoints of neighbouring front points among the candidates, at most.
constexpr std::size_t kMaxMidpoints = 128;
// Candidates are predicted in blocks of this many (one blocked triangular
// solve per block and model; a block is one task of the executor).
constexpr std::size_t kPredictionBlock = 64;

// Runs job(i) for i < n once through the executor: on this process's
// threads, or split over the ranks of a distributed search (each job on one
// rank; `code(c, i)` writes job i's outputs there and reads them on the
// others), so the model's work is shared instead of repeated on every rank.
// Every job runs even when an interruption is requested (they are short);
// the steps after it see the cancellation flag as before.
void Distribute(SearchRounds& search, std::size_t n, const std::function<double(std::size_t)>& cost,
                const std::function<void(std::size_t)>& job, const std::function<void(ByteCodec&, std::size_t)>& code) {
  if (n == 0) return;
  std::vector<ExecutorTask> tasks(n);
  for (std::size_t i = 0; i < n; ++i) {
    tasks[i].cost = cost(i);
    tasks[i].run = [&job, i](TaskContext&) { job(i); };
    tasks[i].result = [&code, i](ByteCodec& c) { code(c, i); };
  }
  RunSpec spec;
  spec.threads = search.threads();
  spec.stop_on_cancel = false;
  search.executor().Run(tasks, spec);
}

void CodeDoubles(ByteCodec& c, double* data, std::size_t n) { c.Raw(data, n * sizeof(double)); }

double EpsilonDistance(const ObjectivePoint& f, const std::vector<ObjectivePoint>& front) {
  double best = std::numeric_limits<double>::infinity();
  for (const ObjectivePoint& p : front) best = std::min(best, std::max(f[0] - p[0], f[1] - p[1]));
  return best;
}

class SurrogateStrategy : public FrontStrategy {
 public:
  StrategyOutcome Run(SearchRounds& rounds) override;

 private:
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

  const std::vector<ArchiveEntry>& archive() const { return search_->archive().entries(); }
  int d() const { return search_->dimension(); }
  const FrontSearchOptions& options() const { return search_->options(); }

  SearchRounds* search_ = nullptr;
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
  std::set<std::pair<std::size_t, std::size_t>> tried_gaps_;
};

std::vector<std::size_t> SurrogateStrategy::TrainingRows() const {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < archive().size(); ++i) {
    const ArchiveEntry& e = archive()[i];
    if (!std::isfinite(FailureProgress(e.evaluation)) && std::isfinite(e.objectives[0]) &&
        std::isfinite(e.objectives[1]))
      rows.push_back(i);
  }
  if (rows.size() <= kMaxTrainingPoints) return rows;
  // The design (the archive's first entries) keeps the model global; the
  // rest are the points nearest the front (additive epsilon distance in
  // normalised units), ties by archive order; then back to archive order.
  const Normalisation norm = search_->archive().SearchNormalisation();
  std::vector<ObjectivePoint> front;
  for (std::size_t i : search_->archive().Front()) front.push_back(norm.Apply(archive()[i].objectives));
  std::vector<std::size_t> kept, rest;
  for (std::size_t i : rows) (static_cast<long>(i) < design_size_ ? kept : rest).push_back(i);
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t i : rest) ranked.push_back({EpsilonDistance(norm.Apply(archive()[i].objectives), front), i});
  std::sort(ranked.begin(), ranked.end());
  for (const auto& [distance, i] : ranked) {
    if (kept.size() >= kMaxTrainingPoints) break;
    kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

SurrogateStrategy::Models SurrogateStrategy::FitModels() {
  const std::vector<std::size_t> rows = TrainingRows();
  // Runs that stopped early train the constraint models only (their metrics
  // are partial): as at least as infeasible as the worst completed run.
  std::vector<std::size_t> failed;
  for (std::size_t i = 0; i < archive().size() && failed.size() < kMaxTrainingPoints / 3; ++i) {
    if (!archive()[i].evaluation.completed || !std::isfinite(archive()[i].violation)) failed.push_back(i);
  }
  struct Target {
    std::string name;
    const std::vector<std::size_t>* rows;
    Eigen::VectorXd y;
    bool log_scale = false;
  };
  std::vector<Target> targets;
  const auto metric = [&](std::size_t i, int m) {
    return archive()[i].evaluation.metrics[static_cast<std::size_t>(m)];
  };
  // Values far worse than the front (e.g. a loop that oscillates: IAE 100
  // times the front's) are compressed beyond f~ = kObjectiveCap (in the
  // front's normalised units): v -> c + s log(1 + (v - c) / s), c the cap, s
  // the front's range, before the log scale. A stationary GP cannot fit such
  // a cliff without short length scales everywhere; the compressed values
  // keep their order, so the model still sees the way down.
  const Normalisation norm = search_->archive().SearchNormalisation();
  for (int k = 0; k < 2; ++k) {
    Target t{"objective " + std::to_string(k), &rows, Eigen::VectorXd(static_cast<Eigen::Index>(rows.size()))};
    t.log_scale = true;
    for (std::size_t i : rows) t.log_scale = t.log_scale && archive()[i].objectives[static_cast<std::size_t>(k)] > 0;
    const double cap = norm.ideal[k] + kObjectiveCap * norm.Scale(k), scale = norm.Scale(k);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      double v = archive()[rows[r]].objectives[static_cast<std::size_t>(k)];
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
    return !archive()[i].evaluation.completed || !std::isfinite(archive()[i].violation);
  };
  for (std::size_t k = 0; k < search_->archive().bounds().size(); ++k) {
    const Bound& b = search_->archive().bounds()[k];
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
  if (search_->archive().bounds().empty() && !failed.empty()) {
    Target t{"completion", &with_failed, Eigen::VectorXd(static_cast<Eigen::Index>(with_failed.size()))};
    for (std::size_t r = 0; r < with_failed.size(); ++r)
      t.y[static_cast<Eigen::Index>(r)] = is_failed(with_failed[r]) ? kFailedLabel : kCompletedLabel;
    targets.push_back(std::move(t));
  }

  // The hyperparameter fits are independent: one task each (split over the
  // ranks of a distributed search), each written by index; then every rank
  // builds the posteriors from them.
  std::vector<Eigen::MatrixXd> inputs(targets.size());
  std::vector<GpHyperparameters> chosen(targets.size());
  std::vector<std::size_t> refit;  // targets whose hyperparameters are refitted
  for (std::size_t j = 0; j < targets.size(); ++j) {
    const Target& t = targets[j];
    Eigen::MatrixXd& x = inputs[j];
    x.resize(static_cast<Eigen::Index>(t.rows->size()), d());
    for (std::size_t r = 0; r < t.rows->size(); ++r)
      for (int c = 0; c < d(); ++c) x(static_cast<Eigen::Index>(r), c) = archive()[(*t.rows)[r]].x[static_cast<std::size_t>(c)];
    const auto it = warm_.find(t.name);
    const long n = static_cast<long>(t.rows->size());
    if (it != warm_.end() && static_cast<double>(n) < kRefitGrowth * static_cast<double>(it->second.second)) {
      chosen[j] = it->second.first;
    } else {
      refit.push_back(j);
    }
  }
  Distribute(
      *search_, refit.size(), [&](std::size_t i) { return static_cast<double>(targets[refit[i]].rows->size()); },
      [&](std::size_t i) {
        const std::size_t j = refit[i];
        const auto it = warm_.find(targets[j].name);
        chosen[j] = GaussianProcess::FitHyperparameters(inputs[j], targets[j].y, GpFitOptions{},
                                                        it != warm_.end() ? &it->second.first : nullptr);
      },
      [&](ByteCodec& c, std::size_t i) {
        GpHyperparameters& h = chosen[refit[i]];
        CodeAll(c, h.log_length, h.log_signal_variance, h.log_noise_variance);
      });
  std::vector<MetricModel> fitted(targets.size());
  ParallelFor(targets.size(), search_->threads(), [&](std::size_t j) {
    fitted[j].gp = GaussianProcess(inputs[j], targets[j].y, chosen[j]);
    fitted[j].log_scale = targets[j].log_scale;
  });
  for (std::size_t j : refit) warm_[targets[j].name] = {fitted[j].gp.hyperparameters(), static_cast<long>(targets[j].rows->size())};
  Models models;
  models.objectives = {std::move(fitted[0]), std::move(fitted[1])};
  for (std::size_t j = 2; j < fitted.size(); ++j) models.constraints.push_back(std::move(fitted[j]));
  return models;
}

bool SurrogateStrategy::SurrogateRound(long batch) {
  const auto t0 = Clock::now();
  const Models models = FitModels();
  const std::size_t n_models = 2 + models.constraints.size();
  auto model = [&](std::size_t k) -> const MetricModel& {
    return k < 2 ? models.objectives[k] : models.constraints[k - 2];
  };
  const Normalisation norm = search_->archive().SearchNormalisation();
  const ObjectivePoint reference{1.0 + kReferenceMargin, 1.0 + kReferenceMargin};
  std::vector<ObjectivePoint> front;
  const std::vector<std::size_t> front_rows = search_->archive().Front();
  for (std::size_t i : front_rows) front.push_back(norm.Apply(archive()[i].objectives));
  front = EhviFront(front, reference);

  // ---- candidates: a fresh Sobol block, perturbations of front points, the
  // front points with one coordinate on a bound, and neighbour midpoints ----
  std::vector<std::vector<double>> candidates;
  std::vector<const char*> origin;  // which generator made each candidate (the evaluations' label)
  const char* making = "sobol";
  std::set<EvaluationCache::Key> seen;
  auto add = [&](std::vector<double> x) {
    for (double& v : x) v = std::clamp(v, 0.0, 1.0);
    EvaluationCache::Key key = EvaluationCache::MakeKey(search_->problem().Parameters(x));
    if (search_->archive().Contains(key) || !seen.insert(std::move(key)).second) return;
    candidates.push_back(std::move(x));
    origin.push_back(making);
  };
  std::uint64_t state = options().seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(search_->rounds());
  for (auto& x : SobolDesign(256, d(), SplitMix64(&state))) add(std::move(x));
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
    std::vector<int> pattern(static_cast<std::size_t>(d()), -1);
    bool any = false;
    for (int c = 0; c < d(); ++c) {
      const double v = archive()[i].x[static_cast<std::size_t>(c)];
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
    const std::vector<double>& x0 = archive()[a].x;
    for (double scale : {0.01, 0.03, 0.1}) {
      for (int rep = 0; rep < 2; ++rep) {
        std::vector<double> x = x0, free = x0;
        for (int c = 0; c < d(); ++c) {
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
      for (int c = 0; c < d(); ++c) {
        if (pattern[static_cast<std::size_t>(c)] >= 0) x[static_cast<std::size_t>(c)] = pattern[static_cast<std::size_t>(c)];
      }
      add(std::move(x));
    }
    std::vector<int> near;  // coordinates within kNearBound of a bound, not on it
    for (int c = 0; c < d() && near.size() < 6; ++c) {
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
    for (int i = 0; i < d(); ++i) {
      for (double bound : {0.0, 1.0}) {
        if (std::abs(x0[static_cast<std::size_t>(i)] - bound) < 1e-12) continue;
        std::vector<double> x = x0;
        x[static_cast<std::size_t>(i)] = bound;
        add(std::move(x));
      }
    }
  }
  // Midpoints of neighbours on the front: of at most kMaxMidpoints pairs,
  // evenly along it (a front of a large budget has hundreds of points).
  making = "midpoint";
  const std::size_t pairs = front_rows.size() > 1 ? front_rows.size() - 1 : 0;
  const std::size_t shown_pairs = std::min(pairs, kMaxMidpoints);
  for (std::size_t p = 0; p < shown_pairs; ++p) {
    const std::size_t k = shown_pairs > 1 ? p * (pairs - 1) / (shown_pairs - 1) : 0;
    std::vector<double> x = archive()[front_rows[k]].x;
    for (int i = 0; i < d(); ++i)
      x[static_cast<std::size_t>(i)] = 0.5 * (x[static_cast<std::size_t>(i)] + archive()[front_rows[k + 1]].x[static_cast<std::size_t>(i)]);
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
      const ObjectivePoint fa = norm.Apply(archive()[front_rows[k]].objectives);
      const ObjectivePoint fb = norm.Apply(archive()[front_rows[k + 1]].objectives);
      gaps.push_back({std::hypot(fb[0] - fa[0], fa[1] - fb[1]), front_rows[k], front_rows[k + 1]});
    }
    std::stable_sort(gaps.begin(), gaps.end(), [](const Gap& x, const Gap& y) { return x.length > y.length; });
    if (gaps.size() > 12) gaps.resize(12);
    solved.resize(gaps.size());
    for (Gap& g : gaps) {
      const ObjectivePoint fa = norm.Apply(archive()[g.a].objectives);
      const ObjectivePoint fb = norm.Apply(archive()[g.b].objectives);
      // Bound the objective that spans the gap more at its middle; minimise the other.
      g.bounded = fa[1] - fb[1] > fb[0] - fa[0] ? 0 : 1;
      g.epsilon = 0.5 * (fa[static_cast<std::size_t>(g.bounded)] + fb[static_cast<std::size_t>(g.bounded)]);
    }
    Distribute(*search_, gaps.size(), [](std::size_t) { return 1.0; }, [&](std::size_t g) {
      const int bounded = gaps[g].bounded;
      const double epsilon = gaps[g].epsilon;
      NloptProblem p;
      p.algorithm = NloptAlgorithm::kCobyla;
      p.lower.assign(static_cast<std::size_t>(d()), 0.0);
      p.upper.assign(static_cast<std::size_t>(d()), 1.0);
      p.x0 = archive()[bounded == 0 ? gaps[g].a : gaps[g].b].x;
      p.constraints = static_cast<int>(n_models) - 1;
      p.initial_step = std::clamp(Chebyshev(archive()[gaps[g].a].x, archive()[gaps[g].b].x), 0.01, 0.1);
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
          best_x.assign(x, x + d());
        }
        return true;
      };
      NloptMinimise(p);
      solved[g] = best_x;
    }, [&](ByteCodec& c, std::size_t g) { Code(c, solved[g]); });
    making = "predicted front";
    for (const auto& x : solved) {
      if (!x.empty()) add(x);
    }
  }

  // One slot of each round for the expected improvement of one extreme of
  // the front (objective k below the front's minimum, times P(feasible)),
  // alternating k: the hypervolume counts improvements inside the
  // reference box of the current front only, so a front whose end lies
  // beyond it (a disconnected part, a longer tail) is found this way.
  const int extreme = search_->rounds() % 2;
  auto extreme_score = [&](const double* mean, const double* var) {
    PredictiveMarginal mk{models.objectives[static_cast<std::size_t>(extreme)].log_scale, mean[extreme],
                          std::sqrt(std::max(var[extreme], 0.0)), norm.ideal[extreme], norm.Scale(extreme)};
    double a = mk.ExpectedShortfall(0.0);
    for (std::size_t k = 2; k < n_models; ++k) a *= NormalCdf(-mean[k] / std::sqrt(std::max(var[k], 1e-12)));
    return a;
  };

  // Predictions and both scores before any pick, in blocks of candidates
  // (one task each, split over the ranks of a distributed search).
  const std::size_t m = candidates.size();
  if (m == 0) return false;
  std::vector<std::vector<double>> mean(m, std::vector<double>(n_models)), var(m, std::vector<double>(n_models));
  std::vector<double> first_score(m), first_extreme(m);
  const std::size_t blocks = (m + kPredictionBlock - 1) / kPredictionBlock;
  auto block_points = [&](std::size_t first, std::size_t end, const std::vector<std::size_t>* which) {
    Eigen::MatrixXd points(d(), static_cast<Eigen::Index>(end - first));
    for (std::size_t j = first; j < end; ++j) {
      const std::vector<double>& x = candidates[which ? (*which)[j] : j];
      for (int c = 0; c < d(); ++c) points(c, static_cast<Eigen::Index>(j - first)) = x[static_cast<std::size_t>(c)];
    }
    return points;
  };
  Distribute(
      *search_, blocks, [](std::size_t) { return 1.0; },
      [&](std::size_t b) {
        const std::size_t first = b * kPredictionBlock, end = std::min(m, first + kPredictionBlock);
        const Eigen::MatrixXd points = block_points(first, end, nullptr);
        Eigen::VectorXd mu, s2;
        for (std::size_t k = 0; k < n_models; ++k) {
          model(k).gp.PredictBlock(points, &mu, &s2);
          for (std::size_t j = first; j < end; ++j) {
            mean[j][k] = mu[static_cast<Eigen::Index>(j - first)];
            var[j][k] = s2[static_cast<Eigen::Index>(j - first)];
          }
        }
        for (std::size_t j = first; j < end; ++j) {
          first_score[j] = acquisition(mean[j].data(), var[j].data(), front);
          first_extreme[j] = extreme_score(mean[j].data(), var[j].data());
        }
      },
      [&](ByteCodec& c, std::size_t b) {
        const std::size_t first = b * kPredictionBlock, end = std::min(m, first + kPredictionBlock);
        for (std::size_t j = first; j < end; ++j) {
          CodeDoubles(c, mean[j].data(), n_models);
          CodeDoubles(c, var[j].data(), n_models);
          CodeAll(c, first_score[j], first_extreme[j]);
        }
      });

  // ---- local searches on the true problem: COBYLA on the epsilon
  // subproblems of the longest untried gaps, started from the surrogate's
  // solution of the same subproblem (or the gap end), as many as the local
  // share of the round's budget pays for (the remainder carried over) ----
  std::vector<Task> local;
  const long local_budget = 2L * (d() + 1);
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
    Task t = search_->LocalTask("local eps r" + std::to_string(search_->rounds() + 1), sub, gaps[g].bounded == 0 ? gaps[g].a : gaps[g].b,
                       local_budget, std::clamp(Chebyshev(archive()[gaps[g].a].x, archive()[gaps[g].b].x), 0.01, 0.05));
    if (!solved[g].empty()) t.start.x = solved[g];
    local.push_back(std::move(t));
    local_credit_ -= static_cast<double>(local_budget);
  }
  if (local.empty()) local_credit_ = std::min(local_credit_, static_cast<double>(local_budget));
  batch -= static_cast<long>(local.size()) * local_budget;

  // ---- the batch: greedy EHVI with a Kriging believer (the fantasy value is
  // the posterior mean, so means stay and variances shrink by the rank-one
  // update cov(j, c)^2 / var(c); the front takes the believed point) ----
  // The shortlist: the extreme slot's pick (the best extreme score of all
  // candidates) and the candidates of highest acquisition before any pick;
  // the greedy selection below looks at these only (in candidate order).
  const bool has_extreme_slot = batch > 1 && !front.empty();
  std::size_t extreme_best = 0;
  for (std::size_t j = 1; j < m; ++j) {
    if (first_extreme[j] > first_extreme[extreme_best]) extreme_best = j;
  }
  std::vector<std::size_t> shortlist;
  {
    std::vector<std::size_t> order(m);
    for (std::size_t j = 0; j < m; ++j) order[j] = j;
    const std::size_t keep = std::min(m, std::max(kMinShortlist, kShortlistPerPick * static_cast<std::size_t>(std::max(batch, 1L))));
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return first_score[a] > first_score[b]; });
    order.resize(keep);
    if (has_extreme_slot) order.push_back(extreme_best);
    std::sort(order.begin(), order.end());
    order.erase(std::unique(order.begin(), order.end()), order.end());
    shortlist = std::move(order);
  }
  const std::size_t s = shortlist.size();
  // L^-1 k of the shortlist for the batch's variance updates (every rank).
  std::vector<Eigen::MatrixXd> v(n_models, Eigen::MatrixXd());
  {
    const Eigen::MatrixXd points = block_points(0, s, &shortlist);
    ParallelFor(n_models, search_->threads(), [&](std::size_t k) {
      Eigen::VectorXd mu, s2;
      model(k).gp.PredictBlock(points, &mu, &s2, &v[k]);
    });
  }
  auto column = [&](std::size_t k, std::size_t j) -> const double* {
    return v[k].rows() > 0 ? v[k].col(static_cast<Eigen::Index>(j)).data() : nullptr;
  };

  std::vector<ObjectivePoint> believed = front;
  std::vector<std::size_t> picks;      // candidate indices
  std::vector<std::size_t> pick_slot;  // their shortlist positions
  // cov_l[k][j]: posterior covariance (after picks < l) of shortlist entry j with pick l, model k.
  std::vector<std::vector<std::vector<double>>> covs;
  std::vector<double> score(s);
  std::vector<bool> taken(s, false);
  bool extreme_pick = false;
  for (long b = 0; b < batch && static_cast<std::size_t>(b) < s; ++b) {
    const bool extreme_slot = b == 0 && has_extreme_slot;
    extreme_pick = extreme_pick || extreme_slot;
    std::size_t slot = 0;
    if (extreme_slot) {
      slot = static_cast<std::size_t>(std::lower_bound(shortlist.begin(), shortlist.end(), extreme_best) - shortlist.begin());
    } else {
      ParallelFor(s, search_->threads(), [&](std::size_t j) {
        const std::size_t i = shortlist[j];
        score[j] = taken[j] ? -1.0 : covs.empty() ? first_score[i] : acquisition(mean[i].data(), var[i].data(), believed);
      });
      for (std::size_t j = 1; j < s; ++j) {
        if (score[j] > score[slot]) slot = j;
      }
      if (taken[slot]) break;
    }
    taken[slot] = true;
    const std::size_t c = shortlist[slot];
    picks.push_back(c);
    pick_slot.push_back(slot);
    double pof = 1.0;
    for (std::size_t k = 2; k < n_models; ++k) pof *= NormalCdf(-mean[c][k] / std::sqrt(std::max(var[c][k], 1e-12)));
    if (pof >= 0.5) {
      PredictiveMarginal m1{models.objectives[0].log_scale, mean[c][0], 0.0, norm.ideal[0], norm.Scale(0)};
      PredictiveMarginal m2{models.objectives[1].log_scale, mean[c][1], 0.0, norm.ideal[1], norm.Scale(1)};
      believed.push_back({m1.Median(), m2.Median()});
      believed = EhviFront(believed, reference);
    }
    // Condition every model on the pick (the shortlist's variances).
    std::vector<std::vector<double>> cov(n_models, std::vector<double>(s));
    ParallelFor(s, search_->threads(), [&](std::size_t j) {
      for (std::size_t k = 0; k < n_models; ++k) {
        double cjc = model(k).gp.PosteriorCovariance(candidates[shortlist[j]].data(), column(k, j), candidates[c].data(),
                                                     column(k, slot));
        for (std::size_t l = 0; l < covs.size(); ++l) {
          const double vl = covs[l][k][pick_slot[l]];
          if (vl > 1e-300) cjc -= covs[l][k][j] * covs[l][k][slot] / vl;
        }
        cov[k][j] = cjc;
      }
    });
    for (std::size_t k = 0; k < n_models; ++k) {
      const double vc = cov[k][slot];
      if (!(vc > 1e-300)) continue;
      for (std::size_t j = 0; j < s; ++j) {
        double& vj = var[shortlist[j]][k];
        vj = std::max(0.0, vj - cov[k][j] * cov[k][j] / vc);
      }
    }
    covs.push_back(std::move(cov));
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  model_ms_ += ms;
  search_->AddModelSeconds(ms / 1000);

  std::vector<Task> tasks;
  for (const Task& t : local) tasks.push_back(t);
  for (std::size_t c : picks) {
    Task t;
    t.kind = Task::Kind::kEvaluate;
    t.label = std::string(c == picks.front() && extreme_pick ? "extreme" : "ehvi") + " (" + origin[c] + ") r" +
              std::to_string(search_->rounds() + 1);
    t.points = {candidates[c]};
    t.budget = 1;
    tasks.push_back(std::move(t));
  }
  if (tasks.empty()) return false;
  const std::size_t first_new = archive().size();
  search_->RunRound(tasks, "surrogate");

  // What each kind of step bought: the hypervolume gained (on this round's
  // normalisation) per query, smoothed over rounds; the local searches'
  // share of the next rounds follows the ratio of the two rates.
  long queries[2] = {0, 0};  // [0] EHVI batch, [1] local searches
  for (const Task& t : tasks) queries[t.kind == Task::Kind::kLocal ? 1 : 0] += t.queries;
  std::vector<ObjectivePoint> with[2] = {front, front};
  for (std::size_t i = first_new; i < archive().size(); ++i) {
    if (!archive()[i].feasible) continue;
    const bool is_local = archive()[i].subproblem.rfind("local", 0) == 0;
    with[is_local ? 1 : 0].push_back(norm.Apply(archive()[i].objectives));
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

StrategyOutcome SurrogateStrategy::Run(SearchRounds& rounds) {
  search_ = &rounds;
  StrategyOutcome outcome;
  const long e = options().max_evaluations;
  search_->Design(std::min<long>(search_->remaining(), std::clamp<long>(e / 12, 2L * d() + 2, 10L * d())));
  design_size_ = static_cast<long>(archive().size());
  // E/40 per round up to 24 (E = 960); beyond E = 1920, 24 + (E - 1920)/30
  // (60 at E = 3000; fewer, larger rounds: the model's cost per round does
  // not shrink with the batch, and at such budgets the front is mostly found).
  const long batch = std::clamp<long>(e > 1920 ? 24 + (e - 1920) / 30 : std::min<long>(e / 40, 24), 4, 64);
  while (!search_->Stopping() && search_->remaining() > 0) {
    // Every rank of a distributed search takes the same branch.
    if (search_->executor().AnyRank(search_->SecondsLeft() <= 0)) {
      search_->MarkTimeUp();
      break;
    }
    if (!SurrogateRound(std::min(batch, search_->remaining()))) {
      outcome.message = "no candidate left; " + std::to_string(search_->remaining()) + " queries of the budget unused";
      break;
    }
  }
  outcome.surrogate_ms = model_ms_;
  return outcome;
}

}  // namespace

std::unique_ptr<FrontStrategy> MakeSurrogateStrategy() { return std::make_unique<SurrogateStrategy>(); }

}  // namespace cleggtune::tuning::internal
