// pareto.svg and pareto.png: the fronts, the knees and the configured gains.
#include "report/tuning_report_parts.h"

#include <array>
#include <cmath>
#include <sstream>

#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"

namespace cleggtune::tuning {
namespace tuning_report {

Figure ParetoFigure(const TuningStudyResult& r, const std::string& stem) {
  const std::array<std::string, 2>& obj = r.study.recipe.objectives;
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  Figure f;
  f.stem = stem;
  f.width = 1300;
  f.height = 560;
  std::ostringstream plots_front, plots_all, bound_labels;
  std::vector<std::pair<double, double>> configured_points;
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const ControllerTuning& c = r.controllers[i];
    const std::string colour = kColours[i % 6];
    std::ostringstream front, bound, knee, conf;
    for (const TunedPoint& p : c.front)
      front << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
    // Only the ends of the front whose gains sit on a search bound: there
    // the box cuts the front (widening that bound may extend it). Inside a
    // front most points sit on some bound (668 of 674 of a robust study's),
    // which a marker per point would not tell apart; the CSV's bounds
    // column has them all.
    // Each such end is labelled with its bounds, beside the marker.
    bool any_bound = false;
    for (std::size_t k : {std::size_t{0}, c.front.size() - 1}) {
      if (c.front.empty() || (k > 0 && c.front.size() == 1) || c.front[k].on_bound.empty()) continue;
      const TunedPoint& p = c.front[k];
      any_bound = true;
      bound << ShortestRoundTrip(p.objectives[0]) << " " << ShortestRoundTrip(p.objectives[1]) << "\n";
      // The first end (least objective 1) sits top left: its label goes
      // right of it; the last end bottom right: its label left of it, above
      // (stacked by controller: the fronts' ends often meet).
      bound_labels << "set label '" << GnuplotEscape(JoinStrings(p.on_bound, " ")) << "' at "
                   << ShortestRoundTrip(p.objectives[0]) << ", " << ShortestRoundTrip(p.objectives[1])
                   << (k == 0 ? " left offset char 1.5, char " : " right offset char -1.5, char ")
                   << Fixed((k == 0 ? 0.2 : 0.8) + 1.1 * static_cast<double>(i), 1)
                   << " font ',8' tc rgb '" << colour << "' noenhanced front\n";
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
    const std::string name = GnuplotEscape(c.configured.name);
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
                << ", datadir.'/bound_" << tag << ".dat' u 1:2 w p pt 6 ps 2.0" << lc
                << (any_bound ? " t '" + name + ": end on a search bound' noenhanced" : std::string(" notitle"))
                << ", datadir.'/knee_" << tag << ".dat' u 1:2 w p pt 9 ps 2.6" << lc << " notitle";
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
  body << "set multiplot layout 1,2 title '" << GnuplotEscape(r.study.study.scenario.name) << ": Pareto fronts of "
       << GnuplotEscape(obj[0]) << " and " << GnuplotEscape(obj[1]) << " (feasible evaluations)' noenhanced\n"
       // `set key default` first: the body runs once per terminal (SVG, then
       // PNG), and the second panel's `at` would otherwise carry over.
       // The fronts fall from the top left to the bottom right: the key
       // (one entry per front, the knee's marker once) in the free top-right
       // corner, opaque so that a long front stays readable behind it.
       << "set grid\nset key default\nset key top right Left reverse box opaque font ',9'\n"
       << "set xlabel '" << GnuplotEscape(MetricLabel(obj[0])) << ", log scale' noenhanced\nset ylabel '"
       << GnuplotEscape(MetricLabel(obj[1])) << ", log scale' noenhanced\n"
       << "set title 'fronts (open circle: an end of a front with gains on a search bound)'\n" << FittedLogAxes(front_v)
       << "unset label\n" << bound_labels.str()
       << "plot " << plots_front.str() << ", keyentry w p pt 9 ps 2.0 lc rgb 'black' t 'knee (in the front''s colour)'\n"
       << "unset label\n"
       // The configured gains sit far up and right of the fronts, which fall
       // from the left: the key goes into the top-left corner, where neither is.
       << "set title 'with the configured gains (squares)'\nset key at graph 0.02, graph 0.98 left top Left reverse box opaque font ',9'\n"
       << FittedLogAxes(all_v)
       << "plot " << plots_all.str() << "\n"
       << "unset multiplot\n";
  f.body = body.str();
  return f;
}

}  // namespace tuning_report
}  // namespace cleggtune::tuning
