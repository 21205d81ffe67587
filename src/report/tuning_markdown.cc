// report.md of a tuning study: a Document (render/document.h) rendered as
// Markdown. (report.html, tuning_html.cc, is a page of its own: the fronts
// as inline SVG and every front point.)
#include "report/tuning_report_parts.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "cleggtune/common/file_name.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/render/document.h"
#include "schema/yaml_reader.h"
#include "tuning/nlopt_search.h"

namespace cleggtune::tuning {
namespace tuning_report {

namespace {

// A value as `<<` writes it (counts of every integer type).
template <typename T>
std::string Text(const T& value) {
  std::ostringstream o;
  o << value;
  return o.str();
}

}  // namespace

std::string ReportMarkdown(const TuningStudyResult& r) {
  const TuningRecipe& recipe = r.study.recipe;
  const std::string o1 = recipe.objectives[0], o2 = recipe.objectives[1];
  Document doc;
  doc.Heading(1, "Tuning study `" + r.study.study.scenario.name + "`");
  std::ostringstream md;
  md << "Study `" << r.study.path << "`, recipe `" << (recipe.path.empty() ? "(inline)" : recipe.path) << "` ("
     << recipe.name << "). Objectives (minimised): " << o1 << ", " << o2 << ". Constraints:";
  if (recipe.constraints.empty()) md << " none";
  for (const MetricConstraint& c : recipe.constraints) {
    md << " " << c.metric;
    if (c.min) md << " >= " << Significant(*c.min, 4);
    if (c.max) md << " <= " << Significant(*c.max, 4);
    md << ";";
  }
  md << " a run that stops early (diverged) is infeasible.";
  if (recipe.early_stop && !recipe.constraints.empty())
    md << " A run stops as soon as it exceeds a `max` constraint (early_stop; the fronts do not depend on it).";
  if (recipe.robust) md << " Every metric is the " << StatisticText(r) << " (see *Robust objectives*).";
  doc.Paragraph(md.str());
  md.str("");
  // What the study could not do as asked (summary.json's "warnings").
  for (const std::string& w : r.warnings) doc.Paragraph("**Warning:** " + w + ".");
  if (recipe.search == SearchKind::kSurrogate)
    md << "Method: surrogate search (Gaussian-process models of the objectives and constraints, batches chosen by "
          "expected hypervolume improvement; docs/tuning.md), NLopt "
       << internal::NloptVersion() << " LD_LBFGS + LN_COBYLA; budget ";
  else
    md << "Method: classic " << ToString(recipe.method) << " (" << recipe.points << " sweep points, " << recipe.starts
       << " starts), NLopt " << internal::NloptVersion() << " GN_DIRECT_L + LN_COBYLA; budget ";
  md << r.evaluations_budget << " evaluations and " << Significant(r.seconds_budget, 4) << " s per controller; seed "
     << recipe.seed << " (the fronts do not depend on the thread or rank count: summary.json says what ran). "
     << "Status: " << ToString(r.status) << ".";
  doc.Paragraph(md.str());

  doc.Heading(2, "Summary");
  std::vector<std::vector<std::string>> summary = {{"controller", "evaluations", "diverged", "infeasible",
                                                    "front points", "on a bound", "hypervolume (own)",
                                                    "hypervolume (common)", "status"}};
  for (const ControllerTuning& c : r.controllers) {
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    summary.push_back({c.configured.name, Text(c.search.archive.size()), Text(c.search.not_completed),
                       Text(c.search.infeasible), Text(c.front.size()), Text(bound),
                       Significant(c.hypervolume.hypervolume, 6), Significant(c.common_hypervolume, 6),
                       ToString(c.search.status)});
  }
  doc.Table(std::move(summary), TableStyle::kPlain);
  md.str("");
  md << "Hypervolume: area dominated in normalised units f~ = (f - ideal) / (nadir - ideal), reference point "
        "(1.1, 1.1). *Own*: ideal and nadir of the controller's own front; *common*: of the union of all fronts "
        "(ideal (" << ShortestRoundTrip(r.common.normalisation.ideal[0]) << ", "
     << ShortestRoundTrip(r.common.normalisation.ideal[1]) << "), nadir (" << ShortestRoundTrip(r.common.normalisation.nadir[0])
     << ", " << ShortestRoundTrip(r.common.normalisation.nadir[1]) << "), reference point (" << ShortestRoundTrip(r.common.reference[0])
     << ", " << ShortestRoundTrip(r.common.reference[1]) << ") in " << o1 << ", " << o2 << ").";
  doc.Paragraph(md.str());

  doc.Paragraph("A gain *on a bound* lies within 0.1 % of its scaled search range of a bound (`on_bound` in "
                "summary.json and the front CSVs): there the bound, not the plant, limits the front point.");
  doc.Heading(2, "The configured gains");
  std::vector<std::vector<std::string>> configured = {
      {"controller", "gains", "status", o1, o2, "max_error", "feasible"}};
  for (const ControllerTuning& c : r.controllers) {
    const Metrics& m = c.configured_run.metrics;
    const std::vector<double> vals = ValuesOf(m);
    configured.push_back({c.configured.name,
                          GainsText(ConfiguredGains(c.configured, r.parameter_names), r.parameter_names, c.configured),
                          ToString(c.configured_run.status), Significant(MetricValue(PointMetrics(), vals, o1), 4),
                          Significant(MetricValue(PointMetrics(), vals, o2), 4), Significant(m[Metric::kMaxError], 4),
                          c.configured_feasible ? "yes" : "**no**"});
  }
  doc.Table(std::move(configured), TableStyle::kPlain);

  if (r.controllers.size() >= 2) {
    doc.Heading(2, "Comparison of the fronts");
    std::vector<std::vector<std::string>> shares = {{"share of the front of"}};
    for (std::size_t j = 0; j < r.controllers.size(); ++j)
      shares[0].push_back("dominated by " + r.controllers[j].configured.name + "'s front");
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      std::vector<std::string> row = {r.controllers[i].configured.name};
      for (std::size_t j = 0; j < r.controllers.size(); ++j)
        row.push_back(i == j ? std::string("-") : Significant(100.0 * r.dominated_share[i][j], 3) + " %");
      shares.push_back(std::move(row));
    }
    doc.Table(std::move(shares), TableStyle::kPlain);
    doc.Paragraph("Share of each front's points dominated by some point of the other front; hypervolumes on the common "
                  "reference point in the summary above.");
    std::vector<std::string> ratios;
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      for (std::size_t j = 0; j < r.controllers.size(); ++j) {
        if (i == j) continue;
        const double a = r.controllers[i].common_hypervolume, b = r.controllers[j].common_hypervolume;
        if (b > 0) ratios.push_back(r.controllers[i].configured.name + " / " + r.controllers[j].configured.name +
                                    " hypervolume on the common reference: " + Significant(a / b, 5));
      }
    }
    if (!ratios.empty()) doc.List(std::move(ratios));
  }

  AddRobustSection(r, &doc);

  doc.Heading(2, "Knee points");
  doc.Paragraph("The knee is the front point farthest below the chord between the front's ends (in the "
                "front's normalised units). As a study for `cleggtune simulate " + r.out_dir + "/knee.yaml`:");
  std::ostringstream knees;
  knees << "controllers:\n";
  for (const ControllerTuning& c : r.controllers) {
    if (!c.knee) continue;
    const ControllerConfig& k = c.knee->controller;
    knees << "  - {name: " << yaml::QuoteString(c.configured.name + " knee") << ", type: " << k.type;
    for (const std::string& g : r.parameter_names) {
      if (k.HasKey(g)) knees << ", " << g << ": " << yaml::FormatNumber(k.Get(g));
    }
    knees << "}\n";
  }
  doc.Code(knees.str(), "yaml");

  for (const ControllerTuning& c : r.controllers) {
    doc.Heading(2, "Front of " + c.configured.name);
    md.str("");
    md << c.front.size() << " points (all in front_" << SafeFileName(c.configured.name)
       << ".csv); " << c.search.message << (c.search.message.empty() ? "" : "; ") << c.search.queries
       << " queries, " << c.search.simulations << " simulated in this session, " << c.search.replayed
       << " replayed. ";
    md << "Anchors: min " << o1 << " at " << (c.anchors[0] ? GainsText(*c.anchors[0], r.parameter_names, c.configured) : "-")
       << "; min " << o2 << " at " << (c.anchors[1] ? GainsText(*c.anchors[1], r.parameter_names, c.configured) : "-") << ".";
    doc.Paragraph(md.str());
    // At most ~25 rows, evenly along the front, with the ends and the knee.
    std::set<std::size_t> rows;
    const std::size_t n = c.front.size();
    const std::size_t shown = std::min<std::size_t>(n, 25);
    for (std::size_t k = 0; k < shown; ++k) rows.insert(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (c.knee && c.front[k].archive_index == c.knee->archive_index) rows.insert(k);
    }
    std::vector<std::vector<std::string>> table = {{"#"}};
    for (const std::string& g : r.parameter_names) table[0].push_back(g);
    for (const std::string& h : {o1, o2, std::string("max_error"), std::string("on a bound")}) table[0].push_back(h);
    for (std::size_t k : rows) {
      const TunedPoint& p = c.front[k];
      const bool is_knee = c.knee && p.archive_index == c.knee->archive_index;
      std::vector<std::string> row = {std::to_string(k + 1) + (is_knee ? " (knee)" : "")};
      for (double g : p.gains) row.push_back(std::isnan(g) ? std::string("-") : Significant(g, 4));
      row.push_back(Significant(p.objectives[0], 4));
      row.push_back(Significant(p.objectives[1], 4));
      row.push_back(Significant(MetricValue(r.metric_names, p.metrics, "max_error"), 4));
      row.push_back(JoinStrings(p.on_bound, ", "));
      table.push_back(std::move(row));
    }
    doc.Table(std::move(table), TableStyle::kPlain);
  }
  doc.Paragraph("Figure: " + r.figure + ".");
  std::string text = RenderMarkdown(doc);
  text.pop_back();  // report.md ends with one newline, not a blank line
  return text;
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
