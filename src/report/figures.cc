#include "cleggtune/report/figures.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/render/plot_data.h"
#include "cleggtune/metrics/metric_catalogue.h"

namespace cleggtune {
namespace {

const char* PlatformColor(const std::string& platform) {
  if (platform == "dynamic") return "#d62728";
  if (platform == "kinematic") return "#2ca02c";
  return "#1f77b4";
}

constexpr const char* kSmcColour = "#1f77b4";
constexpr const char* kCleggColour = "black";
constexpr const char* kDisturbanceFill = "#f6c4c4";

// Gnuplot data and script numbers: 7 significant digits; NaN marks a gap.
std::string G(double v) { return Significant(v, 7, "NaN"); }

std::string D(const std::string& name) { return "datadir.'/" + name + "'"; }

// ---- layout: panels placed by explicit margins, so that the plot areas of
// a multiplot line up whatever the width of their tic labels ----------------

struct Panel {
  double l = 0, r = 1, b = 0, t = 1;  // screen fractions
  int width_px = 0, height_px = 0;    // the plot area in pixels
};

// rows x cols equal panels in a width x height figure; the margins and the
// gaps between panels in pixels. Row-major, row 0 at the top.
std::vector<Panel> Grid(int width, int height, int rows, int cols, int left, int right, int top, int bottom, int hgap,
                        int vgap) {
  const double pw = static_cast<double>(width - left - right - (cols - 1) * hgap) / cols;
  const double ph = static_cast<double>(height - top - bottom - (rows - 1) * vgap) / rows;
  std::vector<Panel> out;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      Panel p;
      const double x0 = left + j * (pw + hgap), y_top = top + i * (ph + vgap);
      p.l = x0 / width;
      p.r = (x0 + pw) / width;
      p.t = 1.0 - y_top / height;
      p.b = 1.0 - (y_top + ph) / height;
      p.width_px = static_cast<int>(pw);
      p.height_px = static_cast<int>(ph);
      out.push_back(p);
    }
  return out;
}

std::string Margins(const Panel& p) {
  return "set lmargin at screen " + G(p.l) + "\nset rmargin at screen " + G(p.r) + "\nset bmargin at screen " +
         G(p.b) + "\nset tmargin at screen " + G(p.t) + "\n";
}

// A key in the figure's top margin (under the title), clear of every panel.
std::string TopKey(int height, int from_top_px) {
  return "set key at screen 0.5, " + G(1.0 - static_cast<double>(from_top_px) / height) +
         " center top horizontal maxrows 1 noenhanced samplen 2.5 spacing 1.1 font ',10'\n";
}

// ---- the time series of a run --------------------------------------------

struct Curves {
  std::vector<double> t;
  std::array<std::vector<double>, 3> e;  // m
  std::vector<double> u_d, u;            // ||U_D||, ||U|| (mixed m/s and rad/s)
  std::vector<std::array<double, 3>> h, hd;
};

Curves Extract(const RunResult& r) {
  Curves c;
  if (!r.log) return c;
  const RunLog& log = *r.log;
  c.t = log.t;
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    for (int i = 0; i < 3; ++i) c.e[i].push_back(log.e[k][i]);
    c.u_d.push_back(log.U_D[k].norm());
    c.u.push_back(log.U[k].norm());
    c.h.push_back({log.h[k][0], log.h[k][1], log.h[k][2]});
    c.hd.push_back({log.hd[k][0], log.hd[k][1], log.hd[k][2]});
  }
  return c;
}

// "t y" lines of the samples `idx` (NaN breaks the line in gnuplot).
std::string SeriesData(const std::vector<double>& t, const std::vector<double>& y, const std::vector<std::size_t>& idx) {
  std::string out;
  out.reserve(idx.size() * 24 + 1);
  for (std::size_t k : idx) out += G(t[k]) + " " + G(y[k]) + "\n";
  return out.empty() ? "NaN NaN\n" : out;
}

std::string PathData(const std::vector<std::array<double, 3>>& p) {
  std::string out;
  for (std::size_t k : ThinPath(p)) out += G(p[k][0]) + " " + G(p[k][1]) + " " + G(p[k][2]) + "\n";
  return out.empty() ? "NaN NaN NaN\n" : out;
}

// Both controllers' curve in one panel: thinned to the panel's pixels.
void AddPanelSeries(const Curves& a, const Curves& b, const std::vector<double>& ya, const std::vector<double>& yb,
                    double x0, double x1, const Panel& p, const std::string& name,
                    std::vector<std::pair<std::string, std::string>>* data) {
  PlotWindow w;
  w.x0 = x0;
  w.x1 = x1;
  const std::array<double, 2> ra = DataRange({&ya}, a.t, x0, x1), rb = DataRange({&yb}, b.t, x0, x1);
  w.y0 = std::min(ra[0], rb[0]);
  w.y1 = std::max(ra[1], rb[1]);
  w.width_px = p.width_px;
  w.height_px = p.height_px;
  data->emplace_back(name + "_smc.dat", SeriesData(a.t, ya, ThinSeries(a.t, ya, w)));
  data->emplace_back(name + "_clegg.dat", SeriesData(b.t, yb, ThinSeries(b.t, yb, w)));
}

// The disturbance windows shaded behind the data of every later plot.
std::string DisturbanceBands(const Scenario& s) {
  std::ostringstream os;
  int n = 1;
  for (const Disturbance& d : s.disturbances) {
    os << "set object " << n++ << " rect from first " << G(d.start) << ", graph 0 to first " << G(d.end)
       << ", graph 1 behind fc rgb '" << kDisturbanceFill << "' fs solid 1.0 noborder\n";
  }
  return os.str();
}

// The key entry of the shaded windows ("" without disturbances).
std::string DisturbanceKeyEntry(const Scenario& s) {
  if (s.disturbances.empty()) return "";
  std::string when;
  for (const Disturbance& d : s.disturbances)
    when += (when.empty() ? "" : ", ") + std::string("[") + G(d.start) + ", " + G(d.end) + ")";
  return ", keyentry w boxes fs solid 1.0 noborder fc rgb '" + std::string(kDisturbanceFill) + "' t " +
         GnuplotQuote("input disturbance, t in " + when + " s");
}

// ---- sweeps ----------------------------------------------------------------

// How a sweep's values sit on the x axis.
enum class SweepAxis {
  kLog,          // all values > 0: log axis, the values as tics
  kLogWithZero,  // values >= 0: log axis for the positive ones, 0 as its own tick left of an axis break
  kCategorical,  // evenly spaced in the given order, labelled
};

struct SweepX {
  std::vector<double> pos;  // x of each value
  std::string setup;        // gnuplot: range, tics, break marker
  std::vector<bool> alone;  // drawn unconnected (the 0 of kLogWithZero)
};

SweepX PlaceSweepValues(const std::vector<double>& values, SweepAxis axis,
                        const std::function<std::string(double)>& label) {
  SweepX x;
  const std::size_t n = values.size();
  x.alone.assign(n, false);
  double lo_pos = std::numeric_limits<double>::infinity(), hi_pos = 0;
  for (double v : values)
    if (v > 0) lo_pos = std::min(lo_pos, v), hi_pos = std::max(hi_pos, v);
  const bool any_positive = hi_pos > 0;
  if (axis == SweepAxis::kLogWithZero && !any_positive) axis = SweepAxis::kCategorical;
  if (axis == SweepAxis::kLog && (!any_positive || *std::min_element(values.begin(), values.end()) <= 0))
    axis = any_positive ? SweepAxis::kLogWithZero : SweepAxis::kCategorical;
  std::ostringstream s;
  auto tics = [&] {
    s << "set xtics (";
    for (std::size_t v = 0; v < n; ++v) s << (v ? ", " : "") << GnuplotQuote(label(values[v])) << " " << G(x.pos[v]);
    s << ")\nset mxtics 1\n";
  };
  if (axis == SweepAxis::kCategorical) {
    for (std::size_t v = 0; v < n; ++v) x.pos.push_back(static_cast<double>(v));
    s << "unset logscale x\nset xrange [-0.3:" << G(static_cast<double>(n) - 0.7) << "]\n";
    tics();
  } else {
    // Positions are log10 of the values on a linear axis: the zero of
    // kLogWithZero gets a slot one typical spacing left of the smallest
    // positive value, behind a dashed axis break (log 0 does not exist).
    const double l0 = std::log10(lo_pos), l1 = std::log10(hi_pos);
    std::size_t positive = 0;
    for (double v : values) positive += v > 0 ? 1 : 0;
    const double spacing = positive > 1 ? std::max(0.3, (l1 - l0) / static_cast<double>(positive - 1)) : 0.5;
    const double zero_at = l0 - spacing;
    bool has_zero = false;
    for (std::size_t v = 0; v < n; ++v) {
      const bool zero = values[v] <= 0;
      has_zero = has_zero || zero;
      x.pos.push_back(zero ? zero_at : std::log10(values[v]));
      x.alone[v] = zero;
    }
    const double left = (has_zero ? zero_at : l0) - 0.35 * spacing, right = l1 + 0.35 * spacing;
    s << "unset logscale x\nset xrange [" << G(left) << ":" << G(right) << "]\n";
    if (has_zero)
      s << "set arrow 90 from first " << G(zero_at + 0.5 * spacing) << ", graph 0 to first "
        << G(zero_at + 0.5 * spacing) << ", graph 1 nohead dt 2 lc rgb '#888888' back\n";
    tics();
  }
  x.setup = s.str();
  return x;
}

// A log y axis over the finite positive values, or autoscale when some are <= 0.
std::string SweepYAxis(const std::vector<double>& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  bool nonpositive = false;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (v <= 0) nonpositive = true;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (nonpositive || !(hi > 0)) return "unset logscale y\nset autoscale y\nset ytics auto\n";
  return GnuplotLogAxis("y", FitLogAxis(lo, hi));
}

double SweepMetric(const SweepPoint& pt, const std::string& metric) {
  if (pt.run.status != RunStatus::kOk) return std::nan("");
  double v = std::nan("");
  MetricByName(pt.run.metrics, metric, &v);
  return v;
}

// ---- the stability map -----------------------------------------------------

// Colour coordinate of a spectral radius: the signed log distance from the
// unit circle, c = sign(r - 1) log10(1 + |r - 1| / 1e-3), clamped to [-3, 3]:
// 0.999 and 1.001 are -0.3 and +0.3, 0.99 / 1.01 are -1.04 / +1.04, 0.9 / 1.1
// are -2.0 / +2.0. The loops of this study sit at 0.98-1.0 (slow modes of
// 1 - lambda Ts), which a linear |z| scale shows as one colour.
constexpr double kRadiusScale = 1e-3;
double RadiusColour(double r) {
  if (!std::isfinite(r)) return 3.0;
  const double d = r - 1.0;
  const double c = std::log10(1.0 + std::abs(d) / kRadiusScale);
  return std::clamp(d < 0 ? -c : c, -3.0, 3.0);
}

std::string RadiusTics() {
  std::ostringstream s;
  s << "set cbtics (";
  const double values[] = {0.0, 0.9, 0.99, 0.999, 1.0, 1.001, 1.01, 1.1, 2.0};
  for (std::size_t i = 0; i < std::size(values); ++i)
    s << (i ? ", " : "") << GnuplotQuote(values[i] == 2.0 ? ">= 2" : G(values[i])) << " " << G(RadiusColour(values[i]));
  s << ")\n";
  return s.str();
}

std::string Title(const std::string& t) { return "set title " + GnuplotQuote(t) + " noenhanced\n"; }

}  // namespace

std::vector<ReportFigure> ReproductionFigures(const Reproduction& rep, const std::string& dir) {
  std::vector<ReportFigure> figs;
  const std::string fdir = dir + "/figures/";
  const Scenario& sc = rep.study.scenario;
  const double duration = sc.simulation.duration;
  const std::size_t np = rep.platforms.size();
  const std::string smc_name = rep.smc.name, clegg_name = rep.smc_clegg.name;
  const std::string smc_t = GnuplotQuote(smc_name), clegg_t = GnuplotQuote(clegg_name);
  const std::string smc_style = "w l lw 1.2 lc rgb '" + std::string(kSmcColour) + "' t " + smc_t;
  const std::string clegg_style = "w l lw 1.2 lc rgb '" + std::string(kCleggColour) + "' t " + clegg_t;

  for (const PlatformReproduction& pl : rep.platforms) {
    const std::string platform = ToString(pl.platform);
    const Curves a = Extract(pl.table1.smc.result);
    const Curves b = Extract(pl.table1.smc_clegg.result);

    {  // Fig. 3: 3-D path.
      ReportFigure f;
      f.id = "fig3_" + platform;
      f.section = "figures";
      f.caption = "Fig. 3 redrawn, platform `" + platform + "`: the inclined-square reference (red), " +
                  smc_name + " (blue) and " + clegg_name + " (black); end-effector position in m.";
      std::ostringstream g;
      g << Title("Fig. 3: end-effector path, platform " + platform)
        << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset zlabel 'z (m)' rotate parallel\n"
        << "set view 62, 35\nset ticslevel 0\nset key at screen 0.02, 0.97 left top Left reverse noenhanced\nset grid\n"
        << "splot " << D("ref.dat") << " u 1:2:3 w l lw 2.5 lc rgb '#d62728' t 'reference', " << D("smc.dat")
        << " u 1:2:3 " << smc_style << ", " << D("clegg.dat") << " u 1:2:3 " << clegg_style << "\n";
      f.figure = {fdir + f.id, g.str(), 900, 650,
                  {{"ref.dat", PathData(a.hd)}, {"smc.dat", PathData(a.h)}, {"clegg.dat", PathData(b.h)}}};
      figs.push_back(f);
    }
    {  // Fig. 4: error per axis, three aligned panels on one time axis.
      ReportFigure f;
      f.id = "fig4_" + platform;
      f.section = "figures";
      f.caption = "Fig. 4 redrawn, platform `" + platform +
                  "`: tracking error e = hd - h (m) per Cartesian axis against time (s); the input disturbance "
                  "window is shaded.";
      const int W = 900, H = 780;
      const std::vector<Panel> panels = Grid(W, H, 3, 1, 90, 25, 80, 55, 0, 14);
      std::vector<std::pair<std::string, std::string>> data;
      std::ostringstream g;
      g << "set multiplot title " << GnuplotQuote("Fig. 4: tracking error, platform " + platform) << " noenhanced\n"
        << DisturbanceBands(sc) << "set grid\nset xrange [0:" << G(duration) << "]\n";
      const char* axes[] = {"x", "y", "z"};
      for (int i = 0; i < 3; ++i) {
        const std::string name = std::string("e") + axes[i];
        AddPanelSeries(a, b, a.e[i], b.e[i], 0, duration, panels[i], name, &data);
        g << Margins(panels[i]) << "set ylabel 'e_" << axes[i] << " (m)'\n"
          << (i == 2 ? "set xlabel 't (s)'\nset format x '%g'\n" : "unset xlabel\nset format x ''\n")
          << (i == 0 ? TopKey(H, 38) : "unset key\n") << "plot " << D(name + "_smc.dat") << " u 1:2 " << smc_style
          << ", " << D(name + "_clegg.dat") << " u 1:2 " << clegg_style << (i == 0 ? DisturbanceKeyEntry(sc) : "")
          << "\n";
      }
      g << "unset multiplot\n";
      f.figure = {fdir + f.id, g.str(), W, H, data};
      figs.push_back(f);
    }
    {  // Fig. 5: ||U_D||, ||U|| with zooms at a corner and at the disturbance.
      ReportFigure f;
      f.id = "fig5_" + platform;
      f.section = "figures";
      const double corner = sc.reference.edge_time;
      const double c0 = std::max(0.0, corner - 0.5), c1 = std::min(duration, corner + 1.5);
      double d0 = 0, d1 = 0;
      const bool has_dist = !sc.disturbances.empty();
      if (has_dist) {
        d0 = std::max(0.0, sc.disturbances.front().start - 0.5);
        d1 = std::min(duration, sc.disturbances.front().end + 1.5);
      }
      f.caption = "Fig. 5 redrawn, platform `" + platform + "`: ||U_D|| (top) and ||U|| (bottom) against time (s), " +
                  "with zoomed panels around the corner at t = " + G(corner) + " s" +
                  (has_dist ? " and around the disturbance (shaded)" : "") +
                  ". U stacks u (m/s) and omega and the joint rates (rad/s), so its norm mixes both units.";
      const int cols = has_dist ? 3 : 2;
      // The panels are too narrow for the key in one row (gnuplot fits the
      // columns of a key to a panel's width): it gets three rows in a top
      // margin of its own, above the panels' titles.
      const int W = 1200, H = 760;
      const std::vector<Panel> panels = Grid(W, H, 2, cols, 90, 25, 140, 55, 60, 75);
      std::vector<std::pair<std::string, std::string>> data;
      std::ostringstream g;
      g << "set multiplot title " << GnuplotQuote("Fig. 5: norm of the control vectors, platform " + platform)
        << " noenhanced\n"
        << DisturbanceBands(sc) << "set grid\n";
      const char* names[] = {"||U_D||", "||U||"};
      struct Range {
        double lo, hi;
        std::string what;
      };
      std::vector<Range> ranges = {{0, duration, "full run"}, {c0, c1, "zoom: corner at t = " + G(corner) + " s"}};
      if (has_dist) ranges.push_back({d0, d1, "zoom: disturbance"});
      for (int row = 0; row < 2; ++row) {
        const std::string y = names[row];
        for (std::size_t k = 0; k < ranges.size(); ++k) {
          const Panel& p = panels[static_cast<std::size_t>(row * cols) + k];
          const std::string name = "u" + std::to_string(row) + "_" + std::to_string(k);
          AddPanelSeries(a, b, row == 0 ? a.u_d : a.u, row == 0 ? b.u_d : b.u, ranges[k].lo, ranges[k].hi,
                         p, name, &data);
          const bool first = row == 0 && k == 0;
          g << Margins(p) << "set title " << GnuplotQuote(y + ", " + ranges[k].what) << " noenhanced\n"
            << "set xrange [" << G(ranges[k].lo) << ":" << G(ranges[k].hi) << "]\n"
            << "set ylabel " << GnuplotQuote(k == 0 ? y + " (m/s, rad/s)" : "") << " noenhanced\n"
            << (row == 1 ? "set xlabel 't (s)'\n" : "unset xlabel\n") << (first ? TopKey(H, 36) : "unset key\n")
            << "plot " << D(name + "_smc.dat") << " u 1:2 " << smc_style << ", " << D(name + "_clegg.dat")
            << " u 1:2 " << clegg_style << (first ? DisturbanceKeyEntry(sc) : "") << "\n";
        }
      }
      g << "unset multiplot\n";
      f.figure = {fdir + f.id, g.str(), W, H, data};
      figs.push_back(f);
    }
  }

  {  // Stability maps: cells coloured by the signed log distance of |z| from 1.
    ReportFigure f;
    f.id = "stability_map";
    f.section = "stability";
    f.caption = "Local stability over (lambda1 in 1/s, kD in m/s) at delta = " +
                G(rep.platforms.empty() ? 0 : rep.platforms[0].map_flow.map.delta) +
                ": colour = largest |z| of the one-step map apart from the neutral eigenvalues at z = 1, on a "
                "scale stretched around |z| = 1 (signed log10(1 + ||z| - 1| / 0.001): blue decays, red grows; "
                "0.99 and 0.999 are distinct shades), black line |z| = 1, green dot the study's gains. Top: "
                "between resets (the SMC law; SMC+Clegg has the same map); bottom: with the Clegg integral reset "
                "at every sample (K_Cl = " + G(rep.smc_clegg.k_cl) + ").";
    const int W = static_cast<int>(360 * np) + 230, H = 780;
    const std::vector<Panel> panels = Grid(W, H, 2, static_cast<int>(np), 85, 150, 95, 55, 60, 70);
    const bool log_l = rep.options.map_lambda1.log, log_k = rep.options.map_k_d.log;
    auto xl = [&](double v) { return log_l ? std::log10(v) : v; };
    auto yk = [&](double v) { return log_k ? std::log10(v) : v; };
    // Tics of an axis drawn in log10 coordinates: 1-2-5 labels at their logs.
    auto log_tics = [&](const std::string& axis, double lo, double hi) {
      const LogAxis a = FitLogAxis(lo, hi);
      std::string s = "set " + axis + "tics (";
      bool first = true;
      for (double v : a.tics) {
        if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9)) continue;
        s += (first ? "" : ", ") + GnuplotQuote(TicText(v)) + " " + G(std::log10(v));
        first = false;
      }
      return s + ")\n";
    };
    std::vector<std::pair<std::string, std::string>> data;
    std::ostringstream pre, g;
    // The |z| = 1 contours first (into datablocks): `set table` cannot run inside the multiplot.
    pre << "set contour base\nunset surface\nset cntrparam linear\nset cntrparam levels discrete 0\n";
    for (int m = 0; m < 2; ++m) {
      for (std::size_t p = 0; p < np; ++p) {
        const StabilityMapRow& row = m == 0 ? rep.platforms[p].map_flow : rep.platforms[p].map_reset;
        const StabilityMap& map = row.map;
        std::string grid;
        for (std::size_t i = 0; i < map.radius.rows(); ++i) {
          for (std::size_t j = 0; j < map.radius.cols(); ++j)
            grid += G(xl(map.lambda1()[i])) + " " + G(yk(map.k_d()[j])) + " " +
                    G(RadiusColour(map.radius.At(i, j))) + "\n";
          grid += "\n";
        }
        const std::string tag = std::to_string(m) + "_" + std::to_string(p);
        data.emplace_back("map_" + tag + ".dat", grid);
        data.emplace_back("point_" + tag + ".dat", G(xl(row.paper_lambda1)) + " " + G(yk(row.paper_k_d)) + "\n");
        pre << "set table $C" << tag << "\nsplot " << D("map_" + tag + ".dat") << " u 1:2:3 w l notitle\nunset table\n";
      }
    }
    pre << "unset contour\nset surface\n";
    g << pre.str() << "set multiplot title 'Spectral radius |z| of the sampled loop (excluding z = 1)'\n"
      << "set cbrange [-3:3]\n"
      << "set palette defined (-3 '#08306b', -2 '#2171b5', -1 '#6baed6', -0.3 '#c6dbef', 0 '#eef5fb', "
         "0 '#fdd9c4', 0.3 '#fcae91', 1 '#fb6a4a', 2 '#de2d26', 3 '#67000d')\n"
      << RadiusTics() << "set cblabel '|z|'\n" << TopKey(H, 40);
    // One colour bar for all panels, to the right of them, drawn with the last.
    std::ostringstream colorbox;
    colorbox << "set colorbox user origin screen " << G(1.0 - 120.0 / W) << ", " << G(panels.back().b)
             << " size screen " << G(22.0 / W) << ", " << G(panels.front().t - panels.back().b) << "\n";
    for (int m = 0; m < 2; ++m) {
      for (std::size_t p = 0; p < np; ++p) {
        const StabilityMapRow& row = m == 0 ? rep.platforms[p].map_flow : rep.platforms[p].map_reset;
        const StabilityMap& map = row.map;
        const std::string tag = std::to_string(m) + "_" + std::to_string(p);
        const std::vector<double>& L = map.lambda1();
        const std::vector<double>& K = map.k_d();
        // The image's cells are centred on the grid values: the range goes half a cell beyond.
        const double hx = L.size() > 1 ? 0.5 * (xl(L[1]) - xl(L[0])) : 0.5;
        const double hy = K.size() > 1 ? 0.5 * (yk(K[1]) - yk(K[0])) : 0.5;
        const bool last = m == 1 && p + 1 == np;
        g << Margins(panels[static_cast<std::size_t>(m) * np + p])
          << Title(row.platform + (m == 0 ? ", between resets" : ", reset every sample"))
          << "set xrange [" << G(xl(L.front()) - hx) << ":" << G(xl(L.back()) + hx) << "]\n"
          << "set yrange [" << G(yk(K.front()) - hy) << ":" << G(yk(K.back()) + hy) << "]\n"
          << (log_l ? log_tics("x", L.front(), L.back()) : "set xtics auto\n")
          << (log_k ? log_tics("y", K.front(), K.back()) : "set ytics auto\n")
          << (p == 0 ? "set ylabel 'kD (m/s)'\n" : "unset ylabel\n") << (last ? colorbox.str() : "unset colorbox\n")
          // The x label once, under the bottom row (the rows share lambda1).
          << (m == 1 ? "set xlabel 'lambda1 (1/s)'\n" : "unset xlabel\n")
          << (m == 0 && p == 0 ? "" : "unset key\n") << "plot " << D("map_" + tag + ".dat")
          << " u 1:2:3 w image notitle, $C" << tag << " w l lc rgb 'black' lw 2 t '|z| = 1', "
          << D("point_" + tag + ".dat") << " u 1:2 w p pt 7 ps 1.4 lc rgb '#00b000' t 'study gains'\n";
      }
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), W, H, data};
    figs.push_back(f);
  }

  // The sweeps of both controllers: one panel per metric, series per
  // (platform, controller), the key at the right outside the panels.
  auto sweep_figure = [&](ControllerPair<Sweep> PlatformReproduction::*sweep, const std::string& id,
                          const std::string& title, const std::string& xlabel, SweepAxis axis,
                          const std::vector<std::string>& metrics, const std::string& caption,
                          const std::function<std::string(double)>& label_of) {
    const Sweep& first = (rep.platforms.front().*sweep).smc;  // every sweep has these values
    ReportFigure f;
    f.id = id;
    f.section = first.name;
    f.caption = caption;
    std::vector<std::pair<std::string, std::string>> data;
    const std::size_t nv = first.points.size();
    std::vector<double> values;
    for (const SweepPoint& pt : first.points) values.push_back(pt.value);
    const SweepX x = PlaceSweepValues(values, axis, label_of);
    const int W = static_cast<int>(430 * metrics.size()) + 260, H = 520;
    const std::vector<Panel> panels = Grid(W, H, 1, static_cast<int>(metrics.size()), 85, 245, 55, 60, 85, 0);
    std::ostringstream g;
    g << "set multiplot title " << GnuplotQuote(title) << " noenhanced\n"
      << "set grid\nset key at screen " << G(1.0 - 235.0 / W) << ", " << G(panels[0].t)
      << " left top vertical Left reverse noenhanced font ',9'\n"
      << "set xlabel " << GnuplotQuote(xlabel) << " noenhanced\n" << x.setup;
    for (std::size_t p = 0; p < np; ++p)
      for (int c = 0; c < 2; ++c) {
        const ControllerPair<Sweep>& both = rep.platforms[p].*sweep;
        const Sweep& series = c == 0 ? both.smc : both.smc_clegg;
        std::string text = "# x IAE ISE TVu TVu_D max_error (NaN: diverged)\n";
        for (std::size_t v = 0; v < nv; ++v) {
          const SweepPoint& pt = series.points[v];
          text += G(x.pos[v]);
          for (const char* m : {"IAE", "ISE", "TVu", "TVu_D", "max_error"}) {
            // Appended piece by piece: g++ 12 warns (-Wrestrict, falsely) on " " + string.
            text += ' ';
            text += G(SweepMetric(pt, m));
          }
          // A blank line after a value drawn on its own (0 behind the axis break) leaves it unconnected.
          text += x.alone[v] ? "\n\n" : "\n";
        }
        data.emplace_back("s_" + std::to_string(p) + "_" + std::to_string(c) + ".dat", text);
      }
    for (std::size_t k = 0; k < metrics.size(); ++k) {
      const int col = metrics[k] == "IAE" ? 2 : metrics[k] == "ISE" ? 3 : metrics[k] == "TVu" ? 4 : 5;
      std::vector<double> all;
      for (std::size_t p = 0; p < np; ++p)
        for (const Sweep* s : {&(rep.platforms[p].*sweep).smc, &(rep.platforms[p].*sweep).smc_clegg})
          for (const SweepPoint& pt : s->points) all.push_back(SweepMetric(pt, metrics[k]));
      g << Margins(panels[k]) << SweepYAxis(all) << "set ylabel " << GnuplotQuote(MetricLabel(metrics[k])) << " noenhanced\n"
        << (k == 0 ? "" : "unset key\n") << "plot ";
      bool first_series = true;
      for (std::size_t p = 0; p < np; ++p)
        for (int c = 0; c < 2; ++c) {
          const std::string platform = ToString(rep.platforms[p].platform);
          g << (first_series ? "" : ", ") << D("s_" + std::to_string(p) + "_" + std::to_string(c) + ".dat")
            << " u 1:" << col << " w lp lw 1.5 pt " << (c == 0 ? 7 : 5) << " dt " << (c == 0 ? 1 : 2)
            << " lc rgb '" << PlatformColor(platform) << "' t "
            << GnuplotQuote(platform + " " + (c == 0 ? smc_name : clegg_name));
          first_series = false;
        }
      g << "\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), W, H, data};
    figs.push_back(f);
  };

  {  // K_Cl sweep: ratio to SMC (K_Cl = 0) per platform.
    ReportFigure f;
    f.id = "k_cl_sweep";
    f.section = "k_cl";
    f.caption = "K_Cl sweep (" + clegg_name + " with every other gain fixed): IAE, TVu and TVu_D relative "
                "to " + smc_name + " (K_Cl = 0 is SMC exactly); below 1 is better than SMC.";
    std::vector<std::pair<std::string, std::string>> data;
    for (std::size_t p = 0; p < np; ++p) {
      const Metrics& ref = rep.platforms[p].table1.smc.run.metrics;
      std::string text = "# K_Cl IAE/IAE_SMC TVu/TVu_SMC TVu_D/TVu_D_SMC\n";
      for (const SweepPoint& pt : rep.platforms[p].k_cl.points) {
        const bool ok = pt.run.status == RunStatus::kOk;
        const Metrics& m = pt.run.metrics;
        text += G(pt.value) + " " + (ok ? G(m[Metric::kIAE] / ref[Metric::kIAE]) : "NaN") + " " +
                (ok ? G(m[Metric::kTVu] / ref[Metric::kTVu]) : "NaN") + " " + (ok ? G(m[Metric::kTVuD] / ref[Metric::kTVuD]) : "NaN") + "\n";
      }
      data.emplace_back("k_" + std::to_string(p) + ".dat", text);
    }
    const int W = 1400, H = 480;
    const std::vector<Panel> panels = Grid(W, H, 1, 3, 80, 150, 55, 60, 80, 0);
    std::ostringstream g;
    g << "set multiplot title " << GnuplotQuote("K_Cl sweep: " + clegg_name + "'s metric relative to " + smc_name + " (K_Cl = 0)")
      << " noenhanced\n"
      << "set grid\nset key at screen " << G(1.0 - 140.0 / W) << ", " << G(panels[0].t)
      << " left top vertical Left reverse noenhanced font ',9'\nset xlabel 'K_Cl' noenhanced\nset xrange [0:1]\n";
    const char* names[] = {"IAE", "TVu", "TVu_D"};
    for (int k = 0; k < 3; ++k) {
      g << Margins(panels[static_cast<std::size_t>(k)]) << "set ylabel "
        << GnuplotQuote(std::string(names[k]) + " / " + names[k] + " of " + smc_name + " (ratio)") << " noenhanced\n"
        << (k == 0 ? "" : "unset key\n") << "plot 1 w l lc rgb 'gray' dt 3 notitle";
      for (std::size_t p = 0; p < np; ++p) {
        const std::string platform = ToString(rep.platforms[p].platform);
        g << ", " << D("k_" + std::to_string(p) + ".dat") << " u 1:" << k + 2 << " w lp lw 1.5 pt 7 lc rgb '"
          << PlatformColor(platform) << "' t " << GnuplotQuote(platform);
      }
      g << "\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), W, H, data};
    figs.push_back(f);
  }

  auto plain = [](double v) { return G(v); };
  sweep_figure(&PlatformReproduction::sample_time, "sample_time_sweep", "Sample-time sweep (discretisation)",
               "Ts (s, log scale)", SweepAxis::kLog, {"IAE", "TVu"},
               "Sample-time sweep: IAE and TVu against Ts for both controllers on each platform "
               "(solid: " + smc_name + ", dashed: " + clegg_name + "; a missing point is a diverged run). "
               "The filter window stays W samples.",
               plain);
  sweep_figure(&PlatformReproduction::noise, "noise_sweep", "Measurement noise on h_ee",
               "position noise std (m, log scale; 0 left of the break)", SweepAxis::kLogWithZero, {"IAE", "TVu"},
               "Measurement noise: IAE (of the true error) and TVu against the standard deviation of the "
               "Gaussian noise on the measured end-effector position (seed " +
                   std::to_string(rep.study.scenario.noise.seed) +
                   "); the noise levels sit on a log axis, the noise-free run left of the dashed break.",
               plain);
  sweep_figure(&PlatformReproduction::saturation, "saturation_sweep", "Input saturation",
               "limit level (x base; u in m/s, the others in rad/s)", SweepAxis::kCategorical, {"IAE", "TVu"},
               "Input saturation: |U_i| <= level x base_i on every input; 'none' is the unsaturated loop.",
               [](double v) { return v > 0 ? G(v) : std::string("none"); });

  for (const MonteCarloResult& mc : rep.monte_carlo) {
    ReportFigure f;
    f.id = "monte_carlo_" + mc.platform;
    f.section = "monte_carlo";
    const std::string share = clegg_name + " better in " + Fixed(100 * mc.share_clegg_better_IAE, 0) +
                              " % (IAE) and " + Fixed(100 * mc.share_clegg_better_TVu, 0) +
                              " % (TVu) of the runs";
    f.caption = "Monte-Carlo over plant mismatch, platform `" + mc.platform + "`: " +
                std::to_string(mc.draws.size()) + " draws of B within +-" +
                G(100 * rep.options.monte_carlo.band) + " % (seed " +
                std::to_string(rep.options.monte_carlo.seed) + "); each dot is one draw, " +
                clegg_name + " against " + smc_name + "; below the diagonal " + clegg_name +
                " is better. " + share + ".";
    std::string text = "# IAE_SMC IAE_Clegg TVu_SMC TVu_Clegg\n";
    for (const MonteCarloDraw& d : mc.draws) {
      const bool ok = d.smc.status == RunStatus::kOk && d.smc_clegg.status == RunStatus::kOk;
      if (!ok) continue;
      text += G(d.smc.metrics[Metric::kIAE]) + " " + G(d.smc_clegg.metrics[Metric::kIAE]) + " " + G(d.smc.metrics[Metric::kTVu]) + " " +
              G(d.smc_clegg.metrics[Metric::kTVu]) + "\n";
    }
    const int W = 1100, H = 560;
    // Square panels of equal size (both axes of a panel in the same unit).
    const std::vector<Panel> panels = Grid(W, H, 1, 2, 95, 45, 60, 60, 120, 0);
    std::ostringstream g;
    g << "set multiplot title " << GnuplotQuote("Monte-Carlo over B, platform " + mc.platform + ": " + share)
      << " noenhanced\nset grid\nset key top left noenhanced\n";
    const char* names[] = {"IAE", "TVu"};
    for (int k = 0; k < 2; ++k) {
      const std::string unit = MetricUnit(names[k]);
      g << Margins(panels[static_cast<std::size_t>(k)]) << "set xlabel "
        << GnuplotQuote(std::string(names[k]) + ", " + smc_name + " (" + unit + ")") << " noenhanced\n"
        << "set ylabel " << GnuplotQuote(std::string(names[k]) + ", " + clegg_name + " (" + unit + ")") << " noenhanced\n"
        << "set autoscale xy\n"
        << "stats " << D("mc.dat") << " u " << 2 * k + 1 << ":" << 2 * k + 2 << " nooutput\n"
        << "lo = (STATS_min_x < STATS_min_y ? STATS_min_x : STATS_min_y)\n"
        << "hi = (STATS_max_x > STATS_max_y ? STATS_max_x : STATS_max_y)\n"
        << "pad = (hi - lo) * 0.05 + 1e-12\nset xrange [lo - pad : hi + pad]\nset yrange [lo - pad : hi + pad]\n"
        << "plot x w l lc rgb 'gray' dt 2 t 'equal', " << D("mc.dat") << " u " << 2 * k + 1 << ":" << 2 * k + 2
        << " w p pt 7 ps 0.6 lc rgb '" << PlatformColor(mc.platform) << "' t 'draws'\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), W, H, {{"mc.dat", text}}};
    figs.push_back(f);
  }
  // DrawFigure runs a body once per terminal; `reset` (which keeps the
  // `datadir` variable) makes the second pass start from the same state.
  for (ReportFigure& f : figs) f.figure.body = "reset\n" + f.figure.body;
  return figs;
}

}  // namespace cleggtune
