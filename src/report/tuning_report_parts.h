// Private to report/: the artefacts of a tuning study's results directory,
// one file each, and the wording they share. tuning_report.cc writes the set
// (WriteTuningResults); the public entry points are in
// cleggtune/report/tuning_report.h.
//
//   tuning_front_csv.cc      front_<controller>.csv, front_<controller>_nominal.csv,
//                            evaluations_nominal.csv, ReadFrontCsv
//   tuning_knee_study.cc     knee.yaml
//   tuning_pareto_figure.cc  pareto.svg, pareto.png
//   tuning_robust_report.cc  the statistic in words, robust.svg/png, report.md's
//                            *Robust objectives*
//   tuning_markdown.cc       report.md
//   tuning_html.cc           report.html (front_explorer.h: the explorable fronts)
//   tuning_json.cc           summary.json (TuningJson)
//   tuning_table.cc          the table `cleggtune tune` prints (TuningTable)
//   tuning_report_parts.cc   the helpers below
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/render/document.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/report/front_explorer.h"
#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning::tuning_report {

// ---- shared helpers (tuning_report_parts.cc) ----

// The catalogue's run metrics (the problem also reports samples and
// stop_time, which stay in evaluations.csv).
const std::vector<std::string>& PointMetrics();
// PointMetrics(), then delay_margin when `metric_names` (the study's) has it.
std::vector<std::string> PointColumns(const std::vector<std::string>& metric_names);
// A run's metrics in PointMetrics() order.
std::vector<double> ValuesOf(const Metrics& m);
// values[i] of names[i] == name; NaN when absent.
double MetricValue(const std::vector<std::string>& names, const std::vector<double>& values, const std::string& name);
std::string JoinStrings(const std::vector<std::string>& items, const std::string& sep);
// gnuplot log axes fitted to the positive values v[0] (x) and v[1] (y).
std::string FittedLogAxes(const std::array<std::vector<double>, 2>& v);
// "lambda1 23.8, kD 0.1, delta 2": the gains `controller`'s type has.
std::string GainsText(const std::vector<double>& gains, const std::vector<std::string>& names,
                      const ControllerConfig& controller);
std::string GainsText(const TunedPoint& p, const std::vector<std::string>& names, const ControllerConfig& controller);
// The configured controller's values of the study's gains.
std::vector<double> ConfiguredGains(const ControllerConfig& c, const std::vector<std::string>& names);

// ---- the artefacts ----

// front_<controller>.csv (tuning_front_csv.cc); peak_names: the study's
// peak columns (TuningStudyResult::peak_names).
std::string FrontCsv(const ControllerTuning& c, const std::vector<std::string>& parameter_names,
                     const std::vector<std::string>& metric_names, const std::vector<std::string>& peak_names = {});
// front_<controller>_nominal.csv: the nominal front with its metrics under the samples.
std::string NominalFrontCsv(const ControllerTuning& c, const std::vector<std::string>& parameter_names,
                            const std::vector<std::string>& metric_names);
// evaluations_nominal.csv: the nominal searches' evaluations.
std::string NominalEvaluationsCsv(const TuningStudyResult& r);

// knee.yaml (tuning_knee_study.cc).
std::string KneeStudyYaml(const TuningStudyResult& r);

// pareto.svg/png, drawn at `stem` (tuning_pareto_figure.cc).
Figure ParetoFigure(const TuningStudyResult& r, const std::string& stem);

// The robust part (tuning_robust_report.cc). "max over 16 plant samples",
// "cvar (alpha 0.25: the mean of the worst 4 of 16) over ...".
std::string StatisticText(const TuningStudyResult& r);
// robust.svg/png: the robust front beside the nominal front under the samples.
Figure RobustFigure(const TuningStudyResult& r, const std::string& stem);
// report.md's *Robust objectives* section, appended to `doc` (nothing for
// a nominal study).
void AddRobustSection(const TuningStudyResult& r, Document* doc);

// report.md (tuning_markdown.cc) and report.html (tuning_html.cc).
std::string ReportMarkdown(const TuningStudyResult& r);
std::string TuningHtml(const TuningStudyResult& r);
// report.html's explorable series (tuning_html.cc): per controller its
// front (rank = the row of front_<controller>.csv, as `pick --rank` counts),
// in a robust study its nominal front under the samples, its configured gains.
std::vector<ExplorerSeries> ExplorerSeriesOf(const TuningStudyResult& r);

}  // namespace cleggtune::tuning::tuning_report
