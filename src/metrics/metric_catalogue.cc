#include "cleggtune/metrics/metric_catalogue.h"

#include <algorithm>

namespace cleggtune {
namespace {

// The hooks: each adds one sample to its metric's running value.
void AddIae(double& v, const MetricSample& s) { v += s.sample_time * s.e.lpNorm<1>(); }
void AddIse(double& v, const MetricSample& s) { v += s.sample_time * s.e.squaredNorm(); }
void AddTvu(double& v, const MetricSample& s) {
  if (s.k >= 1) v += (s.U - s.U_prev).lpNorm<1>();
}
void AddTvuD(double& v, const MetricSample& s) {
  if (s.k >= 1) v += (s.U_D - s.UD_prev).lpNorm<1>();
}
void AddMaxError(double& v, const MetricSample& s) { v = std::max(v, s.e.norm()); }
void AddResets(double& v, const MetricSample& s) { v += s.resets; }
void AddItae(double& v, const MetricSample& s) {
  v += s.sample_time * (static_cast<double>(s.k) * s.sample_time) * s.e.lpNorm<1>();
}

constexpr std::array<MetricInfo, kMetricCount> kCatalogue{{
    {Metric::kIAE, "IAE", "m·s", "integral of the absolute error, Ts sum_k ||e_k||_1", false, true, true, 5, 12, AddIae},
    {Metric::kISE, "ISE", "m²·s", "integral of the squared error, Ts sum_k ||e_k||_2^2", false, true, true, 7, 13, AddIse},
    {Metric::kTVu, "TVu", "m/s + rad/s", "total variation of the controller output, sum_{k>=1} ||U_k - U_{k-1}||_1",
     false, true, true, 4, 12, AddTvu},
    {Metric::kTVuD, "TVu_D", "m/s + rad/s", "total variation of the disturbed input U_D", false, true, true, 4, 12, AddTvuD},
    {Metric::kMaxError, "max_error", "m", "largest tracking error, max_k ||e_k||_2", false, true, true, 5, 11, AddMaxError},
    {Metric::kResets, "resets", "", "number of axis resets of the reset integrators", true, true, true, 0, 8, AddResets},
    {Metric::kITAE, "ITAE", "m·s²", "integral of time times the absolute error, Ts sum_k t_k ||e_k||_1 (t_k = k Ts)",
     false, true, true, 5, 12, AddItae},
}};

constexpr bool InOrder() {
  for (std::size_t i = 0; i < kCatalogue.size(); ++i)
    if (static_cast<std::size_t>(kCatalogue[i].id) != i) return false;
  return true;
}
static_assert(InOrder(), "kCatalogue[i] must describe Metric(i)");

}  // namespace

const std::array<MetricInfo, kMetricCount>& MetricCatalogue() { return kCatalogue; }

const MetricInfo& InfoOf(Metric metric) { return kCatalogue[static_cast<std::size_t>(metric)]; }

const MetricInfo* FindMetric(std::string_view name) {
  for (const MetricInfo& m : kCatalogue)
    if (name == m.name) return &m;
  return nullptr;
}

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const MetricInfo& m : kCatalogue) n.emplace_back(m.name);
    return n;
  }();
  return names;
}

std::string MetricUnit(const std::string& metric) {
  const MetricInfo* m = FindMetric(metric);
  return m ? m->unit : "";
}

std::string MetricLabel(const std::string& metric) {
  const std::string unit = MetricUnit(metric);
  return unit.empty() ? metric : metric + " (" + unit + ")";
}

}  // namespace cleggtune
