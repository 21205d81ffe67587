// The time left of a whole tuning study, from its progress: what `tune`
// prints after "left". Arithmetic only (the caller gives the times, seconds
// on any clock), so it is tested on synthetic progress with known answers.
//
// A study is, for each tuned controller in turn: its search (E evaluations),
// and in a robust study with the nominal comparison the comparison search
// (E evaluations on the nominal plant) and the sampling of that front (one
// robust evaluation per front point). The estimate models what is left of
// all of it:
//  - the first controller's search takes T(q) = u1 + a (q - q1) + M(q)
//    after q of E evaluations: the evaluations' time (the wall time less
//    the model time the search reports) at a constant cost a per
//    evaluation after the first round (the design, at (q1, u1)), a being
//    the cost of an evaluation (robust: of a candidate on all its plant
//    samples), and the surrogate's model time M(q), measured (M_n at q_n)
//    and extrapolated at its rate over the second half of the evaluations
//    so far: M(q) = M_n + m (q - q_n). The model's cost per round grows
//    while its training set does, up to the cap, then with the front, so
//    neither a power law fitted to the first rounds (it said 20 s of model
//    time where 4 s came) nor a growth fitted to the wall time alone
//    (a q + b q^2: it extrapolated the noise of the first rounds, a robust
//    study's estimate went from 29 to 52 s and back within two seconds)
//    did better;
//  - a later controller's step takes the time profile of the same step of
//    the controller before it, scaled by its own pace so far;
//  - the comparison search has the search's model time (same gains, same
//    budget) and the cost of a nominal run per evaluation:
//    kNominalRunsPerRobust / S of a robust one on S plant samples (a robust
//    evaluation is one batch of S members, each cheaper than a run alone),
//    until a comparison has been measured;
//  - the sampling costs a robust evaluation (without model time) per point
//    of the nominal front: the comparison's front so far, grown to its
//    budget, once it has a quarter of its evaluations; before that the
//    previous controller's nominal front scaled by how this controller's
//    robust front compares with that one's at the same evaluation count
//    (for the first controller: kNominalFrontShare of the robust front
//    grown in proportion to the evaluations); once one sampling was
//    measured, its cost per point;
//  - the controllers not started yet cost what the last one did;
//  - budget.seconds caps each controller's whole work: the search at
//    kRobustSearchShare of it when a comparison follows, the rest after it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

namespace cleggtune::tuning {

// The share of budget.seconds a robust search may use when the nominal
// comparison follows it (the comparison and its sampling get the rest and
// whatever the search left).
inline constexpr double kRobustSearchShare = 0.75;

// A nominal run's cost in robust evaluations on S plant samples is
// kNominalRunsPerRobust / S: measured on studies/robust_paper.yaml (S = 16,
// 2026-12-22), the classic comparison's 800 nominal evaluations took 0.074
// of as many robust ones (1.18 / S); a batch member costs 1.38 ms, a run
// alone 1.70 ms (docs/simulation.md).
inline constexpr double kNominalRunsPerRobust = 1.2;
// The nominal front's size as a share of the robust front's, until a
// comparison says: measured 0.62 to 0.93 (median 0.66) for the two
// controllers of studies/robust_paper.yaml with either search.
inline constexpr double kNominalFrontShare = 2.0 / 3.0;

struct StudyShape {
  int controllers = 1;
  long evaluations = 0;     // budget.evaluations (per controller and search)
  double seconds = 0.0;     // budget.seconds per controller; <= 0: none
  int samples = 0;          // robust members per candidate; 0: a nominal study
  bool comparison = false;  // a robust study with the nominal comparison
};

enum class StudyStep { kSearch, kComparison, kSampling };

class StudyTimeLeft {
 public:
  StudyTimeLeft(const StudyShape& shape, double start_time);

  // Progress at time t: controller `index` (0-based, in tune order) is at
  // `step`, `queries` of the step's search done (0 for kSampling), its
  // front has `front_size` points (the search's: the robust front so far;
  // the comparison's: its nominal front so far; the sampling's: the nominal
  // front), and the step's search has spent `model_seconds` of its time on
  // its models so far (SearchProgress::model_seconds). Steps move forward
  // only; an update with an earlier time than the last is ignored.
  void Update(double t, int index, StudyStep step, long queries, std::size_t front_size,
              double model_seconds = 0.0);

  // Seconds left of the study at the last update; nullopt until the first
  // search has a measured cost (two updates apart in time and progress).
  std::optional<double> SecondsLeft() const;

 private:
  struct Point {
    double t = 0.0;      // s from the step's start
    double q = 0.0;      // queries
    double model = 0.0;  // model seconds so far
    double front = 0.0;  // the search's front size
  };
  struct Trace {  // one search from its start
    double start = 0.0;
    std::vector<Point> points;
  };
  // T(q) = u1 + a (q - q1) + mn + m (q - qn): the evaluations' time from
  // the end of the first round (u1 at q1, a an evaluation's cost) and the
  // model time (mn at qn, m per evaluation), for q >= qn.
  struct Fit {
    double u1 = 0.0, q1 = 0.0, a = 0.0, mn = 0.0, qn = 0.0, m = 0.0;
    double Model(double q) const { return mn + m * std::max(0.0, q - qn); }
    double At(double q) const { return u1 + a * (q - q1) + Model(q); }
  };
  struct Controller {
    double start = 0.0;
    Trace search, comparison;
    std::size_t comparison_front = 0;  // the nominal front so far
    std::optional<double> search_seconds, comparison_seconds;  // when finished
    double sampling_start = 0.0;
    std::optional<double> sampling_seconds;
    std::size_t front_size = 0;
    StudyStep step = StudyStep::kSearch;
  };

  std::optional<Fit> FitOf(const Trace& trace) const;
  // Seconds left of a running step: from the same step of the previous
  // controller (`previous`, which took `previous_seconds`), else from its
  // own fit, else from `predicted` (its duration, from earlier steps).
  std::optional<double> StepLeft(const Trace& trace, const Trace* previous, std::optional<double> previous_seconds,
                                 std::optional<double> predicted) const;
  // Of a robust evaluation's cost, a nominal run's: kNominalRunsPerRobust / S.
  double NominalShare() const;
  // The points the current controller's nominal front will have.
  std::size_t NominalFrontSize() const;
  // The duration of each step of a controller that has not run it yet,
  // from the controllers measured so far.
  std::optional<double> SearchTotal() const;
  std::optional<double> ComparisonTotal() const;
  std::optional<double> SamplingTotal(std::size_t front_size) const;
  void Close(Controller& c, double t);  // the step it was in ended at t

  StudyShape shape_;
  double start_;
  double now_;
  std::vector<Controller> done_;  // finished controllers, in order
  std::optional<Controller> current_;
  int index_ = -1;
};

}  // namespace cleggtune::tuning
