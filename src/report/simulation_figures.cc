#include "cleggtune/report/simulation_figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"

namespace cleggtune {
namespace {

// Colour-blind-safe (Okabe-Ito), cycled for many controllers.
const char* const kColours[] = {"#0072B2", "#000000", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9"};

std::string G(double v) { return Significant(v, 7, "NaN"); }

std::string D(const std::string& name) { return "datadir.'/" + name + "'"; }

// "t value" rows of one quantity, thinned.
std::string Series(const std::vector<double>& t, const std::vector<double>& v) {
  std::string out;
  for (std::size_t k : EnvelopeIndices(v, kFigureBuckets)) out += G(t[k]) + " " + G(v[k]) + "\n";
  return out;
}

// The same for a log axis: values <= 0 (no place on it) become NaN, a gap.
std::string LogSeries(const std::vector<double>& t, const std::vector<double>& v) {
  std::string out;
  for (std::size_t k : EnvelopeIndices(v, kFigureBuckets))
    out += G(t[k]) + " " + (v[k] > 0 ? G(v[k]) : std::string("NaN")) + "\n";
  return out;
}

std::string Shading(const Scenario& s) {
  std::ostringstream os;
  int n = 1;
  for (const Disturbance& d : s.disturbances) {
    os << "set object " << n++ << " rect from first " << G(d.start) << ", graph 0 to first " << G(d.end)
       << ", graph 1 behind fc rgb '#f6c4c4' fs solid 1.0 noborder\n";
  }
  return os.str();
}

// Fixed margins keep the panels of a multiplot aligned and leave the key
// its own column on the right, clear of the curves.
const char* kFrame =
    "set lmargin at screen 0.11\nset rmargin at screen 0.78\nset grid\n"
    "set key outside right top vertical noenhanced font ',9'\n";

struct Curve {
  std::string name;    // controller
  std::string colour;
  const RunResult* run;
  bool settles = true;  // sim/settling.h (true when the result has no evidence)
};

}  // namespace

std::vector<InputSeries> InputSeriesOf(const Scenario& sc, const RunLog& log) {
  static const char* const kNames[] = {"u", "omega", "dth1", "dth2", "dth3"};
  static const char* const kUnits[] = {"m/s", "rad/s", "rad/s", "rad/s", "rad/s"};
  std::vector<InputSeries> out;
  for (int i = 0; i < kInputSize; ++i) {
    InputSeries s;
    s.name = kNames[i];
    s.unit = kUnits[i];
    double limit = sc.limits ? (*sc.limits)[i] : 0.0;
    if (i >= 2 && sc.actuator_limits.joint_velocity) {
      const double joint = (*sc.actuator_limits.joint_velocity)[i - 2];
      limit = limit > 0 ? std::min(limit, joint) : joint;
    }
    if (limit > 0) s.limit = limit;
    s.values.resize(log.U.size());
    for (std::size_t k = 0; k < log.U.size(); ++k) s.values[k] = log.U[k][i];
    out.push_back(std::move(s));
  }
  const ActuatorLimits& wheels = sc.actuator_limits;
  if (wheels.wheel_speed) {
    for (int w = 0; w < 2; ++w) {
      InputSeries s;
      s.name = w == 0 ? "wheel_R" : "wheel_L";
      s.unit = "rad/s";
      s.limit = *wheels.wheel_speed;
      s.values.resize(log.U.size());
      for (std::size_t k = 0; k < log.U.size(); ++k) s.values[k] = wheels.WheelSpeeds(log.U[k][0], log.U[k][1])[w];
      out.push_back(std::move(s));
    }
  }
  return out;
}

const std::vector<std::string>& SimulationFigureNames() {
  static const std::vector<std::string> names = {"errors", "control_norms", "resets", "inputs"};
  return names;
}

std::vector<std::size_t> EnvelopeIndices(const std::vector<double>& values, std::size_t buckets) {
  const std::size_t n = values.size();
  std::vector<std::size_t> keep;
  if (n == 0) return keep;
  if (buckets == 0 || n <= 2 * buckets) {
    keep.resize(n);
    for (std::size_t k = 0; k < n; ++k) keep[k] = k;
    return keep;
  }
  keep.push_back(0);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;  // [lo, hi)
    std::size_t imin = lo, imax = lo;
    for (std::size_t k = lo; k < hi; ++k) {
      if (values[k] < values[imin]) imin = k;
      if (values[k] > values[imax]) imax = k;
    }
    for (std::size_t k : {std::min(imin, imax), std::max(imin, imax)})
      if (k != keep.back()) keep.push_back(k);
  }
  if (keep.back() != n - 1) keep.push_back(n - 1);
  return keep;
}

std::vector<Figure> SimulationFigures(const SimulationResult& result, const std::string& dir) {
  const Scenario& sc = result.study.scenario;
  const std::string prefix = dir.empty() ? "" : dir + "/";
  std::vector<Curve> curves;
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    const RunResult& r = result.runs[i];
    if (!r.log || r.log->t.empty()) continue;
    const bool settles = i >= result.evidence.size() || !result.evidence[i].available || result.evidence[i].tracks;
    curves.push_back({r.controller, kColours[curves.size() % (sizeof kColours / sizeof kColours[0])], &r, settles});
  }
  std::vector<Figure> figs;
  if (curves.empty()) return figs;
  const std::string xrange = "set xrange [0:" + G(sc.simulation.duration) + "]\n";
  const std::string study = sc.name;

  // Per controller and quantity: a file of "t value" rows.
  auto file = [](std::size_t c, const std::string& what) {
    // Appended piece by piece: g++ 12 warns (-Wrestrict, falsely) on "c" + to_string(c).
    std::string name = std::to_string(c);
    name.insert(name.begin(), 'c');
    name += "_";
    name += what;
    return name + ".dat";
  };
  // The first panel's key also names the shading (gnuplot >= 5.2.6 keyentry).
  const std::string shading_key =
      sc.disturbances.empty() ? "" : ", keyentry w boxes fc rgb '#f6c4c4' fs solid 1.0 noborder t 'disturbance'";
  // `titles`: the key's text per curve (default: the controller's name).
  auto plot = [&](const std::string& what, bool first_panel, const char* style = "l",
                  const std::vector<std::string>& titles = {}) {
    std::string cmd = "plot ";
    for (std::size_t c = 0; c < curves.size(); ++c)
      cmd += (c ? ", " : "") + D(file(c, what)) + " u 1:2 w " + style + " lw 1.2 lc rgb '" + curves[c].colour +
             "' t " + GnuplotQuote(c < titles.size() ? titles[c] : curves[c].name);
    return cmd + (first_panel ? shading_key : "") + "\n";
  };
  // A run that does not settle (an oscillating one: metres against the
  // others' millimetres) would flatten every other curve of a linear panel:
  // when some runs settle and some do not, linear panels are fitted to the
  // runs that settle and the others are clipped, said in the key; a log
  // panel of the norm shows them all.
  bool some_settle = false, some_do_not = false;
  for (const Curve& c : curves) (c.settles ? some_settle : some_do_not) = true;
  const bool clip = some_settle && some_do_not;
  std::vector<std::string> clipped_titles;
  for (const Curve& c : curves) clipped_titles.push_back(c.name + (clip && !c.settles ? " (does not settle; clipped)" : ""));

  {  // errors: per axis (linear), then ||e|| (log)
    Figure f;
    f.stem = prefix + "errors";
    f.width = 900;
    f.height = 960;
    const char* axes[] = {"x", "y", "z"};
    std::array<double, 3> settled_peak{};  // max |e_i| over the runs that settle
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const RunLog& log = *curves[c].run->log;
      for (int i = 0; i < 3; ++i) {
        std::vector<double> v(log.t.size());
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = log.e[k][i];
        if (curves[c].settles)
          for (double x : v) settled_peak[i] = std::max(settled_peak[i], std::abs(x));
        f.data.emplace_back(file(c, std::string("e") + axes[i]), Series(log.t, v));
      }
      std::vector<double> norm(log.t.size());
      for (std::size_t k = 0; k < norm.size(); ++k) norm[k] = log.e[k].norm();
      f.data.emplace_back(file(c, "enorm"), LogSeries(log.t, norm));
    }
    std::ostringstream g;
    g << "set multiplot layout 4,1 title " << GnuplotQuote("Tracking error per axis, study " + study) << " noenhanced\n"
      << kFrame << Shading(sc) << xrange;
    for (int i = 0; i < 3; ++i) {
      g << "set ylabel 'e_" << axes[i] << " (m)'\n" << "unset xlabel\n"
        << (clip && settled_peak[i] > 0
                ? "set yrange [" + G(-1.15 * settled_peak[i]) + ":" + G(1.15 * settled_peak[i]) + "]\n"
                : std::string("set yrange [*:*]\n"))
        << (i == 0 ? "" : "unset key\n") << plot(std::string("e") + axes[i], i == 0, "l", clipped_titles);
    }
    g << "set yrange [*:*]\nset logscale y\nset format y '%g'\nset ylabel '||e|| (m, log)'\nset xlabel 't (s)'\n"
      << plot("enorm", false) << "unset logscale y\nset format y\nunset multiplot\n";
    f.body = g.str();
    figs.push_back(std::move(f));
  }
  {  // the control vectors by unit: the platform's u (m/s), omega and the joints (rad/s); log axes
    Figure f;
    f.stem = prefix + "control_norms";
    f.width = 900;
    f.height = 900;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const RunLog& log = *curves[c].run->log;
      std::vector<double> u(log.t.size()), w(log.t.size()), ud(log.t.size()), wd(log.t.size());
      for (std::size_t k = 0; k < u.size(); ++k) {
        u[k] = std::abs(log.U[k][0]);
        w[k] = log.U[k].tail<kInputSize - 1>().norm();
        ud[k] = std::abs(log.U_D[k][0]);
        wd[k] = log.U_D[k].tail<kInputSize - 1>().norm();
      }
      f.data.emplace_back(file(c, "U_u"), LogSeries(log.t, u));
      f.data.emplace_back(file(c, "U_rad"), LogSeries(log.t, w));
      f.data.emplace_back(file(c, "UD_u"), LogSeries(log.t, ud));
      f.data.emplace_back(file(c, "UD_rad"), LogSeries(log.t, wd));
    }
    std::ostringstream g;
    g << "set multiplot layout 4,1 title "
      << GnuplotQuote("The control U and its sliding-mode part U_D by unit (log axes), study " + study)
      << " noenhanced\n"
      << kFrame << Shading(sc) << xrange << "set logscale y\nset format y '%g'\nunset xlabel\n"
      << "set ylabel '|u| (m/s)'\n" << plot("U_u", true)
      << "unset key\nset ylabel '||(omega, dth1..3)|| (rad/s)' noenhanced\n" << plot("U_rad", false)
      << "set ylabel '|u_D| (m/s)' noenhanced\n" << plot("UD_u", false)
      << "set ylabel '||(omega_D, dth1..3_D)|| (rad/s)' noenhanced\nset xlabel 't (s)'\n" << plot("UD_rad", false)
      << "unset logscale y\nset format y\nunset multiplot\n";
    f.body = g.str();
    figs.push_back(std::move(f));
  }
  {  // cumulative resets
    Figure f;
    f.stem = prefix + "resets";
    f.width = 900;
    f.height = 420;
    double most = 0.0;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const RunLog& log = *curves[c].run->log;
      std::vector<double> n(log.t.size());
      double total = 0.0;
      for (std::size_t k = 0; k < n.size(); ++k) n[k] = total += log.resets[k];
      most = std::max(most, total);
      f.data.emplace_back(file(c, "resets"), Series(log.t, n));
    }
    // A study without reset controllers still gets a readable (flat) axis.
    f.body = "set title " + GnuplotQuote("Axis resets of the reset integrators, study " + study) + " noenhanced\n" + kFrame +
             Shading(sc) + xrange + "set yrange [0:" + (most > 0 ? std::string("*") : std::string("1")) +
             "]\nset ylabel 'resets (cumulative count)'\nset xlabel 't (s)'\n" + plot("resets", true, "steps");
    figs.push_back(std::move(f));
  }
  {  // each input in its own unit, against its limit
    Figure f;
    f.stem = prefix + "inputs";
    std::vector<InputSeries> first;
    for (std::size_t c = 0; c < curves.size(); ++c) {
      const RunLog& log = *curves[c].run->log;
      std::vector<InputSeries> series = InputSeriesOf(sc, log);
      for (const InputSeries& s : series) f.data.emplace_back(file(c, "in_" + s.name), Series(log.t, s.values));
      if (c == 0) first = std::move(series);
    }
    f.width = 900;
    f.height = static_cast<int>(150 * first.size()) + 60;
    std::ostringstream g;
    g << "set multiplot layout " << first.size() << ",1 title "
      << GnuplotQuote("Each input against its limit, study " + study) << " noenhanced\n"
      << kFrame << Shading(sc) << xrange;
    for (std::size_t i = 0; i < first.size(); ++i) {
      const InputSeries& s = first[i];
      g << "set ylabel '" << s.name << " (" << s.unit << ")' noenhanced\n"
        << (s.limit ? "set yrange [" + G(-1.15 * *s.limit) + ":" + G(1.15 * *s.limit) + "]\n"
                    : std::string("set yrange [*:*]\n"))
        << (i + 1 == first.size() ? "set xlabel 't (s)'\n" : "unset xlabel\n") << (i == 0 ? "" : "unset key\n");
      std::string cmd = plot("in_" + s.name, i == 0);
      if (s.limit) {
        cmd.pop_back();  // the newline: the limit lines join the same plot
        cmd += ", " + G(*s.limit) + " w l dt 2 lc rgb '#888888' t 'limit', " + G(-*s.limit) +
               " w l dt 2 lc rgb '#888888' notitle\n";
      }
      g << cmd;
    }
    g << "unset multiplot\n";
    f.body = g.str();
    figs.push_back(std::move(f));
  }
  return figs;
}

}  // namespace cleggtune
