// report.html of `cleggtune compare` (comparison_html.h).
#include "cleggtune/report/comparison_html.h"

#include <algorithm>
#include <cmath>

#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/document.h"
#include "cleggtune/report/front_explorer.h"

namespace cleggtune {
namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"};

std::string ValueText(const std::string& metric, double v) {
  const std::string unit = MetricUnit(metric);
  return Significant(v, 4) + (unit.empty() ? "" : " " + unit);
}

}  // namespace

std::string ComparisonHtml(const tuning::ComparisonResult& r) {
  Document doc;
  doc.Heading(1, "Pareto fronts compared");
  doc.Paragraph("Each group holds the results directories of one scenario, compared on one normalisation (the full "
                "report, with the method, is `report.md`; the static figure `fronts.svg`). Click a point to see its "
                "gains and the `cleggtune pick` command of its directory; zoom with the wheel, pan by dragging, click "
                "a legend entry to hide a front. Time responses are in each tuning study's own `report.html`.");
  for (std::size_t g = 0; g < r.groups.size(); ++g) {
    const tuning::ComparisonGroup& group = r.groups[g];
    const tuning::FrontComparison& c = group.comparison;
    doc.Heading(2, group.title);
    std::vector<ExplorerSeries> series;
    for (std::size_t i = 0; i < c.fronts.size(); ++i) {
      const tuning::ComparedFront& f = c.fronts[i];
      ExplorerSeries s;
      s.key = f.name;
      s.name = f.name + " (" + std::to_string(f.points.size()) + " points, " + f.dir + ")";
      s.colour = kColours[i % 8];
      s.dashed = i >= 8;
      s.command = PickCommandTemplate(f.dir, f.name);
      for (std::size_t k = 0; k < f.points.size(); ++k) {
        ExplorerPoint p;
        p.x = f.points[k][0];
        p.y = f.points[k][1];
        p.rank = k < f.ranks.size() ? f.ranks[k] : static_cast<int>(k + 1);
        p.label = f.name + " #" + std::to_string(p.rank) + " (" + f.dir + ")";
        for (std::size_t j = 0; j < f.gain_names.size() && k < f.gains.size() && j < f.gains[k].size(); ++j)
          if (std::isfinite(f.gains[k][j])) p.gains.emplace_back(f.gain_names[j], ShortestRoundTrip(f.gains[k][j]));
        for (int o = 0; o < 2; ++o) p.metrics.emplace_back(c.objectives[o], ValueText(c.objectives[o], f.points[k][o]));
        s.points.push_back(std::move(p));
      }
      std::stable_sort(s.points.begin(), s.points.end(),
                       [](const ExplorerPoint& a, const ExplorerPoint& b) { return a.x < b.x; });
      series.push_back(std::move(s));
    }
    ExplorerOptions o;
    o.id = "compare-" + std::to_string(g);
    o.title = group.title + ": Pareto fronts of " + c.objectives[0] + " and " + c.objectives[1];
    o.x_label = MetricLabel(c.objectives[0]);
    o.y_label = MetricLabel(c.objectives[1]);
    o.fallback_html = "<p>The interactive figure needs JavaScript; the static figure is <a href=\"fronts.svg\">fronts.svg</a>.</p>";
    DocumentFigure fig;
    fig.id = "fronts-" + std::to_string(g);
    fig.caption = "The fronts of " + group.title + " (staircase: the attained region).";
    fig.inline_svg = FrontExplorerHtml(series, o);
    doc.Figure(fig);
    for (const std::string& n : group.notes) doc.Paragraph("Note: " + n + ".");
    if (!c.pairs.empty()) {
      std::vector<std::vector<std::string>> rows = {{"variant", "base", "outcome", "verdict"}};
      for (const tuning::PairVerdict& v : c.pairs)
        rows.push_back({c.fronts[v.a].name, c.fronts[v.b].name, v.outcome, v.text});
      doc.Table(std::move(rows), TableStyle::kPlain);
    }
  }
  return RenderHtml(doc, "Pareto fronts compared", ".");
}

}  // namespace cleggtune
