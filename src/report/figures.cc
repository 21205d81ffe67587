#include "cleggtune/report/figures.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cleggtune/common/number_format.h"

namespace cleggtune {
namespace {

const char* PlatformColor(const std::string& platform) {
  if (platform == "dynamic") return "#d62728";
  if (platform == "kinematic") return "#2ca02c";
  return "#1f77b4";
}

// Gnuplot data and script numbers: 7 significant digits; NaN marks a gap.
std::string G(double v) { return Significant(v, 7, "NaN"); }

// gnuplot string literal (single quotes, '' escapes a quote).
std::string Q(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string D(const std::string& name) { return "datadir.'/" + name + "'"; }

// Columns: 1 t, 2-4 h, 5-7 e, 8 ||U_D||, 9 ||U||, 10-12 hd.
std::string LogData(const RunResult& r) {
  std::string out = "# t h_x h_y h_z e_x e_y e_z |U_D| |U| hd_x hd_y hd_z\n";
  if (!r.log) return out;
  const RunLog& log = *r.log;
  out.reserve(log.t.size() * 120);
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    out += G(log.t[k]);
    for (int i = 0; i < 3; ++i) out += " " + G(log.h[k][i]);
    for (int i = 0; i < 3; ++i) out += " " + G(log.e[k][i]);
    out += " " + G(log.U_D[k].norm()) + " " + G(log.U[k].norm());
    for (int i = 0; i < 3; ++i) out += " " + G(log.hd[k][i]);
    out += "\n";
  }
  return out;
}

std::string DisturbanceMarks(const Scenario& s) {
  std::ostringstream os;
  int n = 1;
  for (const Disturbance& d : s.disturbances) {
    os << "set object " << n << " rect from first " << G(d.start) << ", graph 0 to first " << G(d.end)
       << ", graph 1 behind fc rgb '#f6c4c4' fs solid 1.0 noborder\n";
    // Written downwards along the window's right edge, clear of the key and the data.
    os << "set label " << n << " 'disturbance' at first " << G(d.end)
       << ", graph 0.97 rotate by -90 left offset 0.6,0 font ',8' tc rgb '#b03030'\n";
    ++n;
  }
  return os.str();
}

std::string Title(const std::string& t) { return "set title " + Q(t) + " noenhanced\n"; }

}  // namespace

std::vector<ReportFigure> ReproductionFigures(const Reproduction& rep, const std::string& dir) {
  std::vector<ReportFigure> figs;
  const std::string fdir = dir + "/figures/";
  const Scenario& sc = rep.study.scenario;
  const double duration = sc.simulation.duration;
  const std::size_t np = rep.platforms.size();
  const std::string smc_name = rep.smc.name, clegg_name = rep.smc_clegg.name;

  for (const PlatformReproduction& pl : rep.platforms) {
    const std::string platform = ToString(pl.platform);
    const RunResult& a = pl.table1.smc.result;
    const RunResult& b = pl.table1.smc_clegg.result;
    const std::vector<std::pair<std::string, std::string>> data = {{"smc.dat", LogData(a)},
                                                                   {"clegg.dat", LogData(b)}};
    const std::string smc_t = Q(smc_name), clegg_t = Q(clegg_name);
    const std::string smc_style = "w l lw 1.2 lc rgb '#1f77b4' t " + smc_t;
    const std::string clegg_style = "w l lw 1.2 lc rgb 'black' t " + clegg_t;

    {  // Fig. 3: 3-D path.
      ReportFigure f;
      f.id = "fig3_" + platform;
      f.section = "figures";
      f.caption = "Fig. 3 redrawn, platform `" + platform + "`: the inclined-square reference (red), " +
                  smc_name + " (blue) and " + clegg_name + " (black).";
      std::ostringstream g;
      g << Title("Fig. 3: end-effector path, platform " + platform)
        << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset zlabel 'z (m)' rotate parallel\n"
        << "set view 62, 35\nset ticslevel 0\nset key top left noenhanced\nset grid\n"
        << "splot " << D("smc.dat") << " u 10:11:12 w l lw 2.5 lc rgb '#d62728' t 'reference', "
        << D("smc.dat") << " u 2:3:4 " << smc_style << ", " << D("clegg.dat") << " u 2:3:4 "
        << clegg_style << "\n";
      f.figure = {fdir + f.id, g.str(), 900, 650, data};
      figs.push_back(f);
    }
    {  // Fig. 4: error per axis.
      ReportFigure f;
      f.id = "fig4_" + platform;
      f.section = "figures";
      f.caption = "Fig. 4 redrawn, platform `" + platform +
                  "`: tracking error per Cartesian axis against time; the disturbance window is shaded.";
      std::ostringstream g;
      g << "set multiplot layout 3,1 title " << Q("Fig. 4: tracking error, platform " + platform)
        << " noenhanced\n"
        << DisturbanceMarks(sc) << "set grid\nset key top right noenhanced\nset xrange [0:" << G(duration)
        << "]\n";
      const char* axes[] = {"x", "y", "z"};
      for (int i = 0; i < 3; ++i) {
        g << "set ylabel 'e_" << axes[i] << " (m)'\n";
        if (i == 2) g << "set xlabel 't (s)'\n";
        g << "plot " << D("smc.dat") << " u 1:" << 5 + i << " " << smc_style << ", " << D("clegg.dat")
          << " u 1:" << 5 + i << " " << clegg_style << "\n";
        if (i == 0) g << "unset key\n";
      }
      g << "unset multiplot\n";
      f.figure = {fdir + f.id, g.str(), 900, 750, data};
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
      f.caption = "Fig. 5 redrawn, platform `" + platform + "`: ||U_D|| (top) and ||U|| (bottom) " +
                  "against time, with zoomed panels around the corner at t = " + G(corner) + " s" +
                  (has_dist ? " and around the disturbance" : "") + ".";
      std::ostringstream g;
      const int cols = has_dist ? 3 : 2;
      g << "set multiplot layout 2," << cols << " title "
        << Q("Fig. 5: norm of the control vectors, platform " + platform) << " noenhanced\n"
        << DisturbanceMarks(sc) << "set grid\nset key top right noenhanced font ',9'\n";
      const char* names[] = {"||U_D||", "||U||"};
      for (int row = 0; row < 2; ++row) {
        const int col = 8 + row;
        const std::string y = std::string(names[row]);
        struct Panel { double lo, hi; std::string what; };
        std::vector<Panel> panels = {{0, duration, "(full run)"}, {c0, c1, "(zoom: corner)"}};
        if (has_dist) panels.push_back({d0, d1, "(zoom: disturbance)"});
        for (std::size_t k = 0; k < panels.size(); ++k) {
          g << "set title " << Q(y + " " + panels[k].what) << " noenhanced\n"
            << "set xrange [" << G(panels[k].lo) << ":" << G(panels[k].hi) << "]\n"
            << "set ylabel " << Q(k == 0 ? y : "") << " noenhanced\n"
            << (row == 1 ? "set xlabel 't (s)'\n" : "unset xlabel\n")
            << (row == 0 && k == 0 ? "set key\n" : "unset key\n")
            << "plot " << D("smc.dat") << " u 1:" << col << " " << smc_style << ", " << D("clegg.dat")
            << " u 1:" << col << " " << clegg_style << "\n";
        }
      }
      g << "unset multiplot\n";
      f.figure = {fdir + f.id, g.str(), 1200, 700, data};
      figs.push_back(f);
    }
  }

  {  // Stability maps.
    ReportFigure f;
    f.id = "stability_map";
    f.section = "stability";
    f.caption = "Local stability over (lambda1, kD) at delta = " + G(rep.platforms.empty() ? 0 : rep.platforms[0].map_flow.map.delta) +
                ": colour = largest |z| of the one-step map apart from the neutral eigenvalues at z = 1 " +
                "(blue decays, red grows), black line |z| = 1, green dot the study's gains. Top: between " +
                "resets (the SMC law; SMC+Clegg has the same map); bottom: with the Clegg integral reset at " +
                "every sample (K_Cl = " + G(rep.smc_clegg.k_cl) + ").";
    std::ostringstream g;
    g << "set multiplot layout 2," << np << " title 'Spectral radius of the sampled loop (excluding z = 1)'\n"
      << "set view map\nset logscale xy\nset cbrange [0:1.5]\n"
      << "set palette defined (0 '#08306b', 0.9 '#c6dbef', 1.0 '#ffffff', 1.0001 '#fcae91', 1.5 '#a50f15')\n"
      << "set contour base\nset cntrparam levels discrete 1.0\nunset clabel\nset key bottom left font ',8' opaque\n"
      << "set xlabel 'lambda1 (1/s)'\nset ylabel 'kD (m/s)'\n";
    std::vector<std::pair<std::string, std::string>> data;
    for (int m = 0; m < 2; ++m) {
      for (std::size_t p = 0; p < np; ++p) {
        const StabilityMapRow& row = m == 0 ? rep.platforms[p].map_flow : rep.platforms[p].map_reset;
        const StabilityMap& map = row.map;
        std::string grid;
        for (std::size_t i = 0; i < map.radius.rows(); ++i) {
          for (std::size_t j = 0; j < map.radius.cols(); ++j)
            grid += G(map.lambda1()[i]) + " " + G(map.k_d()[j]) + " " + G(std::min(map.radius.At(i, j), 1.5)) +
                    "\n";
          grid += "\n";
        }
        const std::string name = "map_" + std::to_string(m) + "_" + std::to_string(p) + ".dat";
        const std::string point = "point_" + std::to_string(m) + "_" + std::to_string(p) + ".dat";
        data.emplace_back(name, grid);
        data.emplace_back(point, G(row.paper_lambda1) + " " + G(row.paper_k_d) + " 0\n");
        g << "set title " << Q(row.platform + (m == 0 ? ", between resets" : ", reset every sample"))
          << " noenhanced\n"
          << "set xrange [" << G(map.lambda1().front()) << ":" << G(map.lambda1().back()) << "]\n"
          << "set yrange [" << G(map.k_d().front()) << ":" << G(map.k_d().back()) << "]\n"
          << "splot " << D(name) << " u 1:2:3 with pm3d nocontour notitle, " << D(name)
          << " u 1:2:3 with lines nosurface lc rgb 'black' lw 2 title '|z| = 1', " << D(point)
          << " u 1:2:3 with points pt 7 ps 1.4 lc rgb '#00b000' nocontour title 'study gains'\n";
      }
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), static_cast<int>(420 * np + 120), 800, data};
    figs.push_back(f);
  }

  // Helper for the sweeps of both controllers: one panel per metric, series
  // per (platform, controller), x = value or its index (categorical).
  auto sweep_figure = [&](ControllerPair<Sweep> PlatformReproduction::*sweep, const std::string& id,
                          const std::string& title, const std::string& xlabel, bool log_x, bool categorical,
                          const std::vector<std::string>& metrics, const std::string& caption,
                          auto label_of) {
    const Sweep& first = (rep.platforms.front().*sweep).smc;  // every sweep has these values
    ReportFigure f;
    f.id = id;
    f.section = first.name;
    f.caption = caption;
    std::vector<std::pair<std::string, std::string>> data;
    const std::size_t nv = first.points.size();
    std::ostringstream g;
    // Fixed margins with the legend at the right, outside the panels, so the
    // panels keep the same size.
    g << "set multiplot layout 1," << metrics.size() << " title " << Q(title)
      << " noenhanced margins 0.07,0.80,0.12,0.9 spacing 0.1\n"
      << "set grid\nset key at screen 0.81,0.88 left top vertical Left reverse noenhanced font ',9'\n"
      << "set logscale y\n"
      << "set xlabel " << Q(xlabel) << " noenhanced\n";
    if (log_x) g << "set logscale x\n";
    if (categorical) {
      g << "set xrange [-0.3:" << G(static_cast<double>(nv) - 0.7) << "]\nset xtics (";
      for (std::size_t v = 0; v < nv; ++v)
        g << (v ? ", " : "") << Q(label_of(first.points[v].value)) << " " << v;
      g << ")\n";
    }
    for (std::size_t p = 0; p < np; ++p)
      for (int c = 0; c < 2; ++c) {
        const ControllerPair<Sweep>& both = rep.platforms[p].*sweep;
        const Sweep& series = c == 0 ? both.smc : both.smc_clegg;
        std::string text = "# x IAE ISE TVu TVu_D max_error (NaN: diverged)\n";
        for (std::size_t v = 0; v < nv; ++v) {
          const SweepPoint& pt = series.points[v];
          const bool ok = pt.run.status == RunStatus::kOk;
          const Metrics& m = pt.run.metrics;
          const double x = categorical ? static_cast<double>(v) : pt.value;
          text += G(x) + " " + (ok ? G(m.IAE) : "NaN") + " " + (ok ? G(m.ISE) : "NaN") + " " +
                  (ok ? G(m.TVu) : "NaN") + " " + (ok ? G(m.TVu_D) : "NaN") + " " +
                  (ok ? G(m.max_error) : "NaN") + "\n";
        }
        data.emplace_back("s_" + std::to_string(p) + "_" + std::to_string(c) + ".dat", text);
      }
    for (std::size_t k = 0; k < metrics.size(); ++k) {
      const int col = metrics[k] == "IAE" ? 2 : metrics[k] == "ISE" ? 3 : metrics[k] == "TVu" ? 4 : 5;
      g << "set ylabel " << Q(metrics[k]) << " noenhanced\n" << (k == 0 ? "set key\n" : "unset key\n")
        << "plot ";
      bool first = true;
      for (std::size_t p = 0; p < np; ++p)
        for (int c = 0; c < 2; ++c) {
          const std::string platform = ToString(rep.platforms[p].platform);
          g << (first ? "" : ", ") << D("s_" + std::to_string(p) + "_" + std::to_string(c) + ".dat")
            << " u 1:" << col << " w lp lw 1.5 pt " << (c == 0 ? 7 : 5) << " dt " << (c == 0 ? 1 : 2)
            << " lc rgb '" << PlatformColor(platform) << "' t "
            << Q(platform + " " + (c == 0 ? smc_name : clegg_name));
          first = false;
        }
      g << "\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), static_cast<int>(430 * metrics.size() + 260), 520, data};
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
        text += G(pt.value) + " " + (ok ? G(m.IAE / ref.IAE) : "NaN") + " " +
                (ok ? G(m.TVu / ref.TVu) : "NaN") + " " + (ok ? G(m.TVu_D / ref.TVu_D) : "NaN") + "\n";
      }
      data.emplace_back("k_" + std::to_string(p) + ".dat", text);
    }
    std::ostringstream g;
    g << "set multiplot layout 1,3 title 'K_Cl sweep: metric relative to SMC (K_Cl = 0)' noenhanced\n"
      << "set grid\nset key top left noenhanced font ',9'\nset xlabel 'K_Cl' noenhanced\nset xrange [0:1]\n";
    const char* names[] = {"IAE", "TVu", "TVu_D"};
    for (int k = 0; k < 3; ++k) {
      g << "set ylabel " << Q(std::string(names[k]) + " / SMC") << " noenhanced\n"
        << (k == 0 ? "set key\n" : "unset key\n") << "plot 1 w l lc rgb 'gray' dt 3 notitle";
      for (std::size_t p = 0; p < np; ++p) {
        const std::string platform = ToString(rep.platforms[p].platform);
        g << ", " << D("k_" + std::to_string(p) + ".dat") << " u 1:" << k + 2 << " w lp lw 1.5 pt 7 lc rgb '"
          << PlatformColor(platform) << "' t " << Q(platform);
      }
      g << "\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), 1300, 480, data};
    figs.push_back(f);
  }

  auto plain = [](double v) { return G(v); };
  sweep_figure(&PlatformReproduction::sample_time, "sample_time_sweep", "Sample-time sweep (discretisation)", "Ts (s)", true,
               false, {"IAE", "TVu"},
               "Sample-time sweep: IAE and TVu against Ts for both controllers on each platform "
               "(solid: " + smc_name + ", dashed: " + clegg_name + "; a missing point is a diverged run). "
               "The filter window stays W samples.",
               plain);
  sweep_figure(&PlatformReproduction::noise, "noise_sweep", "Measurement noise on h_ee", "position noise std (m)", false, true,
               {"IAE", "TVu"},
               "Measurement noise: IAE (of the true error) and TVu against the standard deviation of the "
               "Gaussian noise on the measured end-effector position (seed " +
                   std::to_string(rep.study.scenario.noise.seed) + ").",
               plain);
  sweep_figure(&PlatformReproduction::saturation, "saturation_sweep", "Input saturation", "limit level (m/s, rad/s)", false, true,
               {"IAE", "TVu"},
               "Input saturation: |U_i| <= level x base_i on every input; 'none' is the unsaturated loop.",
               [](double v) { return v > 0 ? G(v) : std::string("none"); });

  for (const MonteCarloResult& mc : rep.monte_carlo) {
    ReportFigure f;
    f.id = "monte_carlo_" + mc.platform;
    f.section = "monte_carlo";
    const std::string share = "SMC+Clegg better in " + Fixed(100 * mc.share_clegg_better_IAE, 0) +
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
      text += G(d.smc.metrics.IAE) + " " + G(d.smc_clegg.metrics.IAE) + " " + G(d.smc.metrics.TVu) + " " +
              G(d.smc_clegg.metrics.TVu) + "\n";
    }
    std::ostringstream g;
    g << "set multiplot layout 1,2 title " << Q("Monte-Carlo over B, platform " + mc.platform + ": " + share)
      << " noenhanced\nset grid\nset key top left noenhanced\nset size ratio -1\n";
    const char* names[] = {"IAE", "TVu"};
    for (int k = 0; k < 2; ++k) {
      g << "set xlabel " << Q(std::string(names[k]) + " " + smc_name) << " noenhanced\n"
        << "set ylabel " << Q(std::string(names[k]) + " " + clegg_name) << " noenhanced\n"
        << "set autoscale xy\n"
        << "stats " << D("mc.dat") << " u " << 2 * k + 1 << ":" << 2 * k + 2 << " nooutput\n"
        << "lo = (STATS_min_x < STATS_min_y ? STATS_min_x : STATS_min_y)\n"
        << "hi = (STATS_max_x > STATS_max_y ? STATS_max_x : STATS_max_y)\n"
        << "pad = (hi - lo) * 0.05 + 1e-12\nset xrange [lo - pad : hi + pad]\nset yrange [lo - pad : hi + pad]\n"
        << "plot x w l lc rgb 'gray' dt 2 t 'equal', " << D("mc.dat") << " u " << 2 * k + 1 << ":" << 2 * k + 2
        << " w p pt 7 ps 0.6 lc rgb '" << PlatformColor(mc.platform) << "' t 'draws'\n";
    }
    g << "unset multiplot\n";
    f.figure = {fdir + f.id, g.str(), 1100, 560, {{"mc.dat", text}}};
    figs.push_back(f);
  }
  // DrawFigure runs a body once per terminal; `reset` (which keeps the
  // `datadir` variable) makes the second pass start from the same state.
  for (ReportFigure& f : figs) f.figure.body = "reset\n" + f.figure.body;
  return figs;
}

}  // namespace cleggtune
