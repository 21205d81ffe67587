#include "cleggtune/report/sensitivity_report.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/render/plot_data.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/report/run_output.h"
#include "report/json_output.h"

namespace cleggtune {
namespace {

using nlohmann::json;

double MetricOf(const RunRecord& r, const std::string& name) {
  double v = std::nan("");
  if (r.status != RunStatus::kOk || !MetricByName(r.metrics, name, &v)) return std::nan("");
  return v;
}

// The unit of a metric, for axis labels: render/plot_data.h's (U mixes m/s
// and rad/s: TVu sums the changes of all five inputs in their own units),
// "count" for the resets.
std::string UnitOf(const std::string& m) {
  const std::string u = MetricUnit(m);
  return u.empty() ? "count" : u;
}

std::string Pct(double h) { return (h > 0 ? "+" : "") + Significant(100 * h, 3) + " %"; }

int StepOf(const SensitivityOptions& o, double h) {
  for (std::size_t i = 0; i < o.steps.size(); ++i)
    if (std::abs(o.steps[i] - h) < 1e-12) return static_cast<int>(i);
  return -1;
}

std::size_t MetricIndex(const SensitivityResult& r, const std::string& m) {
  return static_cast<std::size_t>(std::find(r.metric_names.begin(), r.metric_names.end(), m) - r.metric_names.begin());
}

Figure TornadoFigure(const SensitivityResult& r, const std::string& stem) {
  Figure f;
  f.stem = stem;
  const std::vector<std::string>& metrics = r.options.metrics;
  f.width = 520 * static_cast<int>(metrics.size()) + 80;
  f.height = 120 + 70 * static_cast<int>(r.gains.size());
  const int lo = StepOf(r.options, -0.10) >= 0 ? StepOf(r.options, -0.10) : StepOf(r.options, -0.05);
  const int hi = StepOf(r.options, 0.10) >= 0 ? StepOf(r.options, 0.10) : StepOf(r.options, 0.05);
  const double h_lo = r.options.steps[static_cast<std::size_t>(lo)], h_hi = r.options.steps[static_cast<std::size_t>(hi)];
  std::ostringstream body;
  body << "set multiplot layout 1," << metrics.size() << " title '" << GnuplotEscape(r.study.scenario.name) << ": "
       << GnuplotEscape(r.controller.name) << ", one gain at a time at " << Pct(h_lo) << " (blue) and " << Pct(h_hi)
       << " (red)' noenhanced\n"
       << "set grid x\nset style fill solid 0.6 border -1\nunset key\n";
  std::string ytics;
  for (std::size_t g = 0; g < r.gains.size(); ++g)
    ytics += (g ? ", " : "") + std::string("'") + GnuplotEscape(r.gains[g].gain) + "' " + std::to_string(g);
  body << "set ytics (" << ytics << ") noenhanced\nset yrange [-0.6:" << r.gains.size() - 0.4 << "]\n";
  for (std::size_t mi = 0; mi < metrics.size(); ++mi) {
    const std::string& m = metrics[mi];
    const double f0 = MetricOf(r.centre, m);
    std::ostringstream d;
    for (std::size_t g = 0; g < r.gains.size(); ++g) {
      const GainSensitivity& s = r.gains[g];
      for (int side = 0; side < 2; ++side) {
        const int k = side == 0 ? lo : hi;
        double change = std::nan("");
        if (s.in_domain[static_cast<std::size_t>(k)] && f0 > 0)
          change = 100.0 * (MetricOf(s.runs[static_cast<std::size_t>(k)], m) / f0 - 1.0);
        if (!std::isfinite(change)) continue;
        // x y xlow xhigh ylow yhigh colour
        const double y = static_cast<double>(g) + (side == 0 ? -0.17 : 0.17);
        d << Significant(0.5 * change, 8) << " " << y << " " << Significant(std::min(0.0, change), 8) << " "
          << Significant(std::max(0.0, change), 8) << " " << y - 0.15 << " " << y + 0.15 << " " << side << "\n";
      }
    }
    const std::string name = "tornado_" + std::to_string(mi) + ".dat";
    f.data.push_back({name, d.str().empty() ? "0 0 0 0 0 0 0\n" : d.str()});
    body << "set title '" << GnuplotEscape(m) << " at the gains: " << Significant(f0, 4) << " " << GnuplotEscape(UnitOf(m))
         << "' noenhanced\n"
         << "set xlabel 'change of " << GnuplotEscape(m) << " (%)' noenhanced\n"
         << "plot datadir.'/" << name << "' u 1:2:3:4:5:6:($7 == 0 ? 0x1f77b4 : 0xd62728) w boxxyerror lc rgb variable\n";
  }
  body << "unset multiplot\n";
  f.body = body.str();
  return f;
}

Figure BoxFigure(const SensitivityResult& r, const std::string& stem) {
  Figure f;
  f.stem = stem;
  const std::vector<std::string>& metrics = r.options.metrics;
  f.width = 480 * static_cast<int>(metrics.size()) + 80;
  f.height = 560;
  std::ostringstream body;
  body << "set multiplot layout 1," << metrics.size() << " title '" << GnuplotEscape(r.study.scenario.name) << ": over "
       << r.options.plant_samples.size() << " plant samples (box: quartiles, whiskers: 1.5 IQR)' noenhanced\n"
       << "set style data boxplot\nset style boxplot outliers pointtype 7\nset style fill solid 0.35 border -1\n"
          "set boxwidth 0.5\nunset key\nset grid y\n";
  std::string xtics;
  for (std::size_t b = 0; b < r.sampled.size(); ++b)
    xtics += (b ? ", " : "") + std::string("'") + GnuplotEscape(r.options.box_controllers[b].name) + "' " + std::to_string(b + 1);
  body << "set xtics (" << xtics << ") noenhanced\nset xrange [0.4:" << r.sampled.size() + 0.6 << "]\n";
  for (std::size_t mi = 0; mi < metrics.size(); ++mi) {
    const std::string& m = metrics[mi];
    std::string plots;
    for (std::size_t b = 0; b < r.sampled.size(); ++b) {
      std::ostringstream d;
      for (const RunRecord& rec : r.sampled[b]) {
        const double v = MetricOf(rec, m);
        if (std::isfinite(v)) d << ShortestRoundTrip(v) << "\n";
      }
      const std::string name = "box_" + std::to_string(mi) + "_" + std::to_string(b) + ".dat";
      f.data.push_back({name, d.str().empty() ? "NaN\n" : d.str()});
      plots += (b ? ", " : "") + std::string("datadir.'/") + name + "' u (" + std::to_string(b + 1) + "):1";
    }
    body << "set title '" << GnuplotEscape(m) << "' noenhanced\nset ylabel '" << GnuplotEscape(m) << " (" << GnuplotEscape(UnitOf(m))
         << ")' noenhanced\nplot " << plots << "\n";
  }
  body << "unset multiplot\n";
  f.body = body.str();
  return f;
}

std::string ReportMd(const SensitivityResult& r) {
  std::ostringstream md;
  md << "# Sensitivity of " << r.controller.name << " (" << r.controller.type << ") on `" << r.study.scenario.name
     << "`\n\nOne gain at a time at";
  for (double h : r.options.steps) md << " " << Pct(h);
  md << " of its value, the others fixed. The elasticity E = d ln f / d ln g is taken by central differences at "
        "+-5 % (E10: at +-10 %): a 1 % change of the gain changes the metric by about E %. Where E and E10 "
        "differ, the metric is not a power law of the gain over that range.\n\n";
  md << "At the gains (" << ToString(r.centre.status) << "):";
  for (const std::string& m : r.metric_names) md << " " << m << " " << Significant(MetricOf(r.centre, m), 5) << ";";
  md << "\n\n";
  for (const std::string& m : r.options.metrics) {
    const std::size_t mi = MetricIndex(r, m);
    md << "## " << m << " (" << UnitOf(m) << ")\n\n| gain | value |";
    for (double h : r.options.steps) md << " " << Pct(h) << " |";
    md << " E | E10 |\n|---|---|";
    for (std::size_t k = 0; k < r.options.steps.size(); ++k) md << "---|";
    md << "---|---|\n";
    for (const GainSensitivity& s : r.gains) {
      md << "| " << s.gain << " | " << Significant(s.value, 5) << " |";
      for (std::size_t k = 0; k < r.options.steps.size(); ++k) {
        if (!s.in_domain[k]) md << " - |";
        else if (s.runs[k].status != RunStatus::kOk) md << " " << ToString(s.runs[k].status) << " |";
        else md << " " << Significant(MetricOf(s.runs[k], m), 5) << " |";
      }
      md << " " << Significant(s.elasticity_5[mi], 3, "n/a") << " | " << Significant(s.elasticity_10[mi], 3, "n/a")
         << " |\n";
    }
    md << "\n";
  }
  bool notes = false;
  for (const GainSensitivity& s : r.gains) {
    if (s.note.empty()) continue;
    if (!notes) md << "Notes:\n\n";
    notes = true;
    md << "- " << s.gain << ": " << s.note << "\n";
  }
  if (notes) md << "\n";
  if (!r.sampled.empty()) {
    md << "## Over the plant samples\n\n" << r.options.plant_samples.size()
       << " samples of B (the robust study's plant_samples.csv), each controller in one batched run:\n\n"
       << "| controller | metric | min | median | max | runs ok |\n|---|---|---|---|---|---|\n";
    for (std::size_t b = 0; b < r.sampled.size(); ++b) {
      for (const std::string& m : r.options.metrics) {
        std::vector<double> v;
        for (const RunRecord& rec : r.sampled[b])
          if (std::isfinite(MetricOf(rec, m))) v.push_back(MetricOf(rec, m));
        std::sort(v.begin(), v.end());
        const auto q = [&](double p) {
          if (v.empty()) return std::nan("");
          const double h = p * static_cast<double>(v.size() - 1);
          const std::size_t i = static_cast<std::size_t>(std::floor(h));
          const std::size_t j = std::min(i + 1, v.size() - 1);
          return v[i] + (h - static_cast<double>(i)) * (v[j] - v[i]);
        };
        md << "| " << r.options.box_controllers[b].name << " | " << m << " | " << Significant(q(0), 5) << " | "
           << Significant(q(0.5), 5) << " | " << Significant(q(1), 5) << " | " << v.size() << " / "
           << r.sampled[b].size() << " |\n";
      }
    }
    md << "\n";
  }
  md << "Figures: " << r.figures << ".\n";
  return md.str();
}

std::string Csv(const SensitivityResult& r) {
  std::ostringstream out;
  out << "gain,step,value,status";
  for (const std::string& m : r.metric_names) out << "," << m;
  out << "\n";
  const auto row = [&](const std::string& gain, const std::string& step, double value, const RunRecord& rec) {
    out << gain << "," << step << "," << ShortestRoundTrip(value) << "," << ToString(rec.status);
    for (const std::string& m : r.metric_names) out << "," << ShortestRoundTrip(MetricOf(rec, m));
    out << "\n";
  };
  row("", "0", 0.0, r.centre);
  for (const GainSensitivity& s : r.gains)
    for (std::size_t k = 0; k < r.options.steps.size(); ++k)
      if (s.in_domain[k]) row(s.gain, ShortestRoundTrip(r.options.steps[k]), s.values[k], s.runs[k]);
  return out.str();
}

std::string Json(const SensitivityResult& r) {
  json j;
  j["study"] = r.study.scenario.name;
  j["controller"] = r.controller.name;
  j["type"] = r.controller.type;
  j["steps"] = r.options.steps;
  j["centre"] = {{"status", ToString(r.centre.status)}};
  j["centre"].update(MetricsJson(r.centre.metrics));
  j["gains"] = json::array();
  for (const GainSensitivity& s : r.gains) {
    json g = {{"gain", s.gain}, {"value", s.value}, {"note", s.note}};
    g["runs"] = json::array();
    for (std::size_t k = 0; k < r.options.steps.size(); ++k) {
      json run = {{"step", r.options.steps[k]}, {"value", s.values[k]}, {"in_domain", static_cast<bool>(s.in_domain[k])}};
      if (s.in_domain[k]) {
        run["status"] = ToString(s.runs[k].status);
        run.update(MetricsJson(s.runs[k].metrics));
      }
      g["runs"].push_back(run);
    }
    g["elasticity"] = json::object();
    g["elasticity_10"] = json::object();
    for (std::size_t m = 0; m < r.metric_names.size(); ++m) {
      g["elasticity"][r.metric_names[m]] = std::isfinite(s.elasticity_5[m]) ? json(s.elasticity_5[m]) : json(nullptr);
      g["elasticity_10"][r.metric_names[m]] =
          std::isfinite(s.elasticity_10[m]) ? json(s.elasticity_10[m]) : json(nullptr);
    }
    j["gains"].push_back(g);
  }
  if (!r.sampled.empty()) {
    j["plant_samples"] = r.options.plant_samples.size();
    j["sampled"] = json::array();
    for (std::size_t b = 0; b < r.sampled.size(); ++b) {
      json c = {{"controller", r.options.box_controllers[b].name}, {"runs", json::array()}};
      for (const RunRecord& rec : r.sampled[b]) {
        json run = {{"status", ToString(rec.status)}};
        run.update(MetricsJson(rec.metrics));
        c["runs"].push_back(run);
      }
      j["sampled"].push_back(c);
    }
  }
  j["figures"] = r.figures;
  j["wall_ms"] = r.wall_ms;
  return j.dump(2) + "\n";
}

}  // namespace

std::vector<std::string> SensitivityResultFiles() {
  return {"report.md", "sensitivity.csv", "sensitivity.json", "study.yaml",
          "tornado.svg", "tornado.png", "boxplot.svg", "boxplot.png"};
}

void WriteSensitivity(SensitivityResult& r, OutputDirectory::Transaction& files, bool draw_figures) {
  if (!draw_figures) {
    r.figures = "not drawn (disabled)";
  } else if (!GnuplotAvailable()) {
    r.figures = "not drawn: gnuplot not found on PATH";
  } else {
    try {
      DrawFigure(TornadoFigure(r, files.StagedPath("tornado")));
      r.figures = "tornado.svg, tornado.png";
      if (!r.sampled.empty()) {
        DrawFigure(BoxFigure(r, files.StagedPath("boxplot")));
        r.figures += ", boxplot.svg, boxplot.png";
      }
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      r.figures = std::string("not drawn: ") + e.what();
    }
  }
  files.Write("study.yaml", ToYaml(r.study));
  files.Write("sensitivity.csv", Csv(r));
  files.Write("sensitivity.json", Json(r));
  files.Write("report.md", ReportMd(r));
}

std::string SensitivityTable(const SensitivityResult& r) {
  std::ostringstream out;
  out << r.controller.name << " at its gains: " << ToString(r.centre.status);
  for (const std::string& m : r.options.metrics) out << ", " << m << " " << Significant(MetricOf(r.centre, m), 5);
  out << "\nelasticity d ln f / d ln g (central differences at +-5 %):\n" << std::left << std::setw(10) << "gain"
      << std::right << std::setw(12) << "value";
  for (const std::string& m : r.options.metrics) out << std::setw(12) << m;
  out << "\n";
  for (const GainSensitivity& s : r.gains) {
    out << std::left << std::setw(10) << s.gain << std::right << std::setw(12) << Significant(s.value, 5);
    for (const std::string& m : r.options.metrics)
      out << std::setw(12) << Significant(s.elasticity_5[MetricIndex(r, m)], 3, "n/a");
    out << (s.note.empty() ? "" : "  (" + s.note + ")") << "\n";
  }
  return out.str();
}

std::string SensitivityCentreWarning(const SensitivityResult& result) {
  RunResult run;
  run.controller = result.controller.name;
  run.status = result.centre.status;
  run.message = result.centre.message;
  run.stop_time = result.centre.stop_time;
  return SettleWarning(run, result.centre_evidence, result.settle);
}

}  // namespace cleggtune
