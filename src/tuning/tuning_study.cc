#include "cleggtune/tuning/tuning_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/gnuplot.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "common/json_output.h"
#include "config/yaml_reader.h"
#include "tuning/evaluations_csv.h"
#include "tuning/nlopt_search.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune::tuning {
namespace fs = std::filesystem;
using internal::FormatDouble;
using nlohmann::json;

namespace {

double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// Files of an earlier session in the results directory (regular files only:
// CheckTargets refused anything else before they are read).
std::string ReadText(const std::string& path) { return InputFile::Open(path, "results file").ReadAll(); }

// Whether the study.yaml an earlier session wrote describes the same study:
// the same text, or (written by another version's writer) the same study
// once read back and written again.
bool SameStudy(const std::string& study_path, const std::string& study_yaml) {
  if (ReadText(study_path) == study_yaml) return true;
  try {
    return ToYaml(LoadStudyConfig(study_path)) == study_yaml;
  } catch (const ConfigError&) {
    return false;  // not a study this version reads: not the same one
  }
}

// The six run metrics of SPEC §4 (the problem also reports samples and
// stop_time, which stay in evaluations.csv).
const std::vector<std::string>& PointMetrics() {
  static const std::vector<std::string> names = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  return names;
}

double MetricValue(const std::vector<std::string>& names, const std::vector<double>& values,
                   const std::string& name) {
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
    if (names[i] == name) return values[i];
  }
  return std::nan("");
}

TunedPoint MakePoint(const ClosedLoopProblem& problem, const FrontSearchResult& search, std::size_t index) {
  const ArchiveEntry& e = search.archive[index];
  TunedPoint p;
  p.archive_index = index;
  p.controller = problem.ControllerWithParameters(e.parameters);
  p.gains = e.parameters;
  p.metrics = e.evaluation.metrics;
  p.objectives = e.objectives;
  p.on_bound = problem.space().OnBound(e.x);
  p.feasible = e.feasible;
  return p;
}

std::string JoinStrings(const std::vector<std::string>& items, const std::string& sep) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : sep) + i;
  return s;
}

json PointJson(const TunedPoint& p, const std::vector<std::string>& metric_names) {
  json j;
  const auto& gains = ClosedLoopProblem::GainNames();
  for (std::size_t i = 0; i < gains.size(); ++i) j[gains[i]] = p.gains[i];
  for (const std::string& m : PointMetrics()) {
    const double v = MetricValue(metric_names, p.metrics, m);
    if (m == "resets") j[m] = static_cast<long>(v);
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

std::string FrontCsv(const ControllerTuning& c, const std::vector<std::string>& metric_names) {
  std::ostringstream out;
  out << "rank";
  for (const std::string& g : ClosedLoopProblem::GainNames()) out << "," << g;
  for (const std::string& m : PointMetrics()) out << "," << m;
  out << ",on_bound,bounds,knee,subproblem\n";
  for (std::size_t k = 0; k < c.front.size(); ++k) {
    const TunedPoint& p = c.front[k];
    out << k + 1;
    for (double g : p.gains) out << "," << FormatDouble(g);
    for (const std::string& m : PointMetrics()) out << "," << FormatDouble(MetricValue(metric_names, p.metrics, m));
    out << "," << (p.on_bound.empty() ? 0 : 1) << "," << internal::CsvField(JoinStrings(p.on_bound, " "));
    out << "," << (c.knee && c.knee->archive_index == p.archive_index ? 1 : 0);
    out << "," << internal::CsvField(c.search.archive[p.archive_index].subproblem) << "\n";
  }
  return out.str();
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

std::string Gnu(const std::string& s) {
  std::string q;
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q;
}

Figure ParetoFigure(const TuningStudyResult& r, const std::string& stem) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  Figure f;
  f.stem = stem;
  f.width = 1300;
  f.height = 560;
  std::ostringstream plots_front, plots_all;
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerTuning& c = r.controllers[i];
    const std::string colour = kColours[i % 6];
    std::ostringstream front, bound, knee, conf;
    for (const TunedPoint& p : c.front) {
      front << FormatDouble(p.objectives[0]) << " " << FormatDouble(p.objectives[1]) << "\n";
      if (!p.on_bound.empty()) bound << FormatDouble(p.objectives[0]) << " " << FormatDouble(p.objectives[1]) << "\n";
    }
    if (c.knee) knee << FormatDouble(c.knee->objectives[0]) << " " << FormatDouble(c.knee->objectives[1]) << "\n";
    const double c1 = MetricValue(r.metric_names, {c.configured_run.metrics.IAE, c.configured_run.metrics.ISE,
                                                   c.configured_run.metrics.TVu, c.configured_run.metrics.TVu_D,
                                                   c.configured_run.metrics.max_error,
                                                   static_cast<double>(c.configured_run.metrics.resets)},
                                  obj[0]);
    const double c2 = MetricValue(r.metric_names, {c.configured_run.metrics.IAE, c.configured_run.metrics.ISE,
                                                   c.configured_run.metrics.TVu, c.configured_run.metrics.TVu_D,
                                                   c.configured_run.metrics.max_error,
                                                   static_cast<double>(c.configured_run.metrics.resets)},
                                  obj[1]);
    const bool conf_plottable = std::isfinite(c1) && std::isfinite(c2) && c1 > 0 && c2 > 0;
    if (conf_plottable) conf << FormatDouble(c1) << " " << FormatDouble(c2) << "\n";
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
    else if (!c.configured_feasible) conf_title << " (infeasible, max error " << std::setprecision(3)
                                                << c.configured_run.metrics.max_error << " m)";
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
  std::ostringstream body;
  body << "set multiplot layout 1,2 title '" << Gnu(r.study.study.scenario.name) << ": Pareto fronts of "
       << Gnu(obj[0]) << " and " << Gnu(obj[1]) << " (feasible evaluations)' noenhanced\n"
       << "set logscale xy\nset grid\nset key bottom left font ',9'\n"
       << "set xlabel '" << Gnu(obj[0]) << "' noenhanced\nset ylabel '" << Gnu(obj[1]) << "' noenhanced\n"
       << "set title 'fronts (open circles: a gain on its search bound)'\n"
       << "plot " << plots_front.str() << "\n"
       << "set title 'with the configured gains (squares)'\nset key top left\n"
       << "plot " << plots_all.str() << "\n"
       << "unset multiplot\n";
  f.body = body.str();
  return f;
}

std::string GainsText(const TunedPoint& p) { return ClosedLoopProblem::GainsText(p.controller); }

std::string Fixed(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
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
    if (c.min) md << " >= " << Fixed(*c.min);
    if (c.max) md << " <= " << Fixed(*c.max);
    md << ";";
  }
  md << " a run that stops early (diverged) is infeasible.\n\n";
  md << "Method: " << ToString(recipe.method) << " (" << recipe.points << " sweep points, " << recipe.starts
     << " starts), NLopt " << internal::NloptVersion() << " GN_DIRECT_L + LN_COBYLA; budget "
     << r.evaluations_budget << " evaluations and " << Fixed(r.seconds_budget) << " s per controller; seed "
     << recipe.seed << "; " << r.threads << " threads. Status: " << ToString(r.status) << ".\n\n";

  md << "## Summary\n\n";
  md << "| controller | evaluations | diverged | infeasible | front points | on a bound | hypervolume (own) | "
        "hypervolume (common) | status |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const ControllerTuning& c : r.controllers) {
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    md << "| " << c.configured.name << " | " << c.search.archive.size() << " | " << c.search.not_completed << " | "
       << c.search.infeasible << " | " << c.front.size() << " | " << bound << " | " << Fixed(c.hypervolume.hypervolume, 6)
       << " | " << Fixed(c.common_hypervolume, 6) << " | " << ToString(c.search.status) << " |\n";
  }
  md << "\nHypervolume: area dominated in normalised units f~ = (f - ideal) / (nadir - ideal), reference point "
        "(1.1, 1.1). *Own*: ideal and nadir of the controller's own front; *common*: of the union of all fronts "
        "(ideal (" << FormatDouble(r.common.normalisation.ideal[0]) << ", "
     << FormatDouble(r.common.normalisation.ideal[1]) << "), nadir (" << FormatDouble(r.common.normalisation.nadir[0])
     << ", " << FormatDouble(r.common.normalisation.nadir[1]) << "), reference point (" << FormatDouble(r.common.reference[0])
     << ", " << FormatDouble(r.common.reference[1]) << ") in " << o1 << ", " << o2 << ").\n\n";

  md << "A gain *on a bound* lies within 0.1 % of its scaled search range of a bound (`on_bound` in "
        "summary.json and the front CSVs): there the bound, not the plant, limits the front point.\n\n";
  md << "## The configured gains\n\n| controller | gains | status | " << o1 << " | " << o2
     << " | max_error | feasible |\n|---|---|---|---|---|---|---|\n";
  for (const ControllerTuning& c : r.controllers) {
    const Metrics& m = c.configured_run.metrics;
    const std::vector<double> vals = {m.IAE, m.ISE, m.TVu, m.TVu_D, m.max_error, static_cast<double>(m.resets)};
    md << "| " << c.configured.name << " | " << ClosedLoopProblem::GainsText(c.configured) << " | "
       << ToString(c.configured_run.status) << " | " << Fixed(MetricValue(PointMetrics(), vals, o1)) << " | "
       << Fixed(MetricValue(PointMetrics(), vals, o2)) << " | " << Fixed(m.max_error) << " | "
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
        md << " " << (i == j ? std::string("-") : Fixed(100.0 * r.dominated_share[i][j], 3) + " %") << " |";
      md << "\n";
    }
    md << "\nShare of each front's points dominated by some point of the other front; hypervolumes on the common "
          "reference point in the summary above.\n\n";
    for (std::size_t i = 0; i < r.controllers.size(); ++i) {
      for (std::size_t j = 0; j < r.controllers.size(); ++j) {
        if (i == j) continue;
        const double a = r.controllers[i].common_hypervolume, b = r.controllers[j].common_hypervolume;
        if (b > 0) md << "- " << r.controllers[i].configured.name << " / " << r.controllers[j].configured.name
                      << " hypervolume on the common reference: " << Fixed(a / b, 5) << "\n";
      }
    }
    md << "\n";
  }

  md << "## Knee points\n\nThe knee is the front point farthest below the chord between the front's ends (in the "
        "front's normalised units). As a study for `cleggtune simulate " << r.out_dir << "/knee.yaml`:\n\n```yaml\ncontrollers:\n";
  for (const ControllerTuning& c : r.controllers) {
    if (!c.knee) continue;
    const ControllerConfig& k = c.knee->controller;
    md << "  - {name: " << yaml::QuoteString(c.configured.name + " knee") << ", type: " << k.type;
    for (const std::string& g : ClosedLoopProblem::GainsOf(k)) md << ", " << g << ": " << yaml::FormatNumber(k.Get(g));
    md << "}\n";
  }
  md << "```\n\n";

  for (const ControllerTuning& c : r.controllers) {
    md << "## Front of " << c.configured.name << "\n\n";
    md << c.front.size() << " points (all in front_" << SafeFileName(c.configured.name)
       << ".csv); " << c.search.message << (c.search.message.empty() ? "" : "; ") << c.search.queries
       << " queries, " << c.search.simulations << " simulated in this session, " << c.search.replayed
       << " replayed. ";
    md << "Anchors: min " << o1 << " at " << (c.anchors[0] ? GainsText(*c.anchors[0]) : "-") << "; min " << o2 << " at "
       << (c.anchors[1] ? GainsText(*c.anchors[1]) : "-") << ".\n\n";
    // At most ~25 rows, evenly along the front, with the ends and the knee.
    std::set<std::size_t> rows;
    const std::size_t n = c.front.size();
    const std::size_t shown = std::min<std::size_t>(n, 25);
    for (std::size_t k = 0; k < shown; ++k) rows.insert(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (c.knee && c.front[k].archive_index == c.knee->archive_index) rows.insert(k);
    }
    const std::vector<std::string> gain_columns = ClosedLoopProblem::GainsOf(c.configured);
    md << "| # |";
    for (const std::string& g : gain_columns) md << " " << g << " |";
    md << " " << o1 << " | " << o2 << " | max_error | on a bound |\n|---|";
    for (std::size_t g = 0; g < gain_columns.size(); ++g) md << "---|";
    md << "---|---|---|---|\n";
    for (std::size_t k : rows) {
      const TunedPoint& p = c.front[k];
      const bool is_knee = c.knee && p.archive_index == c.knee->archive_index;
      md << "| " << k + 1 << (is_knee ? " (knee)" : "") << " | ";
      for (const std::string& g : gain_columns) md << Fixed(ClosedLoopProblem::GainOf(p.controller, g)) << " | ";
      md << Fixed(p.objectives[0]) << " | "
         << Fixed(p.objectives[1]) << " | " << Fixed(MetricValue(r.metric_names, p.metrics, "max_error")) << " | "
         << JoinStrings(p.on_bound, ", ") << " |\n";
    }
    md << "\n";
  }
  md << "Figure: " << r.figure << ".\n";
  return md.str();
}

}  // namespace

std::vector<double> CommonHypervolumes(const std::vector<std::vector<ObjectivePoint>>& fronts,
                                       HypervolumeReport* common) {
  std::vector<ObjectivePoint> all;
  for (const auto& f : fronts) all.insert(all.end(), f.begin(), f.end());
  const Normalisation n = NormalisationOf(all);
  std::vector<double> hv;
  for (const auto& f : fronts) hv.push_back(NormalisedHypervolume(f, n).hypervolume);
  if (common) *common = NormalisedHypervolume(all, n);
  return hv;
}

std::vector<ObjectivePoint> ReadFrontCsv(const std::string& path, const std::string& objective1,
                                         const std::string& objective2) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("'" + path + "' has no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c1 = col(objective1), c2 = col(objective2);
  std::vector<ObjectivePoint> points;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    if (cells.size() <= std::max(c1, c2)) continue;
    points.push_back({std::stod(cells[c1]), std::stod(cells[c2])});
  }
  return points;
}

TuningStudyResult RunTuningStudy(const TuningStudy& t, const TuneOptions& opt) {
  const double t0 = NowMs();
  TuningStudyResult res;
  res.study = t;
  res.out_dir = opt.out_dir.empty() ? "results/" + t.study.scenario.name : opt.out_dir;
  const ClosedLoop loop(t.study.scenario);

  // One problem per tuned controller.
  std::vector<std::unique_ptr<ClosedLoopProblem>> problems;
  for (const std::string& name : t.tune) {
    const auto it = std::find_if(t.study.controllers.begin(), t.study.controllers.end(),
                                 [&](const ControllerConfig& c) { return c.name == name; });
    if (it == t.study.controllers.end()) throw std::invalid_argument("no controller named '" + name + "' in the study");
    problems.push_back(std::make_unique<ClosedLoopProblem>(loop, *it, t.recipe.SearchSpaceFor(*it)));
  }
  if (problems.empty()) throw std::invalid_argument("the study tunes no controller");
  res.metric_names = problems.front()->MetricNames();
  const std::vector<std::string> parameter_names = problems.front()->ParameterNames();

  FrontSearchOptions base = t.recipe.SearchOptions();
  if (opt.threads >= 0) base.threads = opt.threads;
  if (opt.max_evaluations > 0) base.max_evaluations = opt.max_evaluations;
  if (opt.max_seconds > 0) base.max_seconds = opt.max_seconds;
  base.stop = opt.stop;
  res.evaluations_budget = base.max_evaluations;
  res.seconds_budget = base.max_seconds;
  for (const auto& p : problems) {
    std::string error;
    if (!base.IsValid(*p, &error)) throw ConfigError(t.recipe.path.empty() ? t.path : t.recipe.path, 0, "", error);
  }

  // ---- the results directory, and what an earlier session left there ----
  // One writer per directory: a second `tune` on the same --out fails here.
  OutputDirectory out = OutputDirectory::Open(res.out_dir, "tune");
  {
    std::vector<std::string> names = {"evaluations.csv", "study.yaml", "recipe.yaml", "knee.yaml",
                                      "report.md",       "summary.json", "pareto.svg", "pareto.png"};
    for (const std::string& name : t.tune) names.push_back("front_" + SafeFileName(name) + ".csv");
    out.CheckTargets(names);
  }
  const std::string csv_path = res.out_dir + "/evaluations.csv";
  const std::string study_path = res.out_dir + "/study.yaml";
  const std::string study_yaml = ToYaml(t.study);
  const long existing_rows = fs::exists(csv_path) ? internal::CountDataRows(csv_path) : 0;
  if (!opt.resume && existing_rows > 0) {
    // Starting afresh would discard them: only on request.
    if (!opt.overwrite)
      throw ConfigError(csv_path, 0, "",
                        "holds " + std::to_string(existing_rows) +
                            " evaluations of an earlier run; continue it with --resume, or discard them "
                            "with --overwrite");
    if (opt.on_note)
      opt.on_note("discarding " + std::to_string(existing_rows) + " evaluations and the results of the earlier run in " +
                  res.out_dir + "/ (--overwrite)");
  }
  if (!opt.resume && opt.overwrite) {
    out.DiscardPrevious();
    std::error_code ec;
    fs::remove(csv_path, ec);  // an evaluations.csv of a session killed before its first commit
  }
  if (opt.resume && fs::exists(csv_path) && !fs::exists(study_path))
    throw ConfigError(csv_path, 0, "",
                      "--resume: there is no study.yaml beside it, so nothing says which scenario and controllers "
                      "these evaluations belong to; run without --resume (with --overwrite) to start over");
  std::map<std::string, std::unique_ptr<EvaluationCache>> caches;
  for (const std::string& name : t.tune) caches[name] = std::make_unique<EvaluationCache>();
  std::vector<internal::EvaluationRow> previous;
  if (opt.resume && fs::exists(csv_path)) {
    // Evaluations stay valid while the scenario and the controllers' fixed
    // settings stay the same; the recipe (bounds, budget, seed) may change.
    if (fs::exists(study_path) && !SameStudy(study_path, study_yaml))
      throw ConfigError(study_path, 0, "",
                        "the study's scenario or controllers differ from those of the evaluations in " + csv_path +
                            "; --resume needs the same ones (run without --resume to start over)");
    const std::string text = ReadText(csv_path);
    if (text.empty()) {
      WriteFileAtomic(csv_path, internal::EvaluationsHeader(parameter_names, res.metric_names));
    } else {
      previous = internal::ReadEvaluationsCsv(csv_path, parameter_names, res.metric_names);
      // Trust nothing that cannot be checked: a row whose sample count is
      // not this study's N, or whose metrics are not finite and >= 0, is
      // evaluated again (and never reaches a front).
      const long n = t.study.scenario.simulation.NumSamples();
      std::vector<internal::EvaluationRow> kept;
      for (internal::EvaluationRow& row : previous) {
        if (internal::PlausibleRow(row, res.metric_names, n)) kept.push_back(std::move(row));
        else ++res.resume_rejected;
      }
      previous = std::move(kept);
      // A session killed mid-write leaves a torn last line: end it, so that
      // the rows appended now start on a line of their own.
      if (text.back() != '\n') internal::AppendLog(csv_path).Append("\n");
    }
    std::map<std::string, std::set<EvaluationCache::Key>> distinct;
    for (const internal::EvaluationRow& row : previous) {
      const auto it = caches.find(row.controller);
      const EvaluationCache::Key key = EvaluationCache::MakeKey(row.parameters);
      if (it != caches.end()) it->second->Preload(key, row.evaluation);
      distinct[row.controller].insert(key);
    }
    for (const auto& [name, keys] : distinct) res.preloaded += static_cast<long>(keys.size());
  } else {
    WriteFileAtomic(csv_path, internal::EvaluationsHeader(parameter_names, res.metric_names));
  }
  WriteFileAtomic(study_path, study_yaml);
  WriteFileAtomic(res.out_dir + "/recipe.yaml", ToYaml(t.recipe));

  // ---- the searches, one controller after the other (each in parallel) ----
  {
    internal::AppendLog log(csv_path);
    long new_left = opt.stop_after;
    for (std::size_t i = 0; i < problems.size(); ++i) {
      const ClosedLoopProblem& problem = *problems[i];
      const std::string name = problem.base().name;
      const double c0 = NowMs();
      FrontSearchOptions so = base;
      so.initial_points = {problem.ScaledOf(problem.base())};
      so.max_new_evaluations = new_left;
      FrontSearchCallbacks callbacks;
      callbacks.on_new_evaluation = [&](const ArchiveEntry& e) { log.Append(internal::EvaluationRowCsv(name, e)); };
      if (opt.on_progress)
        callbacks.on_progress = [&](const SearchProgress& p) { opt.on_progress(name, p); };
      ControllerTuning c;
      c.configured = problem.base();
      c.space = problem.space();
      c.search = SearchFront(problem, so, caches[name].get(), callbacks);
      if (new_left >= 0) new_left = std::max(0L, new_left - c.search.simulations);
      res.threads = c.search.threads;
      for (std::size_t k : c.search.front) c.front.push_back(MakePoint(problem, c.search, k));
      if (c.search.knee) c.knee = MakePoint(problem, c.search, *c.search.knee);
      for (int a = 0; a < 2; ++a) {
        if (c.search.anchors[a]) c.anchors[a] = MakePoint(problem, c.search, *c.search.anchors[a]);
      }
      c.hypervolume = NormalisedHypervolume(FrontPoints(c.search), NormalisationOf(FrontPoints(c.search)));
      // The configured gains exactly as given (they may lie outside the box).
      c.configured_run = loop.Run(c.configured);
      {
        const Metrics& m = c.configured_run.metrics;
        Evaluation e;
        e.completed = c.configured_run.status == RunStatus::kOk;
        e.metrics = {m.IAE, m.ISE, m.TVu, m.TVu_D, m.max_error, static_cast<double>(m.resets),
                     static_cast<double>(c.configured_run.samples), c.configured_run.stop_time};
        bool feasible = e.completed;
        for (const MetricConstraint& mc : base.constraints) {
          const double v = MetricValue(res.metric_names, e.metrics, mc.metric);
          if (mc.max && !(v <= *mc.max)) feasible = false;
          if (mc.min && !(v >= *mc.min)) feasible = false;
        }
        c.configured_feasible = feasible;
      }
      c.wall_ms = NowMs() - c0;
      if (c.search.status == SearchStatus::kInterrupted) res.status = SearchStatus::kInterrupted;
      else if (c.search.status == SearchStatus::kTimeLimit && res.status == SearchStatus::kCompleted)
        res.status = SearchStatus::kTimeLimit;
      res.controllers.push_back(std::move(c));
    }
    log.Close();
  }

  // ---- the final set, written together (the live evaluations.csv is
  // replaced by its canonical form in the same commit) ----
  OutputDirectory::Transaction final_set = out.Begin();
  final_set.Keep("study.yaml");
  final_set.Keep("recipe.yaml");

  // ---- evaluations.csv in canonical order: each archive in turn, then any
  // earlier evaluation this session did not ask for (nothing is dropped) ----
  {
    std::string csv = internal::EvaluationsHeader(parameter_names, res.metric_names);
    std::map<std::string, std::set<EvaluationCache::Key>> written;
    for (const ControllerTuning& c : res.controllers) {
      auto& keys = written[c.configured.name];
      for (const ArchiveEntry& e : c.search.archive) {
        if (keys.insert(EvaluationCache::MakeKey(e.parameters)).second)
          csv += internal::EvaluationRowCsv(c.configured.name, e);
      }
    }
    for (const internal::EvaluationRow& row : previous) {
      if (written[row.controller].insert(EvaluationCache::MakeKey(row.parameters)).second)
        csv += internal::EvaluationRowCsv(row);
    }
    final_set.Write("evaluations.csv", csv);
  }

  // ---- comparison on the common reference point ----
  std::vector<std::vector<ObjectivePoint>> fronts;
  for (const ControllerTuning& c : res.controllers) fronts.push_back(FrontPoints(c.search));
  const std::vector<double> common = CommonHypervolumes(fronts, &res.common);
  res.dominated_share.assign(fronts.size(), std::vector<double>(fronts.size(), 0.0));
  for (std::size_t i = 0; i < fronts.size(); ++i) {
    res.controllers[i].common_hypervolume = common[i];
    for (std::size_t j = 0; j < fronts.size(); ++j)
      if (i != j) res.dominated_share[i][j] = DominatedShare(fronts[i], fronts[j]);
  }

  // ---- files ----
  for (const ControllerTuning& c : res.controllers)
    final_set.Write("front_" + SafeFileName(c.configured.name) + ".csv", FrontCsv(c, res.metric_names));
  final_set.Write("knee.yaml", KneeStudyYaml(res));
  if (!opt.draw_figure) {
    res.figure = "not drawn (disabled)";
  } else if (!GnuplotAvailable()) {
    res.figure = "not drawn: gnuplot not found on PATH";
  } else {
    try {
      DrawFigure(ParetoFigure(res, final_set.StagedPath("pareto")));
      res.figure = "pareto.svg, pareto.png";
    } catch (const std::exception& e) {
      res.figure = std::string("not drawn: ") + e.what();
    }
  }
  res.wall_ms = NowMs() - t0;
  final_set.Write("report.md", ReportMarkdown(res));
  final_set.Write("summary.json", TuningJson(res) + "\n");
  final_set.Commit();
  return res;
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
    for (const TunedPoint& p : c.front) front.push_back(PointJson(p, r.metric_names));
    jc["front"] = front;
    jc["knee"] = c.knee ? PointJson(*c.knee, r.metric_names) : json::object();
    jc["anchors"] = json::object();
    for (int a = 0; a < 2; ++a)
      jc["anchors"][recipe.objectives[static_cast<std::size_t>(a)]] =
          c.anchors[a] ? PointJson(*c.anchors[a], r.metric_names) : json::object();
    jc["evaluations"] = c.search.archive.size();
    jc["diverged"] = c.search.not_completed;
    jc["infeasible"] = c.search.infeasible;
    jc["queries"] = c.search.queries;
    jc["simulated"] = c.search.simulations;
    jc["replayed"] = c.search.replayed;
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    jc["front_points_on_bound"] = bound;
    jc["searched_gains"] = json::array();
    for (const GainRange& g : c.space.gains)
      jc["searched_gains"].push_back(
          {{"name", g.name}, {"min", g.min}, {"max", g.max}, {"scale", ToString(g.scale)}, {"zero", g.zero}});
    jc["configured"] = {{"status", ToString(c.configured_run.status)},
                        {"message", c.configured_run.message},
                        {"feasible", c.configured_feasible}};
    for (const std::string& g : ClosedLoopProblem::GainNames())
      jc["configured"][g] = ClosedLoopProblem::GainOf(c.configured, g);
    jc["configured"].update(MetricsJson(c.configured_run.metrics));
    jc["status"] = ToString(c.search.status);
    jc["message"] = c.search.message;
    jc["wall_ms"] = c.wall_ms;
    jc["search_wall_ms"] = c.search.wall_ms;
    jc["rounds"] = c.search.rounds;
    jc["seed"] = recipe.seed;
    jc["threads"] = c.search.threads;
    jc["budget"] = {{"evaluations", r.evaluations_budget}, {"seconds", r.seconds_budget}, {"starts", recipe.starts}};
    jc["method"] = ToString(recipe.method);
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
        << c.front.size() << std::setw(9) << bound << std::setw(10) << std::fixed << std::setprecision(4)
        << c.hypervolume.hypervolume << std::setw(11) << c.common_hypervolume << std::setw(10) << std::setprecision(1)
        << c.wall_ms / 1000.0 << "  " << ToString(c.search.status) << "\n";
    out.unsetf(std::ios::fixed);
    out << std::setprecision(6);
  }
  for (const ControllerTuning& c : r.controllers) {
    if (c.knee) {
      out << c.configured.name << " knee: " << GainsText(*c.knee) << " -> " << o[0] << " " << Fixed(c.knee->objectives[0])
          << ", " << o[1] << " " << Fixed(c.knee->objectives[1]) << "\n";
    }
    out << c.configured.name << " configured gains: " << ToString(c.configured_run.status) << ", " << "max_error "
        << Fixed(c.configured_run.metrics.max_error) << " m" << (c.configured_feasible ? "" : " (infeasible)") << "\n";
  }
  out << "common reference point (" << Fixed(r.common.reference[0]) << ", " << Fixed(r.common.reference[1]) << ") in ("
      << o[0] << ", " << o[1] << ")\n";
  return out.str();
}

}  // namespace cleggtune::tuning
