#include "cleggtune/metrics/metrics.h"

#include <algorithm>
#include <stdexcept>

namespace cleggtune {

void MetricsAccumulator::Add(const TaskVector& e, const Input& U, const Input& U_D, int resets) {
  m_.IAE += sample_time_ * e.lpNorm<1>();
  m_.ISE += sample_time_ * e.squaredNorm();
  m_.max_error = std::max(m_.max_error, e.norm());
  if (m_.samples >= 1) {
    m_.TVu += (U - U_prev_).lpNorm<1>();
    m_.TVu_D += (U_D - UD_prev_).lpNorm<1>();
  }
  m_.resets += resets;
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

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names{"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  return names;
}

bool MetricByName(const Metrics& m, const std::string& name, double* value) {
  if (name == "IAE") *value = m.IAE;
  else if (name == "ISE") *value = m.ISE;
  else if (name == "TVu") *value = m.TVu;
  else if (name == "TVu_D") *value = m.TVu_D;
  else if (name == "max_error") *value = m.max_error;
  else if (name == "resets") *value = static_cast<double>(m.resets);
  else return false;
  return true;
}

}  // namespace cleggtune
