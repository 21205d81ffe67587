// The Clegg (reset) integral of the sliding surface (paper §3.2, SPEC §2):
// the integral of the error restarted, per Cartesian axis, whenever the
// moving-average-filtered error derivative changes sign.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

class ResetIntegral {
 public:
  // window W >= 1 samples of the moving average; sample_time Ts > 0.
  ResetIntegral(int window, double sample_time);

  // Sample k with error e_k. Afterwards value() is I_reset_k, the integral of
  // e_0..e_{k-1} restarted at each axis' last reset, and the return value has
  // bit i set when axis i was reset at this sample:
  //   d_k = (e_k - e_{k-1}) / Ts (k >= 1), dbar_k = mean of the last min(k, W) d,
  //   for k >= 2: (dbar_{k-1,i} > 0) != (dbar_{k,i} > 0)  =>  I_reset_{k,i} = 0.
  unsigned Step(const TaskVector& e);

  const TaskVector& value() const { return integral_; }
  const TaskVector& filtered_derivative() const { return dbar_; }
  long samples() const { return k_; }
  long resets() const { return resets_; }

 private:
  int window_;
  double sample_time_;
  long k_ = 0;
  long resets_ = 0;
  TaskVector integral_ = TaskVector::Zero();
  TaskVector e_prev_ = TaskVector::Zero();
  TaskVector dbar_ = TaskVector::Zero();
  TaskVector dbar_prev_ = TaskVector::Zero();
  std::vector<TaskVector> history_;  // ring buffer of the last W derivatives
};

}  // namespace cleggtune
