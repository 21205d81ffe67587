// The reset element of the sliding surface (SPEC §2b): per Cartesian axis a
// first-order filter 1/(s + pole) of the error, discretised exactly under the
// zero-order hold, whose state is multiplied by gamma whenever the
// moving-average-filtered error derivative changes sign. pole = 0, gamma = 0
// is the Clegg integrator of the paper (§3.2, eqs. 27-28); pole > 0 is a
// first-order reset element (FORE); gamma in (0, 1] a partial reset.
//
// Two regularisations of the reset rule, both off (0) by default, where the
// rule is bit for bit the plain sign test: a dwell time (temporal
// regularisation: an axis does not reset again within `dwell` s of its last
// reset) and a deadband b on dbar (a hysteresis on its sign: a crossing is
// armed while dbar_i > b, or < -b, and fires when dbar_i goes beyond b on
// the other side), so that measurement noise around dbar = 0 does not fire.
//
// Const law + per-run state: one ResetElement serves many concurrent runs,
// each with its own ResetElementState (DESIGN.md, practice 1).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

struct ResetElementParams {
  double pole = 0.0;   // 1/s, >= 0: 0 is the pure integrator
  double gamma = 0.0;  // reset value factor in [-1, 1]: 0 full reset, 1 no reset
  int window = 5;      // reset_filter_window W >= 1: samples of the derivative average
  double dwell = 0.0;     // reset_dwell (s), >= 0: least time between two resets of one axis
  double deadband = 0.0;  // reset_deadband b (m/s), >= 0: dbar must go beyond +-b to cross

  // False (and a message naming each bad key with its value) when out of range.
  bool IsValid(std::string* error) const;
};

// Everything that changes during one run; written only by ResetElement::Step.
struct ResetElementState {
  static constexpr std::array<long, kTaskSize> NoReset() {
    std::array<long, kTaskSize> a{};
    for (long& x : a) x = -1;
    return a;
  }

  TaskVector value = TaskVector::Zero();      // R_k (m s for pole = 0)
  TaskVector e_prev = TaskVector::Zero();     // e_{k-1}
  TaskVector dbar = TaskVector::Zero();       // dbar_k, filtered error derivative (m/s)
  TaskVector dbar_prev = TaskVector::Zero();  // dbar_{k-1}
  std::vector<TaskVector> history;            // ring buffer of the last W derivatives
  // The side of each axis' dbar the rule last saw: +1 beyond +b, -1 beyond
  // -b (with b = 0: +1 when dbar > 0, else -1), 0 before dbar left the band.
  std::array<int, kTaskSize> side{};
  // The sample of each axis' last reset; -1: none yet.
  std::array<long, kTaskSize> last_reset = NoReset();
  long k = 0;                                 // samples taken
  long resets = 0;                            // axis reset instants so far
};

class ResetElement {
 public:
  // Throws std::invalid_argument (naming the key and value) when the params
  // are invalid or the sample time Ts is not a positive finite number.
  ResetElement(const ResetElementParams& params, double sample_time);

  ResetElementState MakeState() const;
  // `state` back to MakeState()'s, in place: its ring buffer is kept (and
  // zeroed), so nothing is allocated.
  void ResetState(ResetElementState& state) const;

  // Sample k with error e_k. Afterwards state.value is R_k, formed from the
  // errors before k, and the return value has bit i set when axis i was at a
  // reset instant at this sample:
  //   R_k = a R_{k-1} + b e_{k-1}  (k >= 1), a = exp(-pole Ts), b = (1 - a) / pole,
  //   d_k = (e_k - e_{k-1}) / Ts (k >= 1), dbar_k = mean of the last min(k, W) d,
  //   for k >= 2: (dbar_{k-1,i} > 0) != (dbar_{k,i} > 0)  =>  R_{k,i} <- gamma R_{k,i}.
  // With a deadband b > 0 the sign is latched: side_i = +1 once dbar_i > b,
  // -1 once dbar_i < -b, unchanged in between (0 until dbar_i first leaves
  // [-b, b]); an axis crosses at k >= 2 when side_i changes from +1 to -1 or
  // from -1 to +1. With a dwell D > 0 a crossing at sample k resets only
  // when k - k_last >= N_D = ceil(D / Ts - 1e-9) (k_last: the axis' last
  // reset; its first crossing always resets); a crossing within the dwell
  // is dropped, not deferred (the side still follows dbar).
  // The reset instants depend on the errors only, never on pole or gamma.
  unsigned Step(ResetElementState& state, const TaskVector& e) const;

  const ResetElementParams& params() const { return params_; }
  double sample_time() const { return sample_time_; }
  double a() const { return a_; }  // exp(-pole Ts); 1 for pole = 0
  double b() const { return b_; }  // (1 - a) / pole (s); Ts for pole = 0
  long dwell_samples() const { return dwell_samples_; }  // N_D; 0 without a dwell

 private:
  ResetElementParams params_;
  double sample_time_;
  double a_;
  double b_;
  long dwell_samples_ = 0;
};

}  // namespace cleggtune
