#include "cleggtune/report/run_output.h"

#include <cstdio>
#include <iomanip>
#include <sstream>

#include "common/json_output.h"

namespace cleggtune {

nlohmann::json MetricsJson(const Metrics& m) {
  return {{"IAE", m.IAE},     {"ISE", m.ISE},           {"TVu", m.TVu},
          {"TVu_D", m.TVu_D}, {"max_error", m.max_error}, {"resets", m.resets}};
}

nlohmann::json RunResultJson(const RunResult& r) {
  nlohmann::json j = {{"controller", r.controller}, {"status", ToString(r.status)}};
  j.update(MetricsJson(r.metrics));
  j["wall_ms"] = r.wall_ms;
  j["message"] = r.message;
  j["samples"] = r.samples;
  j["stop_time"] = r.stop_time;
  j["damped_samples"] = r.damped_samples;
  j["integrator"] = {{"steps", r.integrator.steps},
                     {"rhs_evals", r.integrator.rhs_evals},
                     {"error_test_failures", r.integrator.error_test_failures}};
  return j;
}

const std::vector<std::string>& RunLogColumns() {
  static const std::vector<std::string> columns{
      "t",      "hd_x",   "hd_y",   "hd_z",    "hd_dot_x", "hd_dot_y", "hd_dot_z", "h_x",
      "h_y",    "h_z",    "e_x",    "e_y",     "e_z",      "s_x",      "s_y",      "s_z",
      "dbar_x", "dbar_y", "dbar_z", "U_u",     "U_omega",  "U_dth1",   "U_dth2",   "U_dth3",
      "UD_u",   "UD_omega", "UD_dth1", "UD_dth2", "UD_dth3", "Uapp_u", "Uapp_omega", "Uapp_dth1",
      "Uapp_dth2", "Uapp_dth3", "x",  "y",     "psi",      "u",        "omega",    "theta1",
      "theta2", "theta3", "resets", "damped", "norm_U", "norm_UD", "norm_e"};
  return columns;
}

std::string RunLogCsv(const RunResult& result) {
  std::string out;
  const auto& cols = RunLogColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    out += cols[i];
    out += i + 1 < cols.size() ? ',' : '\n';
  }
  if (!result.log) return out;
  const RunLog& log = *result.log;
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.10g,", v);
    out += buf;
  };
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    put(log.t[k]);
    for (const TaskVector* v : {&log.hd[k], &log.hd_dot[k], &log.h[k], &log.e[k], &log.s[k],
                                &log.dbar[k]})
      for (int i = 0; i < 3; ++i) put((*v)[i]);
    for (const Input* v : {&log.U[k], &log.U_D[k], &log.U_applied[k]})
      for (int i = 0; i < 5; ++i) put((*v)[i]);
    for (int i = 0; i < kStateSize; ++i) put(log.q[k][i]);
    put(log.resets[k]);
    put(log.damped[k]);
    put(log.U[k].norm());
    put(log.U_D[k].norm());
    std::snprintf(buf, sizeof buf, "%.10g\n", log.e[k].norm());
    out += buf;
  }
  return out;
}

std::string SimulationJson(const std::string& study, const std::vector<RunResult>& runs,
                           int indent) {
  nlohmann::json j = {{"study", study}, {"runs", nlohmann::json::array()}};
  for (const auto& r : runs) j["runs"].push_back(RunResultJson(r));
  return j.dump(indent) + "\n";
}

std::string SimulationTable(const std::vector<RunResult>& runs) {
  std::ostringstream os;
  os << std::left << std::setw(14) << "controller" << std::right << std::setw(12) << "IAE"
     << std::setw(13) << "ISE" << std::setw(12) << "TVu" << std::setw(12) << "TVu_D"
     << std::setw(11) << "max_error" << std::setw(8) << "resets" << "  status\n";
  for (const auto& r : runs) {
    const Metrics& m = r.metrics;
    os << std::left << std::setw(14) << r.controller << std::right << std::fixed
       << std::setprecision(5) << std::setw(12) << m.IAE << " " << std::setw(12)
       << std::setprecision(7) << m.ISE << " " << std::setprecision(4) << std::setw(11) << m.TVu
       << " " << std::setw(11) << m.TVu_D << std::setprecision(5) << std::setw(11) << m.max_error
       << std::setw(8) << m.resets << "  " << ToString(r.status);
    if (r.status != RunStatus::kOk)
      os << " at t = " << std::setprecision(2) << r.stop_time << " s (" << r.message << ")";
    if (r.damped_samples > 0) os << " [" << r.damped_samples << " damped samples]";
    os << "\n";
  }
  return os.str();
}

std::string SafeFileName(const std::string& name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    s += ok ? c : '_';
  }
  return s.empty() ? "_" : s;
}

}  // namespace cleggtune
