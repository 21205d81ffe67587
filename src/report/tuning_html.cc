// report.html of a tuning study.
#include "report/tuning_report_parts.h"

#include <array>
#include <cmath>

#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/document.h"
#include "cleggtune/report/front_svg.h"

namespace cleggtune::tuning {
namespace tuning_report {

// report.html: the fronts as inline SVG (hovering a point shows its gains
// and objectives: an SVG <title> per point, no JavaScript) and every front
// point in a table. Self-contained; report.md stays the full report.
std::string TuningHtml(const TuningStudyResult& r) {
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  auto value_text = [&](const std::string& metric, double v) {
    const std::string unit = MetricUnit(metric);
    return metric + " " + Significant(v, 4) + (unit.empty() ? "" : " " + unit);
  };
  std::vector<FrontSvgSeries> series;
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerTuning& c = r.controllers[i];
    FrontSvgSeries f;
    f.name = c.configured.name + " (" + std::to_string(c.front.size()) + " points)";
    f.colour = kColours[i % 6];
    for (std::size_t k = 0; k < c.front.size(); ++k) {
      const TunedPoint& p = c.front[k];
      const bool knee = c.knee && p.archive_index == c.knee->archive_index;
      if (knee) f.highlight = f.points.size();
      f.points.push_back({p.objectives[0], p.objectives[1],
                          c.configured.name + " #" + std::to_string(k + 1) + (knee ? " (knee)" : "") + ": " +
                              GainsText(p, r.parameter_names, c.configured) + "; " + value_text(obj[0], p.objectives[0]) + ", " +
                              value_text(obj[1], p.objectives[1])});
    }
    const Metrics& m = c.configured_run.metrics;
    const std::vector<double> vals = ValuesOf(m);
    const double x = MetricValue(PointMetrics(), vals, obj[0]), y = MetricValue(PointMetrics(), vals, obj[1]);
    if (c.configured_run.status == RunStatus::kOk)
      f.extra.push_back({x, y, c.configured.name + " configured" + (c.configured_feasible ? "" : " (infeasible)") +
                                   ": " + GainsText(ConfiguredGains(c.configured, r.parameter_names), r.parameter_names, c.configured) +
                                   "; " + value_text(obj[0], x) + ", " + value_text(obj[1], y)});
    series.push_back(std::move(f));
  }
  FrontSvgOptions o;
  o.title = r.study.study.scenario.name + ": Pareto fronts of " + obj[0] + " and " + obj[1];
  o.x_label = MetricLabel(obj[0]);
  o.y_label = MetricLabel(obj[1]);

  Document doc;
  doc.Heading(1, "Tuning study `" + r.study.study.scenario.name + "`");
  doc.Paragraph("The feasible non-dominated points of each tuned controller (minimising " + obj[0] + " and " + obj[1] +
                "). Hover a point to see its gains and objectives. The full report is `report.md`; every point is in "
                "the `front_<controller>.csv` files.");
  DocumentFigure fig;
  fig.id = "fronts";
  fig.caption = "Pareto fronts (staircase: the attained region); large circle: the knee; square: the configured "
                "gains. Axes fitted to the points.";
  fig.inline_svg = FrontSvg(series, o);
  doc.Figure(fig);
  for (const ControllerTuning& c : r.controllers) {
    doc.Heading(2, "Front of " + c.configured.name);
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> head = {"#"};
    for (const std::string& g : r.parameter_names) head.push_back(g);
    for (const std::string& m : {obj[0], obj[1], std::string("max_error")}) head.push_back(MetricLabel(m));
    rows.push_back(head);
    for (std::size_t k = 0; k < c.front.size(); ++k) {
      const TunedPoint& p = c.front[k];
      const bool knee = c.knee && p.archive_index == c.knee->archive_index;
      std::vector<std::string> row = {std::to_string(k + 1) + (knee ? " (knee)" : "")};
      for (double g : p.gains) row.push_back(std::isnan(g) ? std::string("-") : Significant(g, 4));
      row.push_back(Significant(p.objectives[0], 4));
      row.push_back(Significant(p.objectives[1], 4));
      row.push_back(Significant(MetricValue(r.metric_names, p.metrics, "max_error"), 4));
      rows.push_back(row);
    }
    doc.Table(rows);
  }
  return RenderHtml(doc, "Tuning study " + r.study.study.scenario.name, ".");
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
