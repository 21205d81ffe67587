// report.html of a tuning study: the explorable fronts (front_explorer.h)
// and every front point in a table.
#include "report/tuning_report_parts.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "cleggtune/common/file_name.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/document.h"
#include "cleggtune/report/front_explorer.h"

namespace cleggtune::tuning {
namespace tuning_report {

namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string ValueText(const std::string& metric, double v) {
  const std::string unit = MetricUnit(metric);
  return Significant(v, 4) + (unit.empty() || !std::isfinite(v) ? "" : " " + unit);
}

// The gains exactly as front_<controller>.csv writes them (those the
// controller's type has).
std::vector<std::pair<std::string, std::string>> GainPairs(const std::vector<double>& gains,
                                                           const std::vector<std::string>& names,
                                                           const ControllerConfig& controller) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t i = 0; i < names.size() && i < gains.size(); ++i) {
    if (std::isnan(gains[i]) || !controller.HasKey(names[i])) continue;
    out.emplace_back(names[i], ShortestRoundTrip(gains[i]));
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> MetricPairs(const TuningStudyResult& r, const TunedPoint& p) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& m : PointColumns(r.metric_names)) out.emplace_back(m, ValueText(m, MetricValue(r.metric_names, p.metrics, m)));
  for (std::size_t i = 0; i < r.peak_names.size() && i < p.peaks.size(); ++i)
    out.emplace_back(r.peak_names[i], Significant(p.peaks[i], 4) + (r.peak_names[i] == "peak_u" ? " m/s" : " rad/s"));
  out.emplace_back("on a bound", p.on_bound.empty() ? std::string("none") : JoinStrings(p.on_bound, " "));
  return out;
}

std::string RobustWords(const TuningStudyResult& r) {
  const RobustOptions& o = *r.study.recipe.robust;
  std::string s = StatisticText(r);
  if (o.statistic == RobustStatistic::kMax) s += " (the worst of " + std::to_string(o.samples) + " plants)";
  if (o.noise_seeds > 0) s += ", each under " + std::to_string(o.noise_seeds) + " noise seeds";
  return s;
}

}  // namespace

// The explorer's series: per controller its front (a point per row of
// front_<controller>.csv, rank = the row, as `pick --rank` counts), its
// configured gains and, in a robust study, the nominal front under the
// same samples.
std::vector<ExplorerSeries> ExplorerSeriesOf(const TuningStudyResult& r) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  const bool robust = r.study.recipe.robust.has_value();
  std::vector<ExplorerSeries> out;
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerTuning& c = r.controllers[i];
    const std::string& name = c.configured.name;
    ExplorerSeries f;
    f.key = name;
    f.name = name + (robust ? " robust" : "") + " front (" + std::to_string(c.front.size()) + " points)";
    f.colour = kColours[i % 6];
    f.command = PickCommandTemplate(r.out_dir, name);
    for (std::size_t k = 0; k < c.front.size(); ++k) {
      const TunedPoint& p = c.front[k];
      ExplorerPoint e;
      e.x = p.objectives[0];
      e.y = p.objectives[1];
      e.rank = static_cast<int>(k + 1);
      e.marked = c.knee && p.archive_index == c.knee->archive_index;
      e.label = name + " #" + std::to_string(k + 1) + (e.marked ? " (knee)" : "");
      e.gains = GainPairs(p.gains, r.parameter_names, c.configured);
      e.metrics = MetricPairs(r, p);
      if (robust) e.note = "Metrics: the " + RobustWords(r) + "; peaks and time response: the nominal plant.";
      e.response = p.response;
      f.points.push_back(std::move(e));
    }
    out.push_back(std::move(f));
    if (c.robust) {
      const RobustComparison& rc = *c.robust;
      ExplorerSeries n;
      n.key = name + " nominal";
      n.name = name + " nominal front under the samples (" + std::to_string(rc.nominal_front.size()) + " points)";
      n.colour = kColours[i % 6];
      n.dashed = true;
      std::vector<std::pair<double, std::size_t>> shown;  // feasible under the samples, by objective 1
      for (std::size_t k = 0; k < rc.nominal_front.size(); ++k) {
        const SampledPoint& q = rc.nominal_sampled[k];
        if (!q.feasible) continue;
        ExplorerPoint e;
        e.x = MetricValue(r.metric_names, q.evaluation.metrics, obj[0]);
        e.y = MetricValue(r.metric_names, q.evaluation.metrics, obj[1]);
        e.rank = static_cast<int>(k + 1);
        e.marked = rc.nominal_knee && *rc.nominal_knee == k;
        e.label = name + " nominal #" + std::to_string(k + 1) + (e.marked ? " (nominal knee)" : "");
        e.gains = GainPairs(rc.nominal_front[k].gains, r.parameter_names, c.configured);
        for (const std::string& m : PointMetrics())
          e.metrics.emplace_back(m + " nominal", ValueText(m, MetricValue(r.metric_names, rc.nominal_front[k].metrics, m)));
        for (const std::string& m : PointMetrics())
          e.metrics.emplace_back(m + " " + ToString(r.study.recipe.robust->statistic),
                                 ValueText(m, MetricValue(r.metric_names, q.evaluation.metrics, m)));
        e.note = "Row " + std::to_string(k + 1) + " of front_" + SafeFileName(name) +
                 "_nominal.csv: searched on the nominal plant, plotted at its " + RobustWords(r) +
                 " (pick reads the robust front only).";
        n.points.push_back(std::move(e));
      }
      // A staircase needs the points in increasing objective 1.
      std::stable_sort(n.points.begin(), n.points.end(),
                       [](const ExplorerPoint& a, const ExplorerPoint& b) { return a.x < b.x; });
      out.push_back(std::move(n));
    }
    ExplorerSeries conf;
    conf.key = name + " configured";
    conf.name = name + " configured gains";
    conf.colour = kColours[i % 6];
    conf.staircase = false;
    conf.square = true;
    const Metrics& m = c.configured_run.metrics;
    const std::vector<double> vals = ValuesOf(m);
    if (c.configured_run.status == RunStatus::kOk) {
      ExplorerPoint e;
      const bool sampled = c.configured_sampled.has_value();
      const std::vector<double>& mv = sampled ? c.configured_sampled->evaluation.metrics : vals;
      const std::vector<std::string>& names = sampled ? r.metric_names : PointMetrics();
      e.x = MetricValue(names, mv, obj[0]);
      e.y = MetricValue(names, mv, obj[1]);
      e.rank = 0;
      e.label = name + " configured" + (c.configured_feasible ? "" : " (infeasible)");
      e.gains = GainPairs(ConfiguredGains(c.configured, r.parameter_names), r.parameter_names, c.configured);
      for (const std::string& k : PointMetrics()) e.metrics.emplace_back(k, ValueText(k, MetricValue(names, mv, k)));
      e.note = std::string("The study's gains as configured") +
               (sampled ? ", plotted at their " + RobustWords(r) : "") + ".";
      conf.points.push_back(std::move(e));
    }
    out.push_back(std::move(conf));
  }
  return out;
}

// report.html: the explorable fronts, then every front point in a table.
// Self-contained; report.md stays the full report.
std::string TuningHtml(const TuningStudyResult& r) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  const bool robust = r.study.recipe.robust.has_value();
  ExplorerOptions eo;
  eo.id = "fronts-explorer";
  eo.title = r.study.study.scenario.name + ": Pareto fronts of " + obj[0] + " and " + obj[1] +
             (robust ? " (" + StatisticText(r) + ")" : "");
  eo.x_label = MetricLabel(obj[0]) + (robust ? std::string(", ") + ToString(r.study.recipe.robust->statistic) : std::string());
  eo.y_label = MetricLabel(obj[1]) + (robust ? std::string(", ") + ToString(r.study.recipe.robust->statistic) : std::string());
  eo.response_label = "one run on the scenario's nominal plant";
  eo.help = "Large marker: the knee; square: the configured gains (an arrow at the edge when off the axes, which "
            "are fitted to the fronts)" + std::string(robust ? "; open circles, dashed: the nominal front" : "") + ".";
  // Where scripts do not run: the static figure beside the page (a second
  // inline copy would double the page of a thousand-point front).
  eo.fallback_html = "<p>The interactive figure needs JavaScript; the static figure is <a href=\"pareto.svg\">pareto.svg</a> "
                     "beside this page, every point in the tables below.</p>";

  Document doc;
  doc.Heading(1, "Tuning study `" + r.study.study.scenario.name + "`");
  if (robust)
    doc.Paragraph("**Robust study**: every metric of a front point (objectives and constraints) is the " + RobustWords(r) +
                  ". Each controller's nominal front (searched on the scenario's plant) is drawn dashed beside its "
                  "robust front, at the same statistic over the same samples (its feasible points); see report.md's "
                  "*Robust objectives* and robust.svg.");
  doc.Paragraph("The feasible non-dominated points of each tuned controller (minimising " + obj[0] + " and " + obj[1] +
                "). Click a point to see its gains, its metrics, its time response and the `cleggtune pick` command "
                "that writes it as a study; zoom with the wheel, pan by dragging, click a legend entry to hide a "
                "series. The axes are fitted to the fronts: configured gains off them are drawn as an arrow at the "
                "edge. The full report is `report.md`; every point is in the `front_<controller>.csv` files.");
  DocumentFigure fig;
  fig.id = "fronts";
  fig.caption = "Pareto fronts (staircase: the attained region); large circle: the knee; square: the configured "
                "gains. Time responses are embedded for up to " + std::to_string(TunedPoint::kResponsePoints) +
                " points of each front, spread over its ranks, and its knee.";
  fig.inline_svg = FrontExplorerHtml(ExplorerSeriesOf(r), eo);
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
