// The identify figures (ident/identify_figures.h).
#include "ident/identify_figures.h"

#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "ident/ident_text.h"

namespace cleggtune::internal {

Figure FitFigure(const std::string& stem, const std::vector<PlatformLog>& logs, const IdentificationResult& r) {
  Figure f;
  f.stem = stem;
  f.width = 1000;
  f.height = 900;
  std::ostringstream data, commands;
  data << std::setprecision(7);
  commands << std::setprecision(7);
  for (std::size_t l = 0; l < logs.size() && l < r.logs.size(); ++l) {
    const LogFit& fit = r.logs[l];
    const std::size_t from = r.fit_on_validation ? fit.estimation_samples : 0;
    if (l > 0) data << "\n";  // a blank line breaks the curves between logs
    for (std::size_t k = from; k < logs[l].size(); ++k) {
      data << logs[l].t[k] << ' ' << logs[l].u[k] << ' ' << fit.u_sim[k] << ' ' << logs[l].omega[k] << ' '
           << fit.omega_sim[k] << '\n';
    }
    // The commands over the same stretch (the one held at its start, then
    // every later one): what the platform was asked to do.
    if (from >= logs[l].size()) continue;
    const CommandSeries& c = logs[l].command;
    if (l > 0) commands << "\n";
    for (std::size_t k = c.size() ? HeldCommandIndex(c, logs[l].t[from]) : 0; k < c.size(); ++k)
      commands << c.t[k] << ' ' << c.u_ref[k] << ' ' << c.omega_ref[k] << '\n';
  }
  f.data.push_back({"fit.dat", data.str()});
  f.data.push_back({"commands.dat", commands.str()});
  std::ostringstream b;
  const std::string part = r.fit_on_validation ? "validation" : "estimation";
  // The measurement is drawn first, as a broad light band, and the
  // simulation over it as a thin dark line: at a 98 % fit the band shows on
  // both sides of the line instead of vanishing under it.
  b << "set multiplot layout 3,2 title 'Platform identification: measured vs simulated (" << part << " data)'\n"
    << "set grid\nset key top right box opaque\nset xlabel 't (s from the first command)'\n"
    << "set ylabel 'u (m/s)'\n"
    << "plot datadir.'/fit.dat' using 1:2 with lines lw 4 lc rgb '#f4a261' title 'measured', "
       "'' using 1:3 with lines lw 1.2 lc rgb '#08306b' title 'simulated (fit "
    << Sig(r.fit_u, 4) << " %)'\n"
    << "set ylabel 'omega (rad/s)'\n"
    << "plot datadir.'/fit.dat' using 1:4 with lines lw 4 lc rgb '#f4a261' title 'measured', "
       "'' using 1:5 with lines lw 1.2 lc rgb '#67000d' title 'simulated (fit "
    << Sig(r.fit_omega, 4) << " %)'\n"
    << "set offsets 0, 0, graph 0.05, graph 0.05\n"  // a step to the extreme stays off the frame
    << "set ylabel 'u_r command (m/s)' noenhanced\nunset key\n"
    << "plot datadir.'/commands.dat' using 1:2 with steps lw 1.2 lc rgb '#2a9d8f'\n"
    << "set ylabel 'omega_r command (rad/s)' noenhanced\n"
    << "plot datadir.'/commands.dat' using 1:3 with steps lw 1.2 lc rgb '#2a9d8f'\n"
    << "set offsets 0, 0, 0, 0\n"
    << "set ylabel 'u residual (m/s)'\n"
    << "plot datadir.'/fit.dat' using 1:($3-$2) with lines lw 0.8 lc rgb '#1f77b4'\n"
    << "set ylabel 'omega residual (rad/s)'\n"
    << "plot datadir.'/fit.dat' using 1:($5-$4) with lines lw 0.8 lc rgb '#d62728'\n"
    << "unset multiplot\n";
  f.body = b.str();
  return f;
}

Figure ResidualFigure(const std::string& stem, const ResidualAnalysis& a) {
  Figure f;
  f.stem = stem;
  f.width = 1000;
  f.height = 900;
  const CorrelationCurve* curves[6] = {&a.autocorrelation[0], &a.autocorrelation[1], &a.cross[0][0],
                                       &a.cross[1][1], &a.cross[0][1], &a.cross[1][0]};
  std::ostringstream b;
  b << "set multiplot layout 3,2 title 'Residual analysis: correlations with 99 % bounds (lag = "
    << Sig(a.sample_interval * 1000, 3) << " ms per sample)'\n"
    << "set grid\nunset key\nset xlabel 'lag (samples)'\nset style fill solid 0.6\n";
  for (int i = 0; i < 6; ++i) {
    const CorrelationCurve& c = *curves[i];
    std::ostringstream data;
    data << std::setprecision(7);
    for (std::size_t k = 0; k < c.lags.size(); ++k) data << c.lags[k] << ' ' << c.r[k] << '\n';
    const std::string file = "resid" + std::to_string(i) + ".dat";
    f.data.push_back({file, data.str()});
    b << "set ylabel 'r'\n"
      << "set title '" << (i < 2 ? "autocorrelation of " : "cross-correlation ") << c.name
      << (c.pass ? "" : " (fails)") << "' noenhanced\n"
      << "plot datadir.'/" << file << "' using 1:2 with impulses lw 3 lc rgb '" << (c.pass ? "#1f77b4" : "#d62728")
      << "', " << c.bound << " with lines dt 2 lc rgb '#555555', " << -c.bound
      << " with lines dt 2 lc rgb '#555555'\n";
  }
  b << "unset multiplot\n";
  f.body = b.str();
  return f;
}

}  // namespace cleggtune::internal
