#include "cleggtune/metrics/metrics.h"

#include <stdexcept>

namespace cleggtune {

void MetricsAccumulator::Add(const TaskVector& e, const Input& U, const Input& U_D, int resets) {
  const MetricSample s{e, U, U_D, U_prev_, UD_prev_, resets, m_.samples, sample_time_};
  const auto& catalogue = MetricCatalogue();
  for (std::size_t i = 0; i < kMetricCount; ++i) catalogue[i].add(m_.values[i], s);
  U_prev_ = U;
  UD_prev_ = U_D;
  ++m_.samples;
}

Metrics ComputeMetrics(double sample_time, const std::vector<TaskVector>& e,
                       const std::vector<Input>& U, const std::vector<Input>& U_D,
                       const std::vector<int>& resets) {
  if (U.size() != e.size() || U_D.size() != e.size() || resets.size() != e.size())
    throw std::invalid_argument("ComputeMetrics: sequences of different lengths");
  MetricsAccumulator acc(sample_time);
  for (std::size_t k = 0; k < e.size(); ++k) acc.Add(e[k], U[k], U_D[k], resets[k]);
  return acc.metrics();
}

bool MetricByName(const Metrics& m, const std::string& name, double* value) {
  const MetricInfo* info = FindMetric(name);
  if (!info) return false;
  *value = m[info->id];
  return true;
}

}  // namespace cleggtune
