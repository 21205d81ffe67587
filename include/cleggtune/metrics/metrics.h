// Performance indices of a run (metric_catalogue.h lists them, their units and
// how each is computed), sampled at the controller instants k = 0..N-1.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/model/parameters.h"

namespace cleggtune {

// One value per catalogue entry, indexed by Metric; fixed size, no allocation.
struct Metrics {
  std::array<double, kMetricCount> values{};
  long samples = 0;

  double operator[](Metric m) const { return values[static_cast<std::size_t>(m)]; }
  double& operator[](Metric m) { return values[static_cast<std::size_t>(m)]; }
  // The reset count as a whole number.
  long resets() const { return static_cast<long>((*this)[Metric::kResets]); }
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

// Looks a metric up by its catalogue name ("IAE", "resets", ...); false when
// the name is unknown.
bool MetricByName(const Metrics& m, const std::string& name, double* value);

}  // namespace cleggtune
