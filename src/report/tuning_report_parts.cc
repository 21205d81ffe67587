// The wording and values the artefacts of a tuning study share (see
// tuning_report_parts.h).
#include "report/tuning_report_parts.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/render/plot_data.h"
#include "cleggtune/tuning/closed_loop_problem.h"

namespace cleggtune::tuning {
namespace tuning_report {

// The catalogue's run metrics (the problem also reports samples and
// stop_time, which stay in evaluations.csv).
const std::vector<std::string>& PointMetrics() { return MetricNames(); }

std::vector<std::string> PointColumns(const std::vector<std::string>& metric_names) {
  std::vector<std::string> columns = PointMetrics();
  if (std::find(metric_names.begin(), metric_names.end(), kDelayMarginMetric) != metric_names.end())
    columns.emplace_back(kDelayMarginMetric);
  return columns;
}

// A run's metrics in PointMetrics() order.
std::vector<double> ValuesOf(const Metrics& m) { return {m.values.begin(), m.values.end()}; }

double MetricValue(const std::vector<std::string>& names, const std::vector<double>& values,
                   const std::string& name) {
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
    if (names[i] == name) return values[i];
  }
  return std::nan("");
}

std::string JoinStrings(const std::vector<std::string>& items, const std::string& sep) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : sep) + i;
  return s;
}

// gnuplot log axes fitted to the positive values v[0] (x) and v[1] (y).
std::string FittedLogAxes(const std::array<std::vector<double>, 2>& v) {
  std::string out;
  for (int k = 0; k < 2; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (double x : v[k])
      if (std::isfinite(x) && x > 0) lo = std::min(lo, x), hi = std::max(hi, x);
    // 3 % of the span beyond FitLogAxis's factor 1.1 on each side: a marker
    // at an end of a wide range is not cut by the border.
    const double pad = hi > 0 ? std::pow(hi / lo, 0.03) : 1.0;
    out += hi > 0 ? GnuplotLogAxis(k == 0 ? "x" : "y", FitLogAxis(lo / pad, hi * pad))
                  : std::string("set logscale ") + (k == 0 ? "x" : "y") + "\n";
  }
  return out;
}

// "lambda1 23.8, kD 0.1, delta 2" (the gains `controller`'s type has: a
// study's columns are the union of its types' gains, and SMC carries a
// K_Cl of 0 there to keep the first release's columns).
std::string GainsText(const std::vector<double>& gains, const std::vector<std::string>& names,
                      const ControllerConfig& controller) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < gains.size(); ++i) {
    if (std::isnan(gains[i]) || !controller.HasKey(names[i])) continue;
    s += (s.empty() ? "" : ", ") + names[i] + " " + Significant(gains[i], 4);
  }
  return s;
}
std::string GainsText(const TunedPoint& p, const std::vector<std::string>& names, const ControllerConfig& controller) {
  return GainsText(p.gains, names, controller);
}
// The configured controller's values of the study's gains.
std::vector<double> ConfiguredGains(const ControllerConfig& c, const std::vector<std::string>& names) {
  std::vector<double> g;
  for (const std::string& n : names) g.push_back(ClosedLoopProblem::GainOf(c, n));
  return g;
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
