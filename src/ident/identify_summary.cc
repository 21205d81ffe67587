// The machine-readable identify outputs: summary.json (also what `identify
// --json` prints; its `config` from the study's key declarations) and
// identified.yaml (the plant block a study includes, with its uncertainty).
#include <cmath>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cleggtune/ident/ident_study.h"
#include "schema/yaml_reader.h"
#include "ident/ident_text.h"
#include "ident/identify_study_keys.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune {
namespace {

using internal::Array;
using internal::Number;
using internal::Sig;
using internal::YamlList;
using nlohmann::json;
using yaml::FormatNumber;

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
            {"white", a.white}, {"independent", a.independent}, {"independent_joint", a.independent_joint},
            {"verdict", a.verdict}};
  if (a.computed) {
    j["autocorrelation"] = {CurveJson(a.autocorrelation[0]), CurveJson(a.autocorrelation[1])};
    j["cross_correlation"] = json::array();
    for (int y = 0; y < 2; ++y) {
      for (int u = 0; u < 2; ++u) {
        json c = CurveJson(a.cross[y][u]);
        c["joint_statistic"] = a.cross[y][u].joint_statistic;
        c["joint_dof"] = a.cross[y][u].joint_dof;
        c["joint_limit"] = a.cross[y][u].joint_limit;
        c["joint_pass"] = a.cross[y][u].joint_pass;
        j["cross_correlation"].push_back(c);
      }
    }
  }
  return j;
}

}  // namespace

std::string IdentifySummaryJson(const IdentifyStudy& study, const IdentificationResult& r, int indent,
                                const std::vector<PlatformLog>& read_logs) {
  json j;
  j["study"] = study.name;
  j["B"] = Array(r.B);
  j["std"] = Array(r.std_error);
  // An unusable fit's std, intervals and covariance mean nothing: null (and
  // covariance.interval says why).
  const bool determined = r.IntervalsDetermined();
  if (!determined) j["std"] = std::vector<std::nullptr_t>(6, nullptr);
  json ci = json::array();
  for (int i = 0; i < 6; ++i) {
    if (determined && std::isfinite(r.ci95[i][0]) && std::isfinite(r.ci95[i][1]))
      ci.push_back({r.ci95[i][0], r.ci95[i][1]});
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
              {"std", determined ? Number(r.std_error[i]) : json(nullptr)},  {"ci95", ci[i]},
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
                     {"interval", determined ? "estimate +- 1.96 std (normal, 95 %)" : kIntervalsNotDetermined}};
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
  // With an estimated input delay, the joint 7 x 7 covariance of (B1..B6, d).
  const IdentificationResult::InputDelay& d = r.input_delay;
  const bool joint = r.covariance_ok && d.estimated && d.covariance_ok;
  if (joint) {
    for (int i = 0; i < 6; ++i) matrix[static_cast<std::size_t>(i)].push_back(Number(d.covariance_B[i]));
    json last = json::array();
    for (int k = 0; k < 6; ++k) last.push_back(Number(d.covariance_B[k]));
    last.push_back(Number(d.variance));
    matrix.push_back(last);
  }
  j["covariance"]["matrix"] = determined ? matrix : json(nullptr);
  j["covariance"]["parameters"] = joint ? json{"B1", "B2", "B3", "B4", "B5", "B6", "input_delay"}
                                        : json{"B1", "B2", "B3", "B4", "B5", "B6"};
  json delay = {{"estimated", d.estimated},
                {"value", d.value},
                {"std", determined ? Number(d.std_error) : json(nullptr)},
                {"ci95", determined && std::isfinite(d.ci95[0]) && std::isfinite(d.ci95[1]) ? json{d.ci95[0], d.ci95[1]}
                                                                                            : json(nullptr)},
                {"at_bound", d.at_bound}};
  if (d.estimated) {
    delay["bounds"] = {study.options.input_delay_bounds[0], study.options.input_delay_bounds[1]};
    json corr = json::array();
    for (int i = 0; i < 6; ++i) corr.push_back(Number(d.correlation[i]));
    delay["correlation_B"] = corr;
    delay["profile"] = {{"step", d.grid_step}, {"d", d.grid}, {"cost", json::array()}};
    for (double c : d.grid_cost) delay["profile"]["cost"].push_back(Number(c));
    delay["fits"] = d.fits;
    delay["search_ms"] = d.search_ms;
  }
  j["input_delay"] = delay;
  j["measurement_noise"] = {{"u_std", r.residual_std[0]},
                            {"omega_std", r.residual_std[1]},
                            {"u_sigma_robust", r.noise_sigma[0]},
                            {"omega_sigma_robust", r.noise_sigma[1]}};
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
      << "# identifiability, residuals independent of the inputs): ";
    for (std::size_t i = 0; i < r.unusable_reasons.size(); ++i) y << (i ? "; " : "") << r.unusable_reasons[i];
    y << ".\n# Studies refuse a plant file marked `usable: false`.\n";
  }
  y << "usable: " << (r.usable ? "true" : "false") << "\n";
  y << "plant:\n  B: " << YamlList(r.B) << "\n";
  // The delay the model was fitted with (estimated or fixed): a study that
  // includes this plant simulates it.
  y << "  input_delay: " << FormatNumber(r.input_delay.value) << "  # s, "
    << (r.input_delay.estimated ? "estimated" : "fixed (identification.input_delay)") << "\n";
  const bool determined = r.IntervalsDetermined();
  y << "identification:\n"
    << "  study: " << yaml::QuoteString(study.name) << "\n"
    << "  std: [";
  for (int i = 0; i < 6; ++i)
    y << (i ? ", " : "") << (determined && std::isfinite(r.std_error[i]) ? FormatNumber(r.std_error[i]) : "null");
  y << "]" << (determined ? "" : std::string("  # ") + kIntervalsNotDetermined) << "\n";
  const IdentificationResult::InputDelay& d = r.input_delay;
  if (d.estimated) {
    y << "  input_delay: {std: " << (determined && std::isfinite(d.std_error) ? FormatNumber(d.std_error) : "null")
      << ", ci95: ";
    if (determined && std::isfinite(d.ci95[0]) && std::isfinite(d.ci95[1]))
      y << "[" << FormatNumber(d.ci95[0]) << ", " << FormatNumber(d.ci95[1]) << "]";
    else
      y << "null";
    y << ", at_bound: " << (d.at_bound ? "true" : "false") << "}\n";
  }
  // Information: the closed loop's measurement noise is the study's
  // noise.position_std (docs/identification.md), not these velocity figures.
  y << "  # std of the u and omega residuals (m/s, rad/s; sigma_robust: 1.4826 MAD, outliers aside): the\n"
    << "  # odometry's velocity noise, for information; the closed loop's measurement noise is the study's\n"
    << "  # noise.position_std (docs/identification.md)\n"
    << "  measurement_noise: {u_std: " << FormatNumber(r.residual_std[0]) << ", omega_std: "
    << FormatNumber(r.residual_std[1]) << ", u_sigma_robust: " << FormatNumber(r.noise_sigma[0])
    << ", omega_sigma_robust: " << FormatNumber(r.noise_sigma[1]) << "}\n";
  // The full covariance (a robust tuning recipe's plant_uncertainty.from reads it).
  const bool joint = r.covariance_ok && d.estimated && d.covariance_ok;
  if (!determined) {
    y << "  covariance: null  # " << kIntervalsNotDetermined << "\n";
  } else if (r.covariance_ok) {
    y << "  # Covariance of B1..B6" << (joint ? " and input_delay (7th row and column, s)" : "")
      << " (row i, column j: cov(Bi, Bj), SI units squared): the output-error fit's,\n"
      << "  # scaled by the residual variance. Rows and columns of fixed parameters (known exactly) and of\n"
      << "  # parameters that are not identifiable (the data say nothing about them) are zero.\n"
      << "  covariance:\n";
    for (int i = 0; i < 6; ++i) {
      y << "    - [";
      for (int j = 0; j < 6; ++j) y << (j ? ", " : "") << FormatNumber(r.covariance[i][j]);
      if (joint) y << ", " << FormatNumber(d.covariance_B[i]);
      y << "]\n";
    }
    if (joint) {
      y << "    - [";
      for (int j = 0; j < 6; ++j) y << FormatNumber(d.covariance_B[j]) << ", ";
      y << FormatNumber(d.variance) << "]\n";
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

}  // namespace cleggtune
