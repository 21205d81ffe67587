// The robust part of a tuning study's report: the statistic in words, the
// robust figure (robust.svg, robust.png) and the *Robust objectives* section of
// report.md (a section of its Document).
#include "report/tuning_report_parts.h"

#include <algorithm>
#include <array>
#include <set>
#include <sstream>

#include "cleggtune/common/file_name.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/document.h"

namespace cleggtune::tuning {
namespace tuning_report {

// ---- robust studies ----

// "max over 16 plant samples", "cvar (alpha 0.25: the worst 4 of 16) over ..."
std::string StatisticText(const TuningStudyResult& r) {
  const RobustOptions& o = *r.study.recipe.robust;
  const int S = o.samples;
  std::string s = ToString(o.statistic);
  if (o.statistic == RobustStatistic::kCvar)
    s += " (alpha " + Significant(o.alpha, 4) + ": the mean of the worst " + std::to_string(CvarCount(S, o.alpha)) +
         " of " + std::to_string(S) + ")";
  return s + " over " + std::to_string(S) + " plant samples";
}

Figure RobustFigure(const TuningStudyResult& r, const std::string& stem) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  Figure f;
  f.stem = stem;
  f.width = 900;
  f.height = 720;
  std::ostringstream plots;
  std::array<std::vector<double>, 2> shown;  // every plotted value, for the axes
  std::size_t i = 0;
  for (const ControllerTuning& c : r.controllers) {
    if (!c.robust) continue;
    const std::string colour = kColours[i % 6];
    const std::string tag = std::to_string(i++);
    std::ostringstream robust, sampled, nominal;
    for (const TunedPoint& p : c.front) {
      robust << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
      for (int k = 0; k < 2; ++k) shown[k].push_back(p.objectives[k]);
    }
    for (std::size_t k = 0; k < c.robust->nominal_front.size(); ++k) {
      const TunedPoint& p = c.robust->nominal_front[k];
      nominal << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
      for (int j = 0; j < 2; ++j) shown[j].push_back(p.objectives[j]);
      const SampledPoint& q = c.robust->nominal_sampled[k];
      if (!q.feasible) continue;
      const double x = MetricValue(r.metric_names, q.evaluation.metrics, obj[0]);
      const double y = MetricValue(r.metric_names, q.evaluation.metrics, obj[1]);
      sampled << ShortestRoundTrip(x) << " " << ShortestRoundTrip(y) << "\n";
      shown[0].push_back(x);
      shown[1].push_back(y);
    }
    const auto data = [](const std::ostringstream& o) { return o.str().empty() ? std::string("nan nan\n") : o.str(); };
    f.data.push_back({"robust_" + tag + ".dat", data(robust)});
    f.data.push_back({"sampled_" + tag + ".dat", data(sampled)});
    f.data.push_back({"nominal_" + tag + ".dat", data(nominal)});
    const std::string name = GnuplotEscape(c.configured.name);
    const std::string lc = " lc rgb '" + colour + "'";
    plots << (plots.str().empty() ? "" : ", ") << "datadir.'/robust_" << tag << ".dat' u 1:2 w steps lw 2" << lc
          << " t '" << name << ": robust front' noenhanced"
          << ", datadir.'/sampled_" << tag << ".dat' u 1:2 w p pt 6 ps 1.0" << lc << " t '" << name
          << ": nominal front under the samples (feasible points)' noenhanced"
          << ", datadir.'/nominal_" << tag << ".dat' u 1:2 w steps dt 2 lw 1" << lc << " t '" << name
          << ": nominal front on the nominal plant' noenhanced";
  }
  // TVu sums the changes of all five inputs, each in its own unit (metric_catalogue.h MetricUnit).
  const auto unit = [](const std::string& m) -> std::string {
    const std::string u = MetricUnit(m);
    return u.empty() ? "" : " (" + u + ")";
  };
  const std::string unit0 = unit(obj[0]), unit1 = unit(obj[1]);
  std::ostringstream body;
  body << "set title '" << GnuplotEscape(r.study.study.scenario.name) << ": " << GnuplotEscape(StatisticText(r)) << "' noenhanced\n"
       // The key below the plot: the fronts fill the plot from corner to corner.
       << FittedLogAxes(shown) << "set grid\nset key below Left reverse maxcols 2 font ',9'\n"
       << "set xlabel '" << GnuplotEscape(obj[0]) << unit0 << "' noenhanced\nset ylabel '" << GnuplotEscape(obj[1]) << unit1
       << "' noenhanced\n"
       << "plot " << plots.str() << "\n";
  f.body = body.str();
  return f;
}

void AddRobustSection(const TuningStudyResult& r, Document* doc) {
  if (!r.study.recipe.robust || !r.plant_samples) return;
  const RobustOptions& o = *r.study.recipe.robust;
  const PlantSamples& ps = *r.plant_samples;
  const std::string o1 = r.study.recipe.objectives[0], o2 = r.study.recipe.objectives[1];
  const auto status = [](const SampledPoint& q) {
    return q.evaluation.status.empty() ? std::string("ok") : q.evaluation.status;
  };
  doc->Heading(2, "Robust objectives");
  std::ostringstream md;
  md << "Every metric of a candidate (objectives and constraints) is the " << StatisticText(r)
     << "; a plant sample that stops early makes the candidate infeasible. The samples of B (plant_samples.csv) are "
        "drawn once from seed "
     << o.seed << " (every candidate sees the same plants) from a normal distribution around B = [";
  for (int i = 0; i < 6; ++i) md << (i ? ", " : "") << Significant(ps.mean[static_cast<std::size_t>(i)], 5);
  md << "] with standard deviations [";
  for (int i = 0; i < 6; ++i) md << (i ? ", " : "") << Significant(ps.std[static_cast<std::size_t>(i)], 3);
  md << "] (" << o.plant_uncertainty.source << ", scale " << Significant(o.plant_uncertainty.scale, 4)
     << "). Draws with B1 <= 0 or B2 <= 0 are drawn again: " << ps.redrawn << " were.";
  doc->Paragraph(md.str());
  for (const std::string& n : o.plant_uncertainty.notes) doc->Paragraph("Note: " + n + ".");
  doc->Heading(3, "The configured gains under the samples");
  std::vector<std::vector<std::string>> configured = {{"controller", "status", o1, o2, "max_error", "feasible"}};
  for (const ControllerTuning& c : r.controllers) {
    if (!c.configured_sampled) continue;
    const SampledPoint& q = *c.configured_sampled;
    configured.push_back({c.configured.name, status(q),
                          Significant(MetricValue(r.metric_names, q.evaluation.metrics, o1), 4),
                          Significant(MetricValue(r.metric_names, q.evaluation.metrics, o2), 4),
                          Significant(MetricValue(r.metric_names, q.evaluation.metrics, "max_error"), 4),
                          q.feasible ? "yes" : "**no**"});
  }
  doc->Table(std::move(configured), TableStyle::kPlain);
  for (const ControllerTuning& c : r.controllers) {
    if (!c.robust) continue;
    const RobustComparison& rc = *c.robust;
    doc->Heading(3, c.configured.name + ": the robust front beside the nominal front under the same samples");
    std::ostringstream text;
    text << "The nominal front was searched on the scenario's B with the same recipe (" << rc.nominal_search.queries
         << " queries); each of its " << rc.nominal_front.size() << " points was then run on the " << o.samples
         << " plant samples: **" << rc.nominal_sampled_infeasible << " of them are infeasible there**. Hypervolume in "
         << ToString(o.statistic) << " units on the normalisation of both (reference (1.1, 1.1)): robust front "
         << Significant(rc.robust_hypervolume, 5) << ", nominal front under the samples "
         << Significant(rc.nominal_sampled_hypervolume, 5) << " (figure: robust.svg). Under the samples "
         << Significant(100 * rc.nominal_dominated_by_robust, 3) << " % of the nominal front's feasible points are "
         << "dominated by the robust front, and " << Significant(100 * rc.robust_dominated_by_nominal, 3)
         << " % of the robust front by them.";
    doc->Paragraph(text.str());
    const std::string statistic = ToString(o.statistic);
    std::vector<std::vector<std::string>> table = {{"#", o1 + " nominal", o2 + " nominal", o1 + " " + statistic,
                                                    o2 + " " + statistic, "max_error " + statistic,
                                                    "feasible under the samples"}};
    const std::size_t n = rc.nominal_front.size();
    const std::size_t shown = std::min<std::size_t>(n, 15);
    std::set<std::size_t> rows;
    for (std::size_t k = 0; k < shown; ++k) rows.insert(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
    if (rc.nominal_knee) rows.insert(*rc.nominal_knee);
    for (std::size_t k : rows) {
      const TunedPoint& p = rc.nominal_front[k];
      const SampledPoint& q = rc.nominal_sampled[k];
      table.push_back({std::to_string(k + 1) + (rc.nominal_knee && *rc.nominal_knee == k ? " (knee)" : ""),
                       Significant(p.objectives[0], 4), Significant(p.objectives[1], 4),
                       Significant(MetricValue(r.metric_names, q.evaluation.metrics, o1), 4),
                       Significant(MetricValue(r.metric_names, q.evaluation.metrics, o2), 4),
                       Significant(MetricValue(r.metric_names, q.evaluation.metrics, "max_error"), 4),
                       q.feasible ? "yes" : "**no** (" + status(q) + ")"});
    }
    doc->Table(std::move(table), TableStyle::kPlain);
    doc->Paragraph("All points in front_" + SafeFileName(c.configured.name) +
                   "_nominal.csv; the nominal search's evaluations in evaluations_nominal.csv.");
  }
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
