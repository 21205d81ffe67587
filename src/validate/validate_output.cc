// The validate outputs (validate.h): summary.json, report.md / report.html,
// figures/ and config.yaml, written as one set.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/render/document.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/render/series_explorer.h"
#include "cleggtune/validate/validate.h"

namespace cleggtune {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Sig(double v, int digits = 4) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

const char* kAxes[3] = {"x", "y", "z"};
const char* kInputs[5] = {"u (m/s)", "omega (rad/s)", "dth1 (rad/s)", "dth2 (rad/s)", "dth3 (rad/s)"};

json DiagnosisJson(const Diagnosis& d) {
  json j = {{"ran", d.ran}, {"why_not", d.why_not}, {"moved", d.moved}, {"next_step", d.next_step},
            {"summary", d.summary}, {"checks", json::array()}};
  for (const ParameterCheck& c : d.checks) {
    j["checks"].push_back({{"name", c.name}, {"model", Number(c.model)}, {"model_std", Number(c.model_std)},
                           {"refit", Number(c.refit)}, {"refit_std", Number(c.refit_std)},
                           {"refit_ci95", {Number(c.refit_ci95[0]), Number(c.refit_ci95[1])}},
                           {"z", Number(c.z)}, {"moved", c.moved}, {"tested", c.tested}, {"note", c.note}});
  }
  return j;
}

std::string FigureStem(std::size_t log, const char* what) { return "figures/log" + std::to_string(log) + "_" + what; }

Figure ErrorFigure(const std::string& stem, const LogValidation& l, const std::array<double, 2>& q) {
  Figure f;
  f.stem = stem;
  f.width = 1000;
  f.height = 900;
  std::ostringstream data;
  data << std::setprecision(9);
  const ValidateSeries& s = l.series;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    data << s.t[k];
    for (int a = 0; a < 3; ++a)
      data << ' ' << s.achieved_e[k][a] << ' ' << s.predicted_e[k][a] << ' ' << s.band_lo[k][a] << ' ' << s.band_hi[k][a];
    data << '\n';
  }
  f.data.push_back({"error.dat", data.str()});
  std::ostringstream b;
  b << "set multiplot layout 3,1 title " << GnuplotQuote("Tracking error: achieved vs predicted, band q" + Sig(q[0], 3) +
                                                           "..q" + Sig(q[1], 3)) << " noenhanced\n"
    << "set grid\nset key top right box opaque\nset xlabel 't (s from the task start)'\n";
  for (int a = 0; a < 3; ++a) {
    const int c = 2 + 4 * a;
    b << "set ylabel 'e_" << kAxes[a] << " (m)' noenhanced\n"
      << "plot datadir.'/error.dat' using 1:" << c + 2 << ":" << c + 3
      << " with filledcurves fc rgb '#c6dbef' fs solid 0.8 title 'band', '' using 1:" << c + 1
      << " with lines lw 1.2 lc rgb '#1f77b4' title 'predicted', '' using 1:" << c
      << " with lines lw 1.0 lc rgb '#d62728' title 'achieved'\n";
  }
  b << "unset multiplot\n";
  f.body = b.str();
  return f;
}

Figure CommandFigure(const std::string& stem, const LogValidation& l, const Scenario& sc) {
  Figure f;
  f.stem = stem;
  f.width = 1000;
  f.height = 1100;
  std::ostringstream data;
  data << std::setprecision(9);
  const ValidateSeries& s = l.series;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    data << s.t[k];
    for (int i = 0; i < 5; ++i) data << ' ' << s.achieved_U[k][i] << ' ' << s.predicted_U[k][i];
    data << '\n';
  }
  f.data.push_back({"commands.dat", data.str()});
  std::ostringstream b;
  b << "set multiplot layout 5,1 title 'Commands: recorded vs predicted (dashed: limits)'\n"
    << "set grid\nset key top right box opaque\nset xlabel 't (s from the task start)'\n";
  for (int i = 0; i < 5; ++i) {
    b << "set ylabel " << GnuplotQuote(kInputs[i]) << " noenhanced\n"
      << "plot datadir.'/commands.dat' using 1:" << 3 + 2 * i << " with lines lw 1.2 lc rgb '#1f77b4' title 'predicted', "
      << "'' using 1:" << 2 + 2 * i << " with lines lw 1.0 lc rgb '#d62728' title 'recorded'";
    if (sc.limits) {
      b << ", " << (*sc.limits)[i] << " with lines dt 2 lc rgb '#555555' notitle, " << -(*sc.limits)[i]
        << " with lines dt 2 lc rgb '#555555' notitle";
    }
    b << "\n";
  }
  b << "unset multiplot\n";
  f.body = b.str();
  return f;
}

// The limit of input i the plant enforces: the tighter of the study's
// `limits` and (for a joint) its actuator's joint_velocity; NaN: none.
double InputLimit(const Scenario& sc, int i) {
  double limit = sc.limits ? (*sc.limits)[i] : NAN;
  const auto& jv = sc.actuator_limits.joint_velocity;
  if (i >= 2 && jv) limit = std::isnan(limit) ? (*jv)[i - 2] : std::min(limit, (*jv)[i - 2]);
  return limit;
}

// report.html's figure of recording `i`: the data of both static figures
// (error per axis, command per input) in one explorable figure
// (render/series_explorer.h), its eight panels on one time axis. The
// series are embedded thinned to at most 2002 points each (4004 for the
// band's two edges): of each of 1000 equal intervals of the run, the
// smallest and the largest sample, then only the corners a straight line
// would miss by more than 0.3 px of a 1000 x 400 plot; a run of at most 2002
// samples (20 s at 100 Hz) is embedded whole.
std::string RecordingExplorer(std::size_t i, const LogValidation& l, const ValidateStudy& v, bool figures) {
  const ValidateSeries& s = l.series;
  const Scenario& sc = v.study.scenario;
  static const char* kInputKey[5] = {"u", "omega", "dth1", "dth2", "dth3"};
  using Style = SeriesLegendEntry::Style;
  SeriesFigure f;
  f.t = s.t;
  f.t_label = "t (s from the task start)";
  f.legend = {{"achieved", "achieved (the recording)", "#d62728", Style::kLine, false},
              {"predicted", "predicted (nominal)", "#1f77b4", Style::kLine, false},
              {"band", "band q" + Sig(v.band.quantiles[0], 3) + "..q" + Sig(v.band.quantiles[1], 3), "#c6dbef",
               Style::kBand, false}};
  bool limits = false;
  for (int a = 0; a < 3; ++a) {
    SeriesPanel p;
    p.key = std::string("e_") + kAxes[a];
    p.title = p.key + " (m)";
    p.unit = "m";
    SeriesTrace achieved{"achieved", {}, {}}, predicted{"predicted", {}, {}}, band{"band", {}, {}};
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      achieved.y.push_back(s.achieved_e[k][a]);
      predicted.y.push_back(s.predicted_e[k][a]);
      band.y.push_back(s.band_lo[k][a]);
      band.y_hi.push_back(s.band_hi[k][a]);
    }
    p.traces = {std::move(band), std::move(predicted), std::move(achieved)};
    f.panels.push_back(std::move(p));
  }
  for (int in = 0; in < 5; ++in) {
    SeriesPanel p;
    p.key = kInputKey[in];
    p.title = kInputs[in];
    p.unit = in == 0 ? "m/s" : "rad/s";
    p.limit = InputLimit(sc, in);
    limits = limits || std::isfinite(p.limit);
    SeriesTrace achieved{"achieved", {}, {}}, predicted{"predicted", {}, {}};
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      achieved.y.push_back(s.achieved_U[k][in]);
      predicted.y.push_back(s.predicted_U[k][in]);
    }
    p.traces = {std::move(predicted), std::move(achieved)};
    f.panels.push_back(std::move(p));
  }
  if (limits) f.legend.push_back({"limits", "limits (dashed)", "#555555", Style::kLimits, false});
  SeriesExplorerOptions o;
  o.id = "recording" + std::to_string(i);
  o.title = "Recording " + std::to_string(i) + ": the error per axis, each command in its unit" +
            std::string(limits ? " against its limit" : "") + ", achieved against predicted";
  o.help = "The band is drawn on the error only (the quantiles of the band's samples at each instant).";
  if (figures) {
    const std::string e = FigureStem(i, "error") + ".png", c = FigureStem(i, "commands") + ".png";
    o.fallback_html = "<p>The interactive figure needs JavaScript; the static figures are <a href=\"" + e + "\">" + e +
                      "</a> and <a href=\"" + c + "\">" + c + "</a> beside this page.</p>";
  }
  return SeriesExplorerHtml(f, o);
}

// `html`: report.html's document (each recording's figures as one
// explorable figure), else report.md's (the static figures).
Document ReportDocument(const ValidateResult& r, const std::string& figure_note, bool figures, bool html = false) {
  const ValidateStudy& v = r.study;
  Document d;
  d.Heading(1, "Validation: " + v.study.scenario.name);
  d.Paragraph(std::string("**Verdict: ") + (r.inside ? "inside the band" : "outside the band") + "** (controller `" +
              v.controller.name + "`, model " + (v.model_file.empty() ? "the study's plant block" : "`" + v.model_file + "`") +
              ").");
  d.Paragraph("The band: the " + Sig(v.band.quantiles[0], 3) + " and " + Sig(v.band.quantiles[1], 3) +
              " quantiles of each metric over the prediction's samples (and always the nominal prediction), widened by a "
              "relative " + Sig(v.band.tolerance, 3) + "; samples from " + r.band_source +
              ". A metric is *inside* its band, *better* (below: lower is better for every metric) or *worse* (above).");
  for (std::size_t i = 0; i < r.logs.size(); ++i) {
    const LogValidation& l = r.logs[i];
    d.Heading(2, "Recording " + std::to_string(i) + ": `" + l.source + "`");
    d.Paragraph("Task start " + Sig(l.start, 6) + " s after the first command; " + std::to_string(l.samples) +
                " controller samples of " + Sig(l.sample_time, 4) + " s; the error against " +
                (l.recorded_reference ? "the recorded reference" : "the study's reference from the start") + "; " +
                std::to_string(l.band_members) + " band samples. Verdict: **" + (l.inside ? "inside" : "outside") + "**.");
    std::vector<std::vector<std::string>> rows{{"metric", "achieved", "predicted", "band lo", "band hi", "verdict"}};
    for (const MetricVerdict& m : l.metrics) {
      rows.push_back({MetricLabel(m.name) + (m.replayed ? " (replayed)" : ""), m.recorded ? Sig(m.achieved, 6) : "not recorded", Sig(m.predicted, 6),
                      Sig(m.band[0], 6), Sig(m.band[1], 6), m.recorded ? VerdictName(m.verdict) : "-"});
    }
    d.Table(rows);
    if (!l.notes.empty()) d.List(l.notes);
    // (With `plots: false` RunValidate keeps no band series: no figure at all.)
    if (html && v.plots && !l.series.t.empty()) {
      d.Figure({"recording" + std::to_string(i) + "-figure",
                "Per axis the achieved and predicted error with the band shaded; each command against its prediction" +
                    std::string(" and the limits. Wheel or +/-: zoom the time axis of every panel; drag: pan; click a "
                                "legend entry: hide or show a series; hover or click: read the values at that time.") +
                    (figures ? " The static figures: `" + FigureStem(i, "error") + ".png`, `" + FigureStem(i, "commands") +
                                   ".png` (and .svg)." : std::string()),
                "", "", RecordingExplorer(i, l, v, figures)});
    } else if (figures) {
      d.Figure({"error" + std::to_string(i), "Per axis: the achieved and predicted error over time, the band shaded.",
                FigureStem(i, "error") + ".png", FigureStem(i, "error") + ".svg", ""});
      d.Figure({"commands" + std::to_string(i), "The recorded commands against their prediction and the limits.",
                FigureStem(i, "commands") + ".png", FigureStem(i, "commands") + ".svg", ""});
    }
  }
  if (!figure_note.empty()) d.Paragraph(figure_note);
  d.Heading(2, "Diagnosis");
  const Diagnosis& g = r.diagnosis;
  if (!g.ran) {
    d.Paragraph("Not made: " + g.why_not + ".");
  } else {
    d.Paragraph(g.summary);
    std::vector<std::vector<std::string>> rows{{"parameter", "model", "model std", "refit", "refit std", "z", "moved"}};
    for (const ParameterCheck& c : g.checks) {
      rows.push_back({c.name, Sig(c.model, 6), Sig(c.model_std, 3), Sig(c.refit, 6), Sig(c.refit_std, 3), Sig(c.z, 3),
                      !c.tested ? "not tested" + (c.note.empty() ? "" : ": " + c.note) : c.moved ? "yes" : "no"});
    }
    d.Table(rows);
    d.Paragraph("Next step: **" + g.next_step + "** (docs/diagnosis.md).");
  }
  return d;
}

}  // namespace

std::string ValidateSummaryJson(const ValidateResult& r, int indent) {
  const ValidateStudy& v = r.study;
  json j;
  j["study"] = v.study.scenario.name;
  j["verdict"] = r.inside ? "inside" : "outside";
  j["controller"] = v.controller.name;
  j["model"] = {{"file", v.model_file}, {"B", v.model.B}, {"input_delay", v.model.input_delay},
                {"input_delay_std", v.model.input_delay_std}, {"has_covariance", v.model.has_covariance}};
  j["band"] = {{"samples", v.band.samples}, {"seed", v.band.seed}, {"noise_seeds", v.band.noise_seeds},
               {"scale", v.band.scale}, {"quantiles", v.band.quantiles}, {"tolerance", v.band.tolerance},
               {"source", r.band_source}, {"input_delay_drawn", r.delay_drawn}};
  j["logs"] = json::array();
  for (const LogValidation& l : r.logs) {
    json lj = {{"source", l.source}, {"start", l.start}, {"samples", l.samples}, {"sample_time", l.sample_time},
               {"reference", l.recorded_reference ? "recorded" : "study"},
               {"initial_state", std::vector<double>(l.initial_state.data(), l.initial_state.data() + kStateSize)},
               {"verdict", l.inside ? "inside" : "outside"}, {"band_members", l.band_members},
               {"band_stopped", l.band_stopped}, {"predicted_status", ToString(l.predicted.status)},
               {"replay_max_difference", Number(l.replay_max_difference)},
               {"notes", l.notes}, {"metrics", json::array()}};
    for (const MetricVerdict& m : l.metrics) {
      lj["metrics"].push_back({{"name", m.name}, {"unit", MetricUnit(m.name)}, {"recorded", m.recorded}, {"replayed", m.replayed},
                               {"achieved", m.recorded ? Number(m.achieved) : json(nullptr)},
                               {"predicted", Number(m.predicted)}, {"band", {Number(m.band[0]), Number(m.band[1])}},
                               {"verdict", m.recorded ? json(VerdictName(m.verdict)) : json(nullptr)}});
    }
    j["logs"].push_back(lj);
  }
  j["diagnosis"] = DiagnosisJson(r.diagnosis);
  j["wall_ms"] = r.wall_ms;
  return j.dump(indent) + "\n";
}

std::string ValidateReportMarkdown(const ValidateResult& result, const std::string& figure_note) {
  return RenderMarkdown(ReportDocument(result, figure_note, figure_note.empty()));
}

std::vector<std::string> ValidateOutputFiles(const ValidateResult* result) {
  std::vector<std::string> files{"report.md", "report.html", "summary.json", "config.yaml"};
  if (result && result->study.plots) {
    for (std::size_t i = 0; i < result->logs.size(); ++i) {
      for (const char* what : {"error", "commands"}) {
        files.push_back(FigureStem(i, what) + ".svg");
        files.push_back(FigureStem(i, what) + ".png");
      }
    }
  }
  return files;
}

std::vector<std::string> WriteValidate(OutputDirectory& out, const ValidateResult& r) {
  std::vector<std::string> notes;
  OutputDirectory::Transaction run = out.Begin();
  std::string figure_note;
  if (!r.study.plots) {
    figure_note = "(figures disabled: `plots: false`)";
  } else if (!GnuplotAvailable()) {
    figure_note = "(figures skipped: gnuplot was not found on PATH)";
    notes.push_back("gnuplot not found: figures/ not written");
  } else {
    try {
      for (std::size_t i = 0; i < r.logs.size(); ++i) {
        DrawFigure(ErrorFigure(run.StagedPath(FigureStem(i, "error")), r.logs[i], r.study.band.quantiles));
        DrawFigure(CommandFigure(run.StagedPath(FigureStem(i, "commands")), r.logs[i], r.study.study.scenario));
      }
    } catch (const Cancelled&) {
      throw;
    } catch (const std::exception& e) {
      figure_note = "(figures failed: gnuplot reported an error)";
      notes.push_back(std::string("figures not written: ") + e.what());
    }
  }
  const Document doc = ReportDocument(r, figure_note, figure_note.empty());
  run.Write("report.md", RenderMarkdown(doc));
  run.Write("report.html", RenderHtml(ReportDocument(r, figure_note, figure_note.empty(), true),
                                      "Validation: " + r.study.study.scenario.name,
                                      std::filesystem::path(run.StagedPath("report.html")).parent_path().string()));
  run.Write("summary.json", ValidateSummaryJson(r));
  run.Write("config.yaml", ValidateStudyYaml(r.study, out.path()));
  ThrowIfCancelled();
  run.Commit();
  return notes;
}

}  // namespace cleggtune
