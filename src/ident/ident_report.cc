// What `excite` and `identify` write: the CSV log, summary.json,
// identified.yaml, report.md, config.yaml and the fit figure.
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cleggtune/ident/ident_study.h"

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/gnuplot.h"
#include "config/yaml_reader.h"
#include "ident/identify_study_keys.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune {
namespace {

using nlohmann::json;
using yaml::FormatNumber;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Array(const std::array<double, 6>& a) {
  json j = json::array();
  for (double v : a) j.push_back(Number(v));
  return j;
}

std::string YamlList(const std::array<double, 6>& a) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) s += (i ? ", " : "") + FormatNumber(a[i]);
  return s + "]";
}

std::string Sig(double v, int digits = 6) {
  if (!std::isfinite(v)) return "—";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

std::string Today() {
  const std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d", std::gmtime(&now));
  return buffer;
}

json CurveJson(const CorrelationCurve& c) {
  return {{"name", c.name}, {"lags", c.lags}, {"r", c.r}, {"bound", c.bound}, {"outside", c.outside},
          {"statistic", c.statistic}, {"limit", c.limit}, {"pass", c.pass}};
}

json ResidualJson(const ResidualAnalysis& a) {
  json j = {{"computed", a.computed}, {"samples", a.samples}, {"max_lag", a.max_lag},
            {"sample_interval", a.sample_interval}, {"confidence", kResidualConfidence},
            {"white", a.white}, {"independent", a.independent}, {"verdict", a.verdict}};
  if (a.computed) {
    j["autocorrelation"] = {CurveJson(a.autocorrelation[0]), CurveJson(a.autocorrelation[1])};
    j["cross_correlation"] = json::array();
    for (int y = 0; y < 2; ++y)
      for (int u = 0; u < 2; ++u) j["cross_correlation"].push_back(CurveJson(a.cross[y][u]));
  }
  return j;
}

}  // namespace

// ---- excite ----------------------------------------------------------------

std::string ExciteLogCsv(const ExciteStudy& study, const ExcitationResult& r) {
  const ExcitationConfig& c = study.excitation;
  std::ostringstream b, seeds, noise;
  b << "B = " << YamlList(c.B) << " (B1..B6 of eq. 9, docs/model.md)";
  seeds << "excitation: u_ref " << ToString(c.u_ref.type) << ", omega_ref " << ToString(c.omega_ref.type)
        << ", sample_time " << FormatNumber(c.sample_time) << " s, jitter " << FormatNumber(c.jitter)
        << " s, seed " << c.seed << ", RK4 with " << c.substeps << " substeps per sample";
  noise << "noise std: u " << FormatNumber(r.u_noise_std) << " m/s, omega " << FormatNumber(r.omega_noise_std)
        << " rad/s, seed " << c.noise_seed << ", outliers " << r.outliers;
  const std::vector<std::string> comments = {
      "cleggtune " CLEGGTUNE_VERSION " excite, study " + study.name +
          (study.path.empty() ? "" : " (" + study.path + ")"),
      b.str(), seeds.str(), noise.str(),
      "columns: t (s), u_ref (m/s), omega_ref (rad/s), u (m/s), omega (rad/s); inputs held between samples"};
  return FormatPlatformLog(r.log, study.columns, study.precision, comments);
}

std::string ExciteJson(const ExciteStudy& study, const ExcitationResult& r, const std::string& output,
                       double wall_ms) {
  json j;
  j["study"] = study.name;
  j["output"] = output;
  j["samples"] = r.log.size();
  j["duration"] = study.excitation.duration;
  j["sample_time"] = study.excitation.sample_time;
  j["jitter"] = study.excitation.jitter;
  j["B"] = Array(study.excitation.B);
  j["noise_std"] = {{"u", r.u_noise_std}, {"omega", r.omega_noise_std}};
  j["outliers"] = r.outliers;
  j["wall_ms"] = wall_ms;
  return j.dump(2) + "\n";
}

// ---- identify --------------------------------------------------------------

std::string IdentifySummaryJson(const IdentifyStudy& study, const IdentificationResult& r, int indent,
                                const std::vector<PlatformLog>& read_logs) {
  json j;
  j["study"] = study.name;
  j["B"] = Array(r.B);
  j["std"] = Array(r.std_error);
  json ci = json::array();
  for (int i = 0; i < 6; ++i) {
    if (std::isfinite(r.ci95[i][0]) && std::isfinite(r.ci95[i][1])) ci.push_back({r.ci95[i][0], r.ci95[i][1]});
    else ci.push_back(nullptr);
  }
  j["ci95"] = ci;
  j["identifiable"] = r.identifiable;
  j["fit_percent"] = {{"u", Number(r.fit_u)}, {"omega", Number(r.fit_omega)}};
  j["fit_on"] = r.fit_on_validation ? "validation" : "estimation";
  j["equation_error_B"] = Array(r.equation_error.B);
  j["termination"] = r.termination;
  j["wall_ms"] = r.wall_ms;
  j["usable"] = r.usable;
  j["unusable_reasons"] = r.unusable_reasons;
  j["min_fit_percent"] = study.options.min_fit_percent;
  j["residual_analysis"] = ResidualJson(r.residual_analysis);

  j["parameters"] = json::array();
  for (int i = 0; i < 6; ++i) {
    json p = {{"name", kParameterNames[i]},     {"estimate", Number(r.B[i])},
              {"std", Number(r.std_error[i])},  {"ci95", ci[i]},
              {"identifiable", r.identifiable[i]}, {"fixed", r.fixed[i]},
              {"at_bound", r.at_bound[i]},      {"start", Number(r.start[i])},
              {"equation_error", Number(r.equation_error.B[i])}};
    if (study.reference_B) {
      p["reference"] = (*study.reference_B)[i];
      p["error_percent"] = Number(100.0 * (r.B[i] - (*study.reference_B)[i]) / std::abs((*study.reference_B)[i]));
    }
    j["parameters"].push_back(p);
  }
  json corr = json::array();
  for (int i = 0; i < 6; ++i) {
    json row = json::array();
    for (int k = 0; k < 6; ++k) row.push_back(Number(r.correlation[i][k]));
    corr.push_back(row);
  }
  j["correlation"] = corr;
  j["not_identifiable"] = r.not_identifiable;
  j["fixed"] = r.fixed;
  j["at_bound"] = r.at_bound;
  j["start"] = Array(r.start);
  j["start_from"] = r.start_from_equation_error ? "equation_error" : "initial";
  j["equation_error"] = {{"B", Array(r.equation_error.B)},
                         {"rows", r.equation_error.rows},
                         {"condition_u", Number(r.equation_error.condition_u)},
                         {"condition_omega", Number(r.equation_error.condition_omega)},
                         {"rms_residual_u", r.equation_error.rms_residual_u},
                         {"rms_residual_omega", r.equation_error.rms_residual_omega}};
  j["cost"] = r.final_cost;
  j["initial_cost"] = r.initial_cost;
  j["final_cost"] = r.final_cost;
  j["iterations"] = r.iterations;
  j["passes"] = r.passes;
  j["converged"] = r.converged;
  j["message"] = r.message;
  j["residuals"] = r.residuals;
  j["free_parameters"] = r.free_parameters;
  j["noise_sigma"] = {{"u", r.noise_sigma[0]}, {"omega", r.noise_sigma[1]}};
  j["weights"] = {{"u", r.weights[0]}, {"omega", r.weights[1]}};
  j["loss"] = {{"type", ToString(study.options.loss)},
               {"scale", {{"u", r.loss_scale[0]}, {"omega", r.loss_scale[1]}}}};
  j["covariance"] = {{"ok", r.covariance_ok},
                     {"message", r.covariance_message},
                     {"residual_variance", Number(r.residual_variance)},
                     {"interval", "estimate +- 1.96 std (normal, 95 %)"}};
  // The full 6 x 6 matrix (SI units squared; zero rows and columns for fixed
  // and unidentifiable parameters), null when it could not be computed.
  json matrix = nullptr;
  if (r.covariance_ok) {
    matrix = json::array();
    for (int i = 0; i < 6; ++i) {
      json row = json::array();
      for (int k = 0; k < 6; ++k) row.push_back(Number(r.covariance[i][k]));
      matrix.push_back(row);
    }
  }
  j["covariance"]["matrix"] = matrix;
  j["identifiability"] = {{"singular_values", r.singular_values},
                          {"condition_number", Number(r.condition_number)},
                          {"max_condition", study.options.max_condition},
                          {"not_identifiable", r.not_identifiable}};
  json logs = json::array();
  for (std::size_t l = 0; l < r.logs.size(); ++l) {
    const LogFit& f = r.logs[l];
    logs.push_back({{"path", l < study.logs.size() ? study.logs[l].path : f.source},
                    {"samples", f.samples},
                    {"estimation_samples", f.estimation_samples},
                    {"split_time", f.split_time},
                    {"x0", {f.x0[0], f.x0[1]}},
                    {"fit_percent", {{"u", Number(f.fit_u)}, {"omega", Number(f.fit_omega)}}}});
  }
  for (std::size_t l = 0; l < logs.size() && l < read_logs.size(); ++l) {
    const PlatformLog& log = read_logs[l];
    logs[l]["commands"] = log.command.size();
    logs[l]["time"] = {{"unit", ToString(log.time.unit)},
                       {"detected", log.time.detected},
                       {"reason", log.time.reason},
                       {"origin_s", log.time.origin_seconds},
                       {"epoch", log.time.epoch},
                       {"median_interval_s", log.time.median_interval},
                       {"stamps", log.time.stamps}};
    logs[l]["reading_notes"] = log.notes;
  }
  j["logs"] = logs;
  j["notes"] = r.notes;
  j["cleggtune_version"] = CLEGGTUNE_VERSION;
  j["config"] = internal::IdentifyConfigJson(study);  // from the study's key declarations
  return j.dump(indent) + "\n";
}

std::string IdentifiedYaml(const IdentifyStudy& study, const IdentificationResult& r) {
  std::ostringstream y;
  y << "# Platform parameters B1..B6 (eq. 9, docs/model.md) identified by `cleggtune identify`\n"
    << "# from study '" << study.name << "' on " << Today() << " (cleggtune " CLEGGTUNE_VERSION ").\n"
    << "# Use it in a study with `plant: path/to/identified.yaml` (or {include: ..., key: value}).\n";
  if (!r.not_identifiable.empty()) {
    y << "# WARNING: not identifiable from the logs: ";
    for (std::size_t i = 0; i < r.not_identifiable.size(); ++i) y << (i ? ", " : "") << r.not_identifiable[i];
    y << "; those values are arbitrary.\n";
  }
  if (!r.usable) {
    y << "# NOT USABLE: the fit failed the acceptance rule (identification.min_fit_percent,\n"
      << "# identifiability): ";
    for (std::size_t i = 0; i < r.unusable_reasons.size(); ++i) y << (i ? "; " : "") << r.unusable_reasons[i];
    y << ".\n# Studies refuse a plant file marked `usable: false`.\n";
  }
  y << "usable: " << (r.usable ? "true" : "false") << "\n";
  y << "plant:\n  B: " << YamlList(r.B) << "\n";
  y << "identification:\n"
    << "  study: " << yaml::QuoteString(study.name) << "\n"
    << "  std: [";
  for (int i = 0; i < 6; ++i) y << (i ? ", " : "") << (std::isfinite(r.std_error[i]) ? FormatNumber(r.std_error[i]) : "null");
  y << "]\n";
  // The full covariance (a robust tuning recipe's plant_uncertainty.from reads it).
  if (r.covariance_ok) {
    y << "  # Covariance of B1..B6 (row i, column j: cov(Bi, Bj), SI units squared): the output-error fit's,\n"
      << "  # scaled by the residual variance. Rows and columns of fixed parameters (known exactly) and of\n"
      << "  # parameters that are not identifiable (the data say nothing about them) are zero.\n"
      << "  covariance:\n";
    for (int i = 0; i < 6; ++i) {
      y << "    - [";
      for (int j = 0; j < 6; ++j) y << (j ? ", " : "") << FormatNumber(r.covariance[i][j]);
      y << "]\n";
    }
  } else {
    y << "  covariance: null  # not available: " << r.covariance_message << "\n";
  }
  y << "  identifiable: [";
  for (int i = 0; i < 6; ++i) y << (i ? ", " : "") << (r.identifiable[i] ? "true" : "false");
  y << "]\n  fit_percent: {u: " << (std::isfinite(r.fit_u) ? FormatNumber(r.fit_u) : "null")
    << ", omega: " << (std::isfinite(r.fit_omega) ? FormatNumber(r.fit_omega) : "null") << "}\n"
    << "  termination: " << r.termination << "\n"
    << "  logs:\n";
  for (const LogSource& s : study.logs) y << "    - " << yaml::QuoteString(s.path) << "\n";
  return y.str();
}

std::string IdentifyReport(const IdentifyStudy& study, const IdentificationResult& r,
                           const std::string& figure_note, const std::vector<PlatformLog>& read_logs) {
  std::ostringstream m;
  m << "# Platform identification: " << study.name << "\n\n"
    << "Parameters B1..B6 of the platform dynamics (eq. 9, docs/model.md), fitted by output error "
       "(simulated minus measured u and omega, Ceres) from an equation-error start.\n\n";
  m << "## Data\n\n| log | samples | estimation samples | validation from t = | fit u % | fit omega % |\n"
       "|---|---|---|---|---|---|\n";
  for (std::size_t l = 0; l < r.logs.size(); ++l) {
    const LogFit& f = r.logs[l];
    m << "| " << (l < study.logs.size() ? study.logs[l].path : f.source) << " | " << f.samples << " | "
      << f.estimation_samples << " | " << Sig(f.split_time) << " s | " << Sig(f.fit_u, 5) << " | "
      << Sig(f.fit_omega, 5) << " |\n";
  }
  m << "\nFit on the " << (r.fit_on_validation ? "validation" : "estimation")
    << " data, 100 (1 - ||y - yhat|| / ||y - mean(y)||): **u " << Sig(r.fit_u, 5) << " %, omega "
    << Sig(r.fit_omega, 5) << " %**.\n\n";
  if (!read_logs.empty()) {
    m << "Time stamps (all times below are seconds from each log's first command):\n\n";
    for (std::size_t l = 0; l < read_logs.size(); ++l) {
      const PlatformLog& log = read_logs[l];
      m << "- " << (l < study.logs.size() ? study.logs[l].path : log.source) << ": " << log.command.size()
        << " commands, " << log.size() << " measurements; unit " << ToString(log.time.unit)
        << (log.time.detected ? " (detected: " + log.time.reason + ")" : "") << "; first command at "
        << Sig(log.time.origin_seconds, 13) << " s" << (log.time.epoch ? " since the epoch" : "")
        << "; median measurement interval " << Sig(log.time.median_interval, 4) << " s";
      if (!log.time.stamps.empty()) m << "; " << log.time.stamps;
      for (const std::string& n : log.notes) m << "; " << n;
      m << "\n";
    }
    m << "\n";
  }
  m << "## Acceptance\n\n";
  if (r.usable) {
    m << "**Usable**: the validation fit of both outputs is at least min_fit_percent = "
      << Sig(study.options.min_fit_percent) << " % and most parameters are identifiable.\n\n";
  } else {
    m << "**NOT USABLE** (identified.yaml says `usable: false`, and studies refuse it as a plant):\n\n";
    for (const std::string& why : r.unusable_reasons) m << "- " << why << "\n";
    m << "\n";
  }
  m << "## Estimates\n\n| parameter | equation error (start) | estimate | std | 95 % interval |";
  if (study.reference_B) m << " reference | error % |";
  m << " identifiable |\n|---|---|---|---|---|";
  if (study.reference_B) m << "---|---|";
  m << "---|\n";
  for (int i = 0; i < 6; ++i) {
    m << "| " << kParameterNames[i] << " | " << Sig(r.equation_error.B[i]) << " | " << Sig(r.B[i], 8) << " | ";
    if (r.fixed[i]) m << "fixed | fixed |";
    else if (!r.identifiable[i]) m << "— | — (not identifiable) |";
    else if (!std::isfinite(r.ci95[i][0])) m << Sig(r.std_error[i], 3) << " | — (at a bound) |";
    else m << Sig(r.std_error[i], 3) << " | [" << Sig(r.ci95[i][0], 7) << ", " << Sig(r.ci95[i][1], 7) << "] |";
    if (study.reference_B) {
      const double ref = (*study.reference_B)[i];
      m << " " << Sig(ref) << " | " << Sig(100.0 * (r.B[i] - ref) / std::abs(ref), 3) << " |";
    }
    m << " " << (r.identifiable[i] ? "yes" : "**no**") << " |\n";
  }
  m << "\nIntervals: estimate ± 1.96 std; std from ceres::Covariance of the free parameters "
       "(B and the initial velocities of each log), scaled by the residual variance "
    << Sig(r.residual_variance, 4) << ".\n";
  if (!r.not_identifiable.empty()) {
    m << "\n**Not identifiable from these logs:** ";
    for (std::size_t i = 0; i < r.not_identifiable.size(); ++i) m << (i ? ", " : "") << r.not_identifiable[i];
    m << ". Their values are arbitrary and have no interval.\n";
  }
  m << "\n## Correlation\n\n|   |";
  for (int i = 0; i < 6; ++i) m << " " << kParameterNames[i] << " |";
  m << "\n|---|---|---|---|---|---|---|\n";
  for (int i = 0; i < 6; ++i) {
    m << "| " << kParameterNames[i] << " |";
    for (int k = 0; k < 6; ++k) m << " " << Sig(r.correlation[i][k], 3) << " |";
    m << "\n";
  }
  m << "\n## Solver\n\n"
    << "- loss: " << ToString(study.options.loss);
  if (study.options.loss != LossType::kNone)
    m << ", scale u " << Sig(r.loss_scale[0], 3) << " m/s, omega " << Sig(r.loss_scale[1], 3) << " rad/s";
  m << "\n- weights: u " << Sig(r.weights[0], 4) << ", omega " << Sig(r.weights[1], 4)
    << " (" << (study.options.weights ? "given" : "auto: 1 / robust noise scale") << ")\n"
    << "- noise std (robust, from the residuals): u " << Sig(r.noise_sigma[0], 3) << " m/s, omega "
    << Sig(r.noise_sigma[1], 3) << " rad/s\n"
    << "- Ceres: " << r.termination << " after " << r.iterations << " iterations (" << r.passes
    << " pass" << (r.passes > 1 ? "es" : "") << "), cost " << Sig(r.initial_cost, 4) << " -> "
    << Sig(r.final_cost, 6) << "; " << r.message << "\n"
    << "- identifiability: condition number of the column-scaled Jacobian " << Sig(r.condition_number, 4)
    << " (limit " << Sig(study.options.max_condition, 3) << ")\n"
    << "- residuals " << r.residuals << ", free parameters " << r.free_parameters << ", input hold "
    << ToString(study.options.input_hold) << ", RK4 step <= " << Sig(study.options.max_step) << " s\n"
    << "- wall time " << Sig(r.wall_ms, 4) << " ms\n";
  if (!r.notes.empty()) {
    m << "\n## Notes\n\n";
    for (const auto& n : r.notes) m << "- " << n << "\n";
  }
  m << "\n## Fit\n\n";
  if (figure_note.empty()) {
    m << "Measured (grey) and simulated (colour) velocities on the "
      << (r.fit_on_validation ? "validation" : "estimation")
      << " data, and the residuals, against the time from each log's first command:\n\n![fit](fit.svg)\n";
  } else {
    m << figure_note << "\n";
  }
  const ResidualAnalysis& a = r.residual_analysis;
  m << "\n## Residual analysis\n\n";
  if (!a.computed) {
    m << a.verdict << ".\n";
  } else {
    m << "Residuals e = measured - simulated on the " << (r.fit_on_validation ? "validation" : "estimation")
      << " data (" << a.samples << " samples, lags up to " << a.max_lag << " samples = "
      << Sig(a.max_lag * a.sample_interval, 3) << " s), as MATLAB's `resid` shows them: a right model leaves "
         "white residuals that are independent of the inputs. Bounds are 99 %.\n\n"
      << "**Verdict: " << a.verdict << ".**\n\n"
      << "| correlation | test | value | 99 % limit | lags beyond the bound | result |\n|---|---|---|---|---|---|\n";
    for (const CorrelationCurve& c : a.autocorrelation) {
      m << "| autocorrelation of " << c.name << " | Q = N sum r(k)^2, k = 1.." << a.max_lag << " | " << Sig(c.statistic, 4)
        << " | " << Sig(c.limit, 4) << " (chi^2) | " << c.outside << " | " << (c.pass ? "white" : "**not white**")
        << " |\n";
    }
    for (const auto& row : a.cross) {
      for (const CorrelationCurve& c : row) {
        m << "| " << c.name << " | lags beyond +-" << Sig(c.bound, 3) << " | " << c.outside << " | "
          << Sig(c.limit, 2) << " | " << c.outside << " | " << (c.pass ? "independent" : "**correlated**") << " |\n";
      }
    }
    if (figure_note.empty()) m << "\n![residual correlations](resid.svg)\n";
  }
  return m.str();
}

namespace {

Figure FitFigure(const std::string& stem, const std::vector<PlatformLog>& logs, const IdentificationResult& r) {
  Figure f;
  f.stem = stem;
  f.width = 1000;
  f.height = 700;
  std::ostringstream data;
  data << std::setprecision(7);
  for (std::size_t l = 0; l < logs.size() && l < r.logs.size(); ++l) {
    const LogFit& fit = r.logs[l];
    const std::size_t from = r.fit_on_validation ? fit.estimation_samples : 0;
    if (l > 0) data << "\n";  // a blank line breaks the curves between logs
    for (std::size_t k = from; k < logs[l].size(); ++k) {
      data << logs[l].t[k] << ' ' << logs[l].u[k] << ' ' << fit.u_sim[k] << ' ' << logs[l].omega[k] << ' '
           << fit.omega_sim[k] << '\n';
    }
  }
  f.data.push_back({"fit.dat", data.str()});
  std::ostringstream b;
  const std::string part = r.fit_on_validation ? "validation" : "estimation";
  b << "set multiplot layout 2,2 title 'Platform identification: measured vs simulated (" << part << " data)'\n"
    << "set grid\nset key top right box opaque\nset xlabel 't (s from the first command)'\n"
    << "set ylabel 'u (m/s)'\n"
    << "plot datadir.'/fit.dat' using 1:2 with lines lw 0.6 lc rgb '#aaaaaa' title 'measured', "
       "'' using 1:3 with lines lw 1.5 lc rgb '#1f77b4' title 'simulated (fit "
    << Sig(r.fit_u, 4) << " %)'\n"
    << "set ylabel 'omega (rad/s)'\n"
    << "plot datadir.'/fit.dat' using 1:4 with lines lw 0.6 lc rgb '#aaaaaa' title 'measured', "
       "'' using 1:5 with lines lw 1.5 lc rgb '#d62728' title 'simulated (fit "
    << Sig(r.fit_omega, 4) << " %)'\n"
    << "set ylabel 'u residual (m/s)'\nunset key\n"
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

}  // namespace

std::size_t WriteExcite(const ExciteResult& result, const std::string& output) {
  const std::filesystem::path parent = std::filesystem::path(output).parent_path();
  if (!parent.empty()) EnsureDirectory(parent.string());
  const std::string csv = ExciteLogCsv(result.study, result.excitation);
  ThrowIfCancelled();  // a Ctrl-C while the log was formatted: the previous log stays
  WriteFileAtomic(output, csv);
  return csv.size();
}

std::vector<std::string> IdentifyOutputFiles() {
  return {"config.yaml", "identified.yaml", "report.md", "summary.json",
          "fit.svg",     "fit.png",         "resid.svg", "resid.png"};
}

std::vector<std::string> WriteIdentify(OutputDirectory& out, const IdentifyResult& identify) {
  const IdentifyStudy& study = identify.study;
  const std::vector<PlatformLog>& logs = identify.logs;
  const IdentificationResult& result = identify.identification;
  std::vector<std::string> notes;
  const std::string& directory = out.path();
  // One set: written into the staging area, moved into place together.
  OutputDirectory::Transaction run = out.Begin();
  std::string figure_note;
  if (!study.plots) {
    figure_note = "(figure disabled: `plots: false`)";
  } else if (!GnuplotAvailable()) {
    figure_note = "(figure skipped: gnuplot was not found on PATH)";
    notes.push_back("gnuplot not found: fit.svg / fit.png not written");
  } else {
    try {
      DrawFigure(FitFigure(run.StagedPath("fit"), logs, result));
      if (result.residual_analysis.computed) {
        DrawFigure(ResidualFigure(run.StagedPath("resid"), result.residual_analysis));
      }
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      figure_note = "(figure failed: gnuplot reported an error)";
      notes.push_back(std::string("fit figure not written: ") + e.what());
    }
  }
  // Log paths in config.yaml are relative to the final directory.
  run.Write("config.yaml", IdentifyStudyYaml(study, directory));
  run.Write("identified.yaml", IdentifiedYaml(study, result));
  run.Write("report.md", IdentifyReport(study, result, figure_note, logs));
  run.Write("summary.json", IdentifySummaryJson(study, result, 2, logs));
  ThrowIfCancelled();
  run.Commit();
  return notes;
}

}  // namespace cleggtune
