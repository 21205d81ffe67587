// front_<controller>.csv and, for a robust study, front_<controller>_nominal.csv
// and evaluations_nominal.csv; ReadFrontCsv reads a front file back.
#include "cleggtune/report/tuning_report.h"

#include <algorithm>
#include <cmath>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/front_file.h"
#include "report/tuning_report_parts.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning {
namespace tuning_report {

std::string FrontCsv(const ControllerTuning& c, const std::vector<std::string>& parameter_names,
                     const std::vector<std::string>& metric_names, const std::vector<std::string>& peak_names) {
  FrontTable t;
  t.gain_names = parameter_names;
  // The catalogue's metrics, then delay_margin (a study that constrains it)
  // and the peaks (a study with limits): columns the other studies lack.
  t.metric_names = PointColumns(metric_names);
  for (const std::string& n : peak_names) t.metric_names.push_back(n);
  for (std::size_t k = 0; k < c.front.size(); ++k) {
    const TunedPoint& p = c.front[k];
    FrontRow row;
    row.rank = static_cast<int>(k + 1);
    row.gains = p.gains;
    for (const std::string& m : PointColumns(metric_names))
      row.metrics.push_back(MetricValue(metric_names, p.metrics, m));
    for (std::size_t i = 0; i < peak_names.size(); ++i)
      row.metrics.push_back(i < p.peaks.size() ? p.peaks[i] : std::nan(""));
    row.on_bound = p.on_bound;
    row.knee = c.knee && c.knee->archive_index == p.archive_index;
    row.subproblem = c.search.archive[p.archive_index].subproblem;
    t.rows.push_back(std::move(row));
  }
  return FrontTableCsv(t);
}

std::string NominalFrontCsv(const ControllerTuning& c, const std::vector<std::string>& parameter_names,
                            const std::vector<std::string>& metric_names) {
  FrontTable t;
  t.nominal = true;
  t.gain_names = parameter_names;
  t.metric_names = PointMetrics();
  for (const std::string& m : PointMetrics()) t.metric_names.push_back("sampled_" + m);
  const RobustComparison& rc = *c.robust;
  for (std::size_t k = 0; k < rc.nominal_front.size(); ++k) {
    const TunedPoint& p = rc.nominal_front[k];
    const SampledPoint& q = rc.nominal_sampled[k];
    FrontRow row;
    row.rank = static_cast<int>(k + 1);
    row.gains = p.gains;
    for (const std::string& m : PointMetrics()) row.metrics.push_back(MetricValue(metric_names, p.metrics, m));
    for (const std::string& m : PointMetrics())
      row.metrics.push_back(MetricValue(metric_names, q.evaluation.metrics, m));
    row.sampled_status = q.evaluation.status.empty() ? "ok" : q.evaluation.status;
    row.sampled_feasible = q.feasible;
    row.on_bound = p.on_bound;
    row.knee = rc.nominal_knee && *rc.nominal_knee == k;
    t.rows.push_back(std::move(row));
  }
  return FrontTableCsv(t);
}

std::string NominalEvaluationsCsv(const TuningStudyResult& r) {
  std::string csv = internal::EvaluationsHeader(r.parameter_names, r.metric_names,
                                                MaxBoundLabels(r.study.recipe.constraints));
  for (const ControllerTuning& c : r.controllers) {
    if (!c.robust) continue;
    for (const ArchiveEntry& e : c.robust->nominal_search.archive) csv += internal::EvaluationRowCsv(c.configured.name, e);
  }
  return csv;
}

}  // namespace tuning_report

std::vector<ObjectivePoint> ReadFrontCsv(const std::string& path, const std::string& objective1,
                                         const std::string& objective2) {
  // front_file.h's reader: the CSV caps and the results-file size cap; a
  // cell that is not a number is a ConfigError with the file, line and column.
  const FrontTable t = ReadFrontTable(path);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(t.metric_names.begin(), t.metric_names.end(), name);
    if (it == t.metric_names.end()) throw ConfigError(path, 1, "", "has no column '" + name + "'");
    return static_cast<std::size_t>(it - t.metric_names.begin());
  };
  const std::size_t c1 = col(objective1), c2 = col(objective2);
  std::vector<ObjectivePoint> points;
  for (const FrontRow& row : t.rows) points.push_back({row.metrics[c1], row.metrics[c2]});
  return points;
}
}  // namespace cleggtune::tuning
