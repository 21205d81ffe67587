#include "cleggtune/report/tuning_report.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/render/document.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/render/plot_data.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/report/front_svg.h"
#include "cleggtune/tuning/front_file.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "report/json_output.h"
#include "schema/yaml_reader.h"
#include "tuning/evaluations_csv.h"
#include "tuning/nlopt_search.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune::tuning {
using nlohmann::json;

namespace {

// The catalogue's run metrics (the problem also reports samples and
// stop_time, which stay in evaluations.csv).
const std::vector<std::string>& PointMetrics() { return MetricNames(); }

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


json PointJson(const TunedPoint& p, const std::vector<std::string>& parameter_names,
               const std::vector<std::string>& metric_names) {
  json j;
  // A gain the controller's type does not have is NaN: null in JSON.
  for (std::size_t i = 0; i < parameter_names.size() && i < p.gains.size(); ++i) j[parameter_names[i]] = p.gains[i];
  for (const std::string& m : PointMetrics()) {
    const double v = MetricValue(metric_names, p.metrics, m);
    if (FindMetric(m)->whole) j[m] = static_cast<long>(v);  // a count stays an integer
    else j[m] = v;
  }
  j["on_bound"] = !p.on_bound.empty();
  j["bounds"] = p.on_bound;
  return j;
}

json NormalisationJson(const HypervolumeReport& h) {
  return {{"ideal", {h.normalisation.ideal[0], h.normalisation.ideal[1]}},
          {"nadir", {h.normalisation.nadir[0], h.normalisation.nadir[1]}},
          {"reference_point_normalised", {h.reference_normalised[0], h.reference_normalised[1]}},
          {"formula", "f~_i = (f_i - ideal_i) / (nadir_i - ideal_i); hypervolume = area dominated by the front "
                      "in normalised units, bounded by reference_point_normalised"}};
}

// ---- files ----

std::string FrontCsv(const ControllerTuning& c, const std::vector<std::string>& parameter_names,
                     const std::vector<std::string>& metric_names) {
  FrontTable t;
  t.gain_names = parameter_names;
  t.metric_names = PointMetrics();
  for (std::size_t k = 0; k < c.front.size(); ++k) {
    const TunedPoint& p = c.front[k];
    FrontRow row;
    row.rank = static_cast<int>(k + 1);
    row.gains = p.gains;
    for (const std::string& m : PointMetrics()) row.metrics.push_back(MetricValue(metric_names, p.metrics, m));
    row.on_bound = p.on_bound;
    row.knee = c.knee && c.knee->archive_index == p.archive_index;
    row.subproblem = c.search.archive[p.archive_index].subproblem;
    t.rows.push_back(std::move(row));
  }
  return FrontTableCsv(t);
}

std::string KneeStudyYaml(const TuningStudyResult& r) {
  StudyConfig s = r.study.study;
  s.scenario.name = r.study.study.scenario.name + "_knee";
  s.controllers.clear();
  std::set<std::string> names;
  for (const ControllerTuning& c : r.controllers) {
    s.controllers.push_back(c.configured);
    names.insert(c.configured.name);
  }
  for (const ControllerTuning& c : r.controllers) {
    if (!c.knee) continue;
    ControllerConfig k = c.knee->controller;
    k.name = c.configured.name + " knee";
    while (names.count(k.name)) k.name += "'";
    names.insert(k.name);
    s.controllers.push_back(k);
  }
  std::ostringstream out;
  out << "# The knee gains of each tuned front next to the configured gains, on the\n"
      << "# study's scenario: cleggtune simulate " << r.out_dir << "/knee.yaml\n";
  return out.str() + ToYaml(s);
}

std::string Gnu(const std::string& s) { return GnuplotEscape(s); }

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

Figure ParetoFigure(const TuningStudyResult& r, const std::string& stem) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  Figure f;
  f.stem = stem;
  f.width = 1300;
  f.height = 560;
  std::ostringstream plots_front, plots_all;
  std::vector<std::pair<double, double>> configured_points;
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerTuning& c = r.controllers[i];
    const std::string colour = kColours[i % 6];
    std::ostringstream front, bound, knee, conf;
    for (const TunedPoint& p : c.front) {
      front << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
      if (!p.on_bound.empty()) bound << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
    }
    if (c.knee) knee << ShortestRoundTrip(c.knee->objectives[0]) << " " << ShortestRoundTrip(c.knee->objectives[1]) << "\n";
    const double c1 = MetricValue(PointMetrics(), ValuesOf(c.configured_run.metrics), obj[0]);
    const double c2 = MetricValue(PointMetrics(), ValuesOf(c.configured_run.metrics), obj[1]);
    const bool conf_plottable = std::isfinite(c1) && std::isfinite(c2) && c1 > 0 && c2 > 0;
    if (conf_plottable) {
      conf << ShortestRoundTrip(c1) << " " << ShortestRoundTrip(c2) << "\n";
      configured_points.emplace_back(c1, c2);
    }
    const std::string tag = std::to_string(i);
    f.data.push_back({"front_" + tag + ".dat", front.str().empty() ? "nan nan\n" : front.str()});
    f.data.push_back({"bound_" + tag + ".dat", bound.str().empty() ? "nan nan\n" : bound.str()});
    f.data.push_back({"knee_" + tag + ".dat", knee.str().empty() ? "nan nan\n" : knee.str()});
    f.data.push_back({"conf_" + tag + ".dat", conf.str().empty() ? "nan nan\n" : conf.str()});
    const std::string name = Gnu(c.configured.name);
    const std::string lc = " lc rgb '" + colour + "'";
    std::ostringstream conf_title;
    conf_title << name << " configured gains";
    if (c.configured_run.status != RunStatus::kOk) conf_title << " (diverged)";
    else if (!c.configured_feasible) conf_title << " (infeasible, max error "
                                                << Significant(c.configured_run.metrics[Metric::kMaxError], 3) << " m)";
    std::string sep = i ? ", " : "";
    // The attained region of a front is a staircase: steps, then the points.
    plots_front << sep << "datadir.'/front_" << tag << ".dat' u 1:2 w steps lw 1.2" << lc << " t '" << name
                << " front (" << c.front.size() << " points)' noenhanced"
                << ", datadir.'/front_" << tag << ".dat' u 1:2 w p pt 7 ps 0.35" << lc << " notitle"
                << ", datadir.'/bound_" << tag << ".dat' u 1:2 w p pt 6 ps 0.9" << lc << " t '" << name
                << ": gains on a bound' noenhanced"
                << ", datadir.'/knee_" << tag << ".dat' u 1:2 w p pt 9 ps 2.6" << lc << " t '" << name
                << " knee' noenhanced";
    plots_all << sep << "datadir.'/front_" << tag << ".dat' u 1:2 w steps lw 2" << lc << " t '" << name
              << " front' noenhanced"
              << ", datadir.'/knee_" << tag << ".dat' u 1:2 w p pt 9 ps 2.2" << lc << " notitle"
              << ", datadir.'/conf_" << tag << ".dat' u 1:2 w p pt 5 ps 1.6" << lc << " t '" << conf_title.str()
              << "' noenhanced";
  }
  // Log axes fitted to what each panel shows (gnuplot would round them out
  // to whole decades: a front over IAE 0.0055-0.0105 would fill a tenth of
  // a 0.001-0.1 axis); the right panel adds the configured gains.
  std::array<std::vector<double>, 2> front_v, all_v;
  for (const ControllerTuning& c : r.controllers) {
    for (const TunedPoint& p : c.front)
      for (int k = 0; k < 2; ++k) front_v[k].push_back(p.objectives[k]);
    for (int k = 0; k < 2; ++k) all_v[k] = front_v[k];
  }
  for (const auto& [x, y] : configured_points) all_v[0].push_back(x), all_v[1].push_back(y);
  std::ostringstream body;
  body << "set multiplot layout 1,2 title '" << Gnu(r.study.study.scenario.name) << ": Pareto fronts of "
       << Gnu(obj[0]) << " and " << Gnu(obj[1]) << " (feasible evaluations)' noenhanced\n"
       // `set key default` first: the body runs once per terminal (SVG, then
       // PNG), and the second panel's `at` would otherwise carry over.
       << "set grid\nset key default\nset key bottom left font ',9'\n"
       << "set xlabel '" << Gnu(MetricLabel(obj[0])) << ", log scale' noenhanced\nset ylabel '"
       << Gnu(MetricLabel(obj[1])) << ", log scale' noenhanced\n"
       << "set title 'fronts (open circles: a gain on its search bound)'\n" << FittedLogAxes(front_v)
       << "plot " << plots_front.str() << "\n"
       // The configured gains sit far up and right of the fronts, which fall
       // from the left: the key goes into the top-left corner, where neither is.
       << "set title 'with the configured gains (squares)'\nset key at graph 0.02, graph 0.98 left top Left reverse font ',9'\n"
       << FittedLogAxes(all_v)
       << "plot " << plots_all.str() << "\n"
       << "unset multiplot\n";
  f.body = body.str();
  return f;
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

json SampledJson(const SampledPoint& p, const std::vector<std::string>& metric_names) {
  json j;
  j["status"] = p.evaluation.status.empty() ? "ok" : p.evaluation.status;
  j["feasible"] = p.feasible;
  for (const std::string& m : PointMetrics()) j[m] = MetricValue(metric_names, p.evaluation.metrics, m);
  return j;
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
    const std::string name = Gnu(c.configured.name);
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
  body << "set title '" << Gnu(r.study.study.scenario.name) << ": " << Gnu(StatisticText(r)) << "' noenhanced\n"
       // The key below the plot: the fronts fill the plot from corner to corner.
       << FittedLogAxes(shown) << "set grid\nset key below Left reverse maxcols 2 font ',9'\n"
       << "set xlabel '" << Gnu(obj[0]) << unit0 << "' noenhanced\nset ylabel '" << Gnu(obj[1]) << unit1
       << "' noenhanced\n"
       << "plot " << plots.str() << "\n";
  f.body = body.str();
  return f;
}

std::string RobustMarkdown(const TuningStudyResult& r) {
  if (!r.study.recipe.robust || !r.plant_samples) return "";
  const RobustOptions& o = *r.study.recipe.robust;
  const PlantSamples& ps = *r.plant_samples;
  const std::string o1 = r.study.recipe.objectives[0], o2 = r.study.recipe.objectives[1];
  std::ostringstream md;
  md << "## Robust objectives\n\n"
     << "Every metric of a candidate (objectives and constraints) is the " << StatisticText(r)
     << "; a plant sample that stops early makes the candidate infeasible. The samples of B (plant_samples.csv) are "
        "drawn once from seed "
     << o.seed << " (every candidate sees the same plants) from a normal distribution around B = [";
  for (int i = 0; i < 6; ++i) md << (i ? ", " : "") << Significant(ps.mean[static_cast<std::size_t>(i)], 5);
  md << "] with standard deviations [";
  for (int i = 0; i < 6; ++i) md << (i ? ", " : "") << Significant(ps.std[static_cast<std::size_t>(i)], 3);
  md << "] (" << o.plant_uncertainty.source << ", scale " << Significant(o.plant_uncertainty.scale, 4)
     << "). Draws with B1 <= 0 or B2 <= 0 are drawn again: " << ps.redrawn << " were.\n\n";
  for (const std::string& n : o.plant_uncertainty.notes) md << "Note: " << n << ".\n\n";
  md << "### The configured gains under the samples\n\n| controller | status | " << o1 << " | " << o2
     << " | max_error | feasible |\n|---|---|---|---|---|---|\n";
  for (const ControllerTuning& c : r.controllers) {
    if (!c.configured_sampled) continue;
    const SampledPoint& q = *c.configured_sampled;
    md << "| " << c.configured.name << " | " << (q.evaluation.status.empty() ? "ok" : q.evaluation.status) << " | "
       << Significant(MetricValue(r.metric_names, q.evaluation.metrics, o1), 4) << " | "
       << Significant(MetricValue(r.metric_names, q.evaluation.metrics, o2), 4) << " | "
       << Significant(MetricValue(r.metric_names, q.evaluation.metrics, "max_error"), 4) << " | "
       << (q.feasible ? "yes" : "**no**") << " |\n";
  }
  md << "\n";
  for (const ControllerTuning& c : r.controllers) {
    if (!c.robust) continue;
    const RobustComparison& rc = *c.robust;
    md << "### " << c.configured.name << ": the robust front beside the nominal front under the same samples\n\n"
       << "The nominal front was searched on the scenario's B with the same recipe (" << rc.nominal_search.queries
       << " queries); each of its " << rc.nominal_front.size() << " points was then run on the " << o.samples
       << " plant samples: **" << rc.nominal_sampled_infeasible << " of them are infeasible there**. Hypervolume in "
       << ToString(o.statistic) << " units on the normalisation of both (reference (1.1, 1.1)): robust front "
       << Significant(rc.robust_hypervolume, 5) << ", nominal front under the samples "
       << Significant(rc.nominal_sampled_hypervolume, 5) << " (figure: robust.svg). Under the samples "
       << Significant(100 * rc.nominal_dominated_by_robust, 3) << " % of the nominal front's feasible points are "
       << "dominated by the robust front, and " << Significant(100 * rc.robust_dominated_by_nominal, 3)
       << " % of the robust front by them.\n\n";
    md << "| # | " << o1 << " nominal | " << o2 << " nominal | " << o1 << " " << ToString(o.statistic) << " | " << o2
       << " " << ToString(o.statistic) << " | max_error " << ToString(o.statistic)
       << " | feasible under the samples |\n|---|---|---|---|---|---|---|\n";
    const std::size_t n = rc.nominal_front.size();
    const std::size_t shown = std::min<std::size_t>(n, 15);
    std::set<std::size_t> rows;
    for (std::size_t k = 0; k < shown; ++k) rows.insert(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
    if (rc.nominal_knee) rows.insert(*rc.nominal_knee);
    for (std::size_t k : rows) {
      const TunedPoint& p = rc.nominal_front[k];
      const SampledPoint& q = rc.nominal_sampled[k];
      md << "| " << k + 1 << (rc.nominal_knee && *rc.nominal_knee == k ? " (knee)" : "") << " | "
         << Significant(p.objectives[0], 4) << " | " << Significant(p.objectives[1], 4) << " | "
         << Significant(MetricValue(r.metric_names, q.evaluation.metrics, o1), 4) << " | "
         << Significant(MetricValue(r.metric_names, q.evaluation.metrics, o2), 4) << " | "
         << Significant(MetricValue(r.metric_names, q.evaluation.metrics, "max_error"), 4) << " | "
         << (q.feasible ? "yes" : "**no** (" + (q.evaluation.status.empty() ? std::string("ok") : q.evaluation.status) +
                                      ")")
         << " |\n";
    }
    md << "\nAll points in front_" << SafeFileName(c.configured.name) << "_nominal.csv; the nominal search's "
       << "evaluations in evaluations_nominal.csv.\n\n";
  }
  return md.str();
}

std::string ReportMarkdown(const TuningStudyResult& r) {
  const TuningRecipe& recipe = r.study.recipe;
  const std::string o1 = recipe.objectives[0], o2 = recipe.objectives[1];
  std::ostringstream md;
  md << "# Tuning study `" << r.study.study.scenario.name << "`\n\n";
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
  md << "\n\n";
  if (recipe.search == SearchKind::kSurrogate)
    md << "Method: surrogate search (Gaussian-process models of the objectives and constraints, batches chosen by "
          "expected hypervolume improvement; docs/tuning.md), NLopt "
       << internal::NloptVersion() << " LD_LBFGS + LN_COBYLA; budget ";
  else
    md << "Method: classic " << ToString(recipe.method) << " (" << recipe.points << " sweep points, " << recipe.starts
       << " starts), NLopt " << internal::NloptVersion() << " GN_DIRECT_L + LN_COBYLA; budget ";
  md << r.evaluations_budget << " evaluations and " << Significant(r.seconds_budget, 4) << " s per controller; seed "
     << recipe.seed << "; " << (r.ranks > 1 ? std::to_string(r.ranks) + " MPI ranks x " : std::string()) << r.threads
     << " threads. Status: " << ToString(r.status) << ".\n\n";

  md << "## Summary\n\n";
  md << "| controller | evaluations | diverged | infeasible | front points | on a bound | hypervolume (own) | "
        "hypervolume (common) | status |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const ControllerTuning& c : r.controllers) {
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    md << "| " << c.configured.name << " | " << c.search.archive.size() << " | " << c.search.not_completed << " | "
       << c.search.infeasible << " | " << c.front.size() << " | " << bound << " | " << Significant(c.hypervolume.hypervolume, 6)
       << " | " << Significant(c.common_hypervolume, 6) << " | " << ToString(c.search.status) << " |\n";
  }
  md << "\nHypervolume: area dominated in normalised units f~ = (f - ideal) / (nadir - ideal), reference point "
        "(1.1, 1.1). *Own*: ideal and nadir of the controller's own front; *common*: of the union of all fronts "
        "(ideal (" << ShortestRoundTrip(r.common.normalisation.ideal[0]) << ", "
     << ShortestRoundTrip(r.common.normalisation.ideal[1]) << "), nadir (" << ShortestRoundTrip(r.common.normalisation.nadir[0])
     << ", " << ShortestRoundTrip(r.common.normalisation.nadir[1]) << "), reference point (" << ShortestRoundTrip(r.common.reference[0])
     << ", " << ShortestRoundTrip(r.common.reference[1]) << ") in " << o1 << ", " << o2 << ").\n\n";

  md << "A gain *on a bound* lies within 0.1 % of its scaled search range of a bound (`on_bound` in "
        "summary.json and the front CSVs): there the bound, not the plant, limits the front point.\n\n";
  md << "## The configured gains\n\n| controller | gains | status | " << o1 << " | " << o2
     << " | max_error | feasible |\n|---|---|---|---|---|---|---|\n";
  for (const ControllerTuning& c : r.controllers) {
    const Metrics& m = c.configured_run.metrics;
    const std::vector<double> vals = ValuesOf(m);
    md << "| " << c.configured.name << " | " << GainsText(ConfiguredGains(c.configured, r.parameter_names), r.parameter_names, c.configured)
       << " | "
       << ToString(c.configured_run.status) << " | " << Significant(MetricValue(PointMetrics(), vals, o1), 4) << " | "
       << Significant(MetricValue(PointMetrics(), vals, o2), 4) << " | " << Significant(m[Metric::kMaxError], 4) << " | "
       << (c.configured_feasible ? "yes" : "**no**") << " |\n";
  }
  md << "\n";

  if (r.controllers.size() >= 2) {
    md << "## Comparison of the fronts\n\n| share of the front of |";
    for (std::size_t j = 0; j < r.controllers.size(); ++j)
      md << " dominated by " << r.controllers[j].configured.name << "'s front |";
    md << "\n|---|";
    for (std::size_t j = 0; j < r.controllers.size(); ++j) md << "---|";
    md << "\n";
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      md << "| " << r.controllers[i].configured.name << " |";
      for (std::size_t j = 0; j < r.controllers.size(); ++j)
        md << " " << (i == j ? std::string("-") : Significant(100.0 * r.dominated_share[i][j], 3) + " %") << " |";
      md << "\n";
    }
    md << "\nShare of each front's points dominated by some point of the other front; hypervolumes on the common "
          "reference point in the summary above.\n\n";
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      for (std::size_t j = 0; j < r.controllers.size(); ++j) {
        if (i == j) continue;
        const double a = r.controllers[i].common_hypervolume, b = r.controllers[j].common_hypervolume;
        if (b > 0) md << "- " << r.controllers[i].configured.name << " / " << r.controllers[j].configured.name
                      << " hypervolume on the common reference: " << Significant(a / b, 5) << "\n";
      }
    }
    md << "\n";
  }

  md << RobustMarkdown(r);

  md << "## Knee points\n\nThe knee is the front point farthest below the chord between the front's ends (in the "
        "front's normalised units). As a study for `cleggtune simulate " << r.out_dir << "/knee.yaml`:\n\n```yaml\ncontrollers:\n";
  for (const ControllerTuning& c : r.controllers) {
    if (!c.knee) continue;
    const ControllerConfig& k = c.knee->controller;
    md << "  - {name: " << yaml::QuoteString(c.configured.name + " knee") << ", type: " << k.type;
    for (const std::string& g : r.parameter_names) {
      if (k.HasKey(g)) md << ", " << g << ": " << yaml::FormatNumber(k.Get(g));
    }
    md << "}\n";
  }
  md << "```\n\n";

  for (const ControllerTuning& c : r.controllers) {
    md << "## Front of " << c.configured.name << "\n\n";
    md << c.front.size() << " points (all in front_" << SafeFileName(c.configured.name)
       << ".csv); " << c.search.message << (c.search.message.empty() ? "" : "; ") << c.search.queries
       << " queries, " << c.search.simulations << " simulated in this session, " << c.search.replayed
       << " replayed. ";
    md << "Anchors: min " << o1 << " at " << (c.anchors[0] ? GainsText(*c.anchors[0], r.parameter_names, c.configured) : "-")
       << "; min " << o2 << " at " << (c.anchors[1] ? GainsText(*c.anchors[1], r.parameter_names, c.configured) : "-") << ".\n\n";
    // At most ~25 rows, evenly along the front, with the ends and the knee.
    std::set<std::size_t> rows;
    const std::size_t n = c.front.size();
    const std::size_t shown = std::min<std::size_t>(n, 25);
    for (std::size_t k = 0; k < shown; ++k) rows.insert(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (c.knee && c.front[k].archive_index == c.knee->archive_index) rows.insert(k);
    }
    md << "| # |";
    for (const std::string& g : r.parameter_names) md << " " << g << " |";
    md << " " << o1 << " | " << o2 << " | max_error | on a bound |\n|---|";
    for (std::size_t g = 0; g < r.parameter_names.size(); ++g) md << "---|";
    md << "---|---|---|---|\n";
    for (std::size_t k : rows) {
      const TunedPoint& p = c.front[k];
      const bool is_knee = c.knee && p.archive_index == c.knee->archive_index;
      md << "| " << k + 1 << (is_knee ? " (knee)" : "") << " |";
      for (double g : p.gains) md << " " << (std::isnan(g) ? std::string("-") : Significant(g, 4)) << " |";
      md << " " << Significant(p.objectives[0], 4) << " | "
         << Significant(p.objectives[1], 4) << " | " << Significant(MetricValue(r.metric_names, p.metrics, "max_error"), 4) << " | "
         << JoinStrings(p.on_bound, ", ") << " |\n";
    }
    md << "\n";
  }
  md << "Figure: " << r.figure << ".\n";
  return md.str();
}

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

}  // namespace

std::vector<std::string> TuningResultFiles(const TuningStudy& t) {
  std::vector<std::string> names = {"evaluations.csv", "study.yaml", "recipe.yaml", "knee.yaml",
                                    "report.md",       "report.html",  "summary.json", "pareto.svg", "pareto.png"};
  for (const std::string& name : t.tune) names.push_back("front_" + SafeFileName(name) + ".csv");
  if (t.recipe.robust) {
    for (const char* n : {"plant_samples.csv", "evaluations_nominal.csv", "robust.svg", "robust.png"}) names.push_back(n);
    for (const std::string& name : t.tune) names.push_back("front_" + SafeFileName(name) + "_nominal.csv");
  }
  return names;
}

void WriteTuningResults(TuningStudyResult& res, bool draw_figure, OutputDirectory::Transaction& files) {
  for (const ControllerTuning& c : res.controllers)
    files.Write("front_" + SafeFileName(c.configured.name) + ".csv", FrontCsv(c, res.parameter_names, res.metric_names));
  files.Write("knee.yaml", KneeStudyYaml(res));
  bool any_nominal = false;
  for (const ControllerTuning& c : res.controllers) {
    if (!c.robust) continue;
    any_nominal = true;
    files.Write("front_" + SafeFileName(c.configured.name) + "_nominal.csv",
                NominalFrontCsv(c, res.parameter_names, res.metric_names));
  }
  if (any_nominal) files.Write("evaluations_nominal.csv", NominalEvaluationsCsv(res));
  if (!draw_figure) {
    res.figure = "not drawn (disabled)";
  } else if (res.status == SearchStatus::kInterrupted && CancellationRequested()) {
    // The set of a study stopped by Ctrl-C is committed at once, without
    // running gnuplot (which would see the flag and end the workflow).
    res.figure = "not drawn (interrupted: --resume draws it)";
  } else if (!GnuplotAvailable()) {
    res.figure = "not drawn: gnuplot not found on PATH";
  } else {
    try {
      DrawFigure(ParetoFigure(res, files.StagedPath("pareto")));
      res.figure = "pareto.svg, pareto.png";
      if (any_nominal) {
        DrawFigure(RobustFigure(res, files.StagedPath("robust")));
        res.figure += ", robust.svg, robust.png";
      }
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      res.figure = std::string("not drawn: ") + e.what();
    }
  }
  files.Write("report.md", ReportMarkdown(res));
  files.Write("report.html", TuningHtml(res));
}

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


std::string TuningJson(const TuningStudyResult& r, int indent) {
  const TuningRecipe& recipe = r.study.recipe;
  json j;
  j["study"] = r.study.study.scenario.name;
  j["study_file"] = r.study.path;
  j["recipe"] = {{"name", recipe.name}, {"file", recipe.path}};
  j["objectives"] = {recipe.objectives[0], recipe.objectives[1]};
  json constraints = json::array();
  for (const MetricConstraint& c : recipe.constraints) {
    json jc = {{"metric", c.metric}};
    if (c.max) jc["max"] = *c.max;
    if (c.min) jc["min"] = *c.min;
    constraints.push_back(jc);
  }
  j["constraints"] = constraints;
  j["early_stop"] = recipe.early_stop;
  if (recipe.robust && r.plant_samples) {
    const RobustOptions& o = *recipe.robust;
    j["robust"] = {{"samples", o.samples},
                   {"statistic", ToString(o.statistic)},
                   {"alpha", o.alpha},
                   {"seed", o.seed},
                   {"source", o.plant_uncertainty.source},
                   {"scale", o.plant_uncertainty.scale},
                   {"mean", r.plant_samples->mean},
                   {"std", r.plant_samples->std},
                   {"redrawn", r.plant_samples->redrawn},
                   {"notes", o.plant_uncertainty.notes},
                   {"plant_samples", "plant_samples.csv"}};
  }
  j["controllers"] = json::array();
  for (const ControllerTuning& c : r.controllers) {
    json jc;
    jc["controller"] = c.configured.name;
    jc["type"] = c.configured.type;
    jc["hypervolume"] = c.hypervolume.hypervolume;
    jc["reference_point"] = {c.hypervolume.reference[0], c.hypervolume.reference[1]};
    jc["normalisation"] = NormalisationJson(c.hypervolume);
    jc["common_hypervolume"] = c.common_hypervolume;
    jc["front_points"] = c.front.size();
    json front = json::array();
    for (const TunedPoint& p : c.front) front.push_back(PointJson(p, r.parameter_names, r.metric_names));
    jc["front"] = front;
    jc["knee"] = c.knee ? PointJson(*c.knee, r.parameter_names, r.metric_names) : json::object();
    jc["anchors"] = json::object();
    for (int a = 0; a < 2; ++a)
      jc["anchors"][recipe.objectives[static_cast<std::size_t>(a)]] =
          c.anchors[a] ? PointJson(*c.anchors[a], r.parameter_names, r.metric_names) : json::object();
    jc["evaluations"] = c.search.archive.size();
    jc["diverged"] = c.search.not_completed;
    jc["exceeded"] = c.search.exceeded;
    jc["stopped_early"] = c.search.stopped_early;
    {
      // Samples simulated in this session's evaluations (the early stop's saving shows here).
      double simulated = 0.0;
      for (const ArchiveEntry& e : c.search.archive)
        if (!e.replayed) simulated += MetricValue(r.metric_names, e.evaluation.metrics, "samples");
      jc["simulated_samples"] = simulated;
    }
    if (recipe.robust) {
      jc["robust"] = {{"samples", recipe.robust->samples},
                      {"statistic", ToString(recipe.robust->statistic)},
                      {"alpha", recipe.robust->alpha}};
      if (c.configured_sampled) jc["configured_sampled"] = SampledJson(*c.configured_sampled, r.metric_names);
      if (c.robust) {
        const RobustComparison& rc = *c.robust;
        json nominal;
        nominal["queries"] = rc.nominal_search.queries;
        nominal["robust_hypervolume"] = rc.robust_hypervolume;
        nominal["sampled_hypervolume"] = rc.nominal_sampled_hypervolume;
        nominal["sampled_infeasible"] = rc.nominal_sampled_infeasible;
        nominal["dominated_by_robust"] = rc.nominal_dominated_by_robust;
        nominal["robust_dominated_by_nominal"] = rc.robust_dominated_by_nominal;
        nominal["front"] = json::array();
        for (std::size_t k = 0; k < rc.nominal_front.size(); ++k) {
          json p = PointJson(rc.nominal_front[k], r.parameter_names, r.metric_names);
          p["sampled"] = SampledJson(rc.nominal_sampled[k], r.metric_names);
          nominal["front"].push_back(p);
        }
        nominal["knee"] = json::object();
        if (rc.nominal_knee) {
          nominal["knee"] = PointJson(rc.nominal_front[*rc.nominal_knee], r.parameter_names, r.metric_names);
          nominal["knee"]["sampled"] = SampledJson(rc.nominal_sampled[*rc.nominal_knee], r.metric_names);
        }
        jc["nominal"] = nominal;
      }
    }
    jc["infeasible"] = c.search.infeasible;
    jc["queries"] = c.search.queries;
    jc["simulated"] = c.search.simulations;
    jc["replayed"] = c.search.replayed;
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    jc["front_points_on_bound"] = bound;
    jc["searched_gains"] = json::array();
    for (const GainRange& g : c.space.gains)
      jc["searched_gains"].push_back({{"name", g.name}, {"min", g.min}, {"max", g.max}, {"scale", ToString(g.scale)}, {"zero", g.zero}});
    jc["configured"] = json::object();
    {
      const std::vector<double> g = ConfiguredGains(c.configured, r.parameter_names);
      for (std::size_t i = 0; i < g.size(); ++i) jc["configured"][r.parameter_names[i]] = g[i];
    }
    jc["configured"]["status"] = ToString(c.configured_run.status);
    jc["configured"]["message"] = c.configured_run.message;
    jc["configured"]["feasible"] = c.configured_feasible;
    jc["configured"].update(MetricsJson(c.configured_run.metrics));
    jc["status"] = ToString(c.search.status);
    jc["message"] = c.search.message;
    jc["wall_ms"] = c.wall_ms;
    jc["search_wall_ms"] = c.search.wall_ms;
    jc["rounds"] = c.search.rounds;
    jc["seed"] = recipe.seed;
    jc["threads"] = c.search.threads;
    jc["budget"] = {{"evaluations", r.evaluations_budget}, {"seconds", r.seconds_budget}, {"starts", recipe.starts}};
    jc["search"] = ToString(recipe.search);
    jc["method"] = ToString(recipe.method);
    jc["surrogate_ms"] = c.search.surrogate_ms;
    jc["points"] = recipe.points;
    jc["nlopt"] = {{"version", internal::NloptVersion()},
                   {"algorithms", {"GN_DIRECT_L", "LN_COBYLA"}},
                   {"results", c.search.nlopt_results}};
    j["controllers"].push_back(jc);
  }
  json common;
  common["reference_point"] = {r.common.reference[0], r.common.reference[1]};
  common["normalisation"] = NormalisationJson(r.common);
  common["hypervolume"] = json::object();
  common["dominated_share"] = json::object();
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const std::string& name = r.controllers[i].configured.name;
    common["hypervolume"][name] = r.controllers[i].common_hypervolume;
    json shares = json::object();
    for (std::size_t j2 = 0; j2 < r.controllers.size(); ++j2)
      if (j2 != i) shares[r.controllers[j2].configured.name] = r.dominated_share[i][j2];
    common["dominated_share"][name] = shares;
  }
  j["common"] = common;
  j["status"] = ToString(r.status);
  j["preloaded_evaluations"] = r.preloaded;
  j["resume_rejected"] = r.resume_rejected;
  j["out_dir"] = r.out_dir;
  j["figure"] = r.figure;
  j["threads"] = r.threads;
  j["ranks"] = r.ranks;
  j["versions"] = {{"cleggtune", CLEGGTUNE_VERSION}, {"nlopt", internal::NloptVersion()}};
  j["wall_ms"] = r.wall_ms;
  return j.dump(indent);
}

std::string TuningTable(const TuningStudyResult& r) {
  const auto& o = r.study.recipe.objectives;
  std::ostringstream out;
  out << std::left << std::setw(14) << "controller" << std::right << std::setw(8) << "evals" << std::setw(9)
      << "diverged" << std::setw(11) << "infeasible" << std::setw(8) << "front" << std::setw(9) << "bound"
      << std::setw(10) << "HV own" << std::setw(11) << "HV common" << std::setw(10) << "wall s"
      << "  status\n";
  for (const ControllerTuning& c : r.controllers) {
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    out << std::left << std::setw(14) << c.configured.name << std::right << std::setw(8) << c.search.archive.size()
        << std::setw(9) << c.search.not_completed << std::setw(11) << c.search.infeasible << std::setw(8)
        << c.front.size() << std::setw(9) << bound << std::setw(10) << Fixed(c.hypervolume.hypervolume, 4)
        << std::setw(11) << Fixed(c.common_hypervolume, 4) << std::setw(10) << Fixed(c.wall_ms / 1000.0, 1) << "  "
        << ToString(c.search.status) << "\n";
  }
  for (const ControllerTuning& c : r.controllers) {
    if (c.knee) {
      out << c.configured.name << " knee: " << GainsText(*c.knee, r.parameter_names, c.configured) << " -> " << o[0] << " " << Significant(c.knee->objectives[0], 4)
          << ", " << o[1] << " " << Significant(c.knee->objectives[1], 4) << "\n";
    }
    out << c.configured.name << " configured gains: " << ToString(c.configured_run.status) << ", " << "max_error "
        << Significant(c.configured_run.metrics[Metric::kMaxError], 4) << " m" << (c.configured_feasible ? "" : " (infeasible)") << "\n";
  }
  out << "common reference point (" << Significant(r.common.reference[0], 4) << ", " << Significant(r.common.reference[1], 4) << ") in ("
      << o[0] << ", " << o[1] << ")\n";
  return out.str();
}

}  // namespace cleggtune::tuning
