// Performance indices (SPEC §4), sampled at the controller instants k = 0..N-1:
//   IAE = Ts sum_k ||e_k||_1        ISE = Ts sum_k ||e_k||_2^2
//   TVu = sum_{k>=1} ||U_k - U_{k-1}||_1,   TVu_D the same on U_D
//   max_error = max_k ||e_k||_2,     resets = number of axis resets
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

struct Metrics {
  double IAE = 0.0;
  double ISE = 0.0;
  double TVu = 0.0;
  double TVu_D = 0.0;
  double max_error = 0.0;
  long resets = 0;
  long samples = 0;
};

// Online accumulation: one Add per controller sample, O(1) memory.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double sample_time) : sample_time_(sample_time) {}
  void Add(const TaskVector& e, const Input& U, const Input& U_D, int resets);
  const Metrics& metrics() const { return m_; }

 private:
  double sample_time_;
  Metrics m_;
  Input U_prev_ = Input::Zero();
  Input UD_prev_ = Input::Zero();
};

// The same indices on whole recorded sequences (equal lengths).
Metrics ComputeMetrics(double sample_time, const std::vector<TaskVector>& e,
                       const std::vector<Input>& U, const std::vector<Input>& U_D,
                       const std::vector<int>& resets);

// Looks a metric up by its name in the config/JSON ("IAE", "ISE", "TVu",
// "TVu_D", "max_error", "resets"); false when the name is unknown.
bool MetricByName(const Metrics& m, const std::string& name, double* value);
const std::vector<std::string>& MetricNames();

}  // namespace cleggtune
