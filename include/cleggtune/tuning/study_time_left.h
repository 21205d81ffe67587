// The time left of a whole tuning study, from its progress: what `tune`
// prints after "left". Arithmetic only (the caller gives the times, seconds
// on any clock), so it is tested on synthetic progress with known answers.
//
// A study is, for each tuned controller in turn: its search (E evaluations),
// and in a robust study with the nominal comparison the comparison search
// (E evaluations on the nominal plant) and the sampling of that front (one
// robust evaluation per front point). The estimate models what is left of
// all of it:
//  - the first controller's search takes T(q) = a q + b q^2 after q of E
//    evaluations (counted from its first round, the design): a is the cost
//    of an evaluation (robust: of a candidate on all its plant samples),
//    b q^2 what grows with the evaluations (the surrogate's model time,
//    fitted on them; later rounds' candidates that run to the end where the
//    first ones stopped early). a and b are fitted to the search's own
//    times halfway and now, once that spans a tenth of the budget (b = 0
//    when nothing grows; a cubic, the exact model's cost, extrapolated the
//    noise of the first rounds a hundredfold);
//  - a later controller's step takes the time profile of the same step of
//    the controller before it, scaled by its own pace so far;
//  - the comparison search has the search's model time (same gains, same
//    budget) and the cost of a nominal run per evaluation: 4/S of a robust
//    one on S plant samples (measured on studies/robust_paper.yaml: 0.27
//    for S = 16), until a comparison has been measured;
//  - the sampling costs a robust evaluation per point of the nominal front
//    (as many as the robust front is heading for) until one was measured;
//  - the controllers not started yet cost what the last one did;
//  - budget.seconds caps each controller's whole work: the search at
//    kRobustSearchShare of it when a comparison follows, the rest after it.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace cleggtune::tuning {

// The share of budget.seconds a robust search may use when the nominal
// comparison follows it (the comparison and its sampling get the rest and
// whatever the search left).
inline constexpr double kRobustSearchShare = 0.75;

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
  // (robust) front has `front_size` points. Steps move forward only; an
  // update with an earlier time than the last is ignored.
  void Update(double t, int index, StudyStep step, long queries, std::size_t front_size);

  // Seconds left of the study at the last update; nullopt until the first
  // search has a measured cost (two updates apart in time and progress).
  std::optional<double> SecondsLeft() const;

 private:
  struct Trace {  // one search: (t, queries) from its start
    double start = 0.0;
    std::vector<std::pair<double, double>> points;
  };
  // T(q) = t1 + a (q - q1) + b (q^2 - q1^2): from the end of the first
  // round (t1, q1), a an evaluation's cost, b q the model time's growth
  // per evaluation.
  struct Fit {
    double t1 = 0.0, q1 = 0.0, a = 0.0, b = 0.0;
    double At(double q) const { return t1 + a * (q - q1) + b * (q * q - q1 * q1); }
  };
  struct Controller {
    double start = 0.0;
    Trace search, comparison;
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
  // Of a robust evaluation's cost, a nominal run's: 4/S.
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
