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

}  // namespace cleggtune
