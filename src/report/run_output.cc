#include "cleggtune/report/run_output.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/report/simulation_figures.h"
#include "report/json_output.h"

namespace cleggtune {

nlohmann::json MetricsJson(const Metrics& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const MetricInfo& info : MetricCatalogue()) {
    if (info.whole)
      j[info.name] = static_cast<long>(m[info.id]);  // a count stays an integer in JSON
    else
      j[info.name] = m[info.id];
  }
  return j;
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
      "h_y",    "h_z",    "e_x",    "e_y",     "e_z",      "em_x",     "em_y",     "em_z",
      "s_x",    "s_y",    "s_z",
      "dbar_x", "dbar_y", "dbar_z", "U_u",     "U_omega",  "U_dth1",   "U_dth2",   "U_dth3",
      "UD_u",   "UD_omega", "UD_dth1", "UD_dth2", "UD_dth3", "Uapp_u", "Uapp_omega", "Uapp_dth1",
      "Uapp_dth2", "Uapp_dth3", "x",  "y",     "psi",      "u",        "omega",    "theta1",
      "theta2", "theta3", "resets", "damped", "norm_U", "norm_UD", "norm_e"};
  return columns;
}

void FormatRunLogCsv(const RunResult& result, const std::function<void(const std::string&)>& sink) {
  std::string out;
  const auto& cols = RunLogColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    out += cols[i];
    out += i + 1 < cols.size() ? ',' : '\n';
  }
  if (!result.log) {
    sink(out);
    return;
  }
  const RunLog& log = *result.log;
  // Every number round-trip exact (the fewest digits that read back to the
  // same double): the runtime's replay (tests/runtime) feeds a log's q, hd,
  // hd_dot (and em) to the C API and compares its commands with U bit for bit.
  auto put = [&](double v) {
    AppendShortest(out, v);
    out += ',';
  };
  // In chunks of ~1 MB, so that a long run's log is never held as one string.
  constexpr std::size_t kChunk = 1 << 20;
  for (std::size_t k = 0; k < log.t.size(); ++k) {
    put(log.t[k]);
    const TaskVector& em = k < log.e_measured.size() ? log.e_measured[k] : log.e[k];
    for (const TaskVector* v : {&log.hd[k], &log.hd_dot[k], &log.h[k], &log.e[k], &em, &log.s[k],
                                &log.dbar[k]})
      for (int i = 0; i < 3; ++i) put((*v)[i]);
    for (const Input* v : {&log.U[k], &log.U_D[k], &log.U_applied[k]})
      for (int i = 0; i < 5; ++i) put((*v)[i]);
    for (int i = 0; i < kStateSize; ++i) put(log.q[k][i]);
    put(log.resets[k]);
    put(log.damped[k]);
    put(log.U[k].norm());
    put(log.U_D[k].norm());
    AppendShortest(out, log.e[k].norm());
    out += '\n';
    if (out.size() >= kChunk) {
      sink(out);
      out.clear();
    }
  }
  if (!out.empty()) sink(out);
}

std::string RunLogCsv(const RunResult& result) {
  std::string out;
  FormatRunLogCsv(result, [&out](const std::string& chunk) { out += chunk; });
  return out;
}

std::string SimulationJson(const std::string& study, const std::vector<RunResult>& runs,
                           int indent) {
  nlohmann::json j = {{"study", study}, {"runs", nlohmann::json::array()}};
  for (const auto& r : runs) j["runs"].push_back(RunResultJson(r));
  return j.dump(indent) + "\n";
}

std::string SettleWarning(const RunResult& run, const RunEvidence& ev, const SettleCriterion& criterion) {
  if (!ev.available || ev.tracks) return "";
  if (run.status != RunStatus::kOk)
    return run.controller + " does not settle: the run ended " + ToString(run.status) + " at t = " +
           Fixed(run.stop_time, 2) + " s" + (run.message.empty() ? "" : " (" + run.message + ")");
  std::string w = run.controller + " does not settle: max ||e|| over the last " +
                  Significant(criterion.tail_window, 3) + " s is " + Significant(ev.tail_max_error, 3) +
                  " m (bound " + Significant(criterion.tracking_bound, 3) + " m)";
  if (ev.dominant_hz > 0)
    w += ", strongest oscillation " + Significant(ev.dominant_amplitude, 3) + " m at " +
         Significant(ev.dominant_hz, 3) + " Hz";
  return w;
}

std::string SimulationJson(const SimulationResult& result, int indent) {
  nlohmann::json j = {{"study", result.study.scenario.name}, {"runs", nlohmann::json::array()}};
  for (std::size_t i = 0; i < result.runs.size(); ++i) {
    nlohmann::json r = RunResultJson(result.runs[i]);
    if (i < result.evidence.size() && result.evidence[i].available) {
      const RunEvidence& ev = result.evidence[i];
      r["settles"] = ev.tracks;
      r["tail_max_error"] = ev.tail_max_error;
      if (!ev.tracks) r["warning"] = SettleWarning(result.runs[i], ev, result.settle);
    }
    j["runs"].push_back(std::move(r));
  }
  j["settle"] = {{"tail_window", result.settle.tail_window}, {"tracking_bound", result.settle.tracking_bound}};
  return j.dump(indent) + "\n";
}

std::string SimulationTable(const SimulationResult& result) {
  std::vector<RunResult> runs = result.runs;
  std::string table = SimulationTable(runs);
  // Mark the runs that ended ok without settling, in the status column.
  std::istringstream in(table);
  std::string line, out;
  std::getline(in, line);
  out += line + "\n";
  for (std::size_t i = 0; std::getline(in, line); ++i) {
    if (i < result.evidence.size() && result.evidence[i].available && !result.evidence[i].tracks &&
        runs[i].status == RunStatus::kOk) {
      const std::size_t at = line.rfind("  ok");
      if (at != std::string::npos) line.insert(at + 4, ", does not settle");
    }
    out += line + "\n";
  }
  return out;
}

std::string SimulationTable(const std::vector<RunResult>& runs) {
  std::ostringstream os;
  os << std::left << std::setw(14) << "controller" << std::right;
  for (const MetricInfo& info : MetricCatalogue()) os << std::setw(info.width) << info.name;
  os << "  status\n";
  for (const auto& r : runs) {
    const Metrics& m = r.metrics;
    os << std::left << std::setw(14) << r.controller << std::right;
    for (const MetricInfo& info : MetricCatalogue()) {
      const std::string cell = info.whole ? std::to_string(static_cast<long>(m[info.id])) : Fixed(m[info.id], info.decimals);
      os << std::setw(info.width) << cell;
    }
    os << "  " << ToString(r.status);
    if (r.status != RunStatus::kOk)
      os << " at t = " << Fixed(r.stop_time, 2) << " s (" << r.message << ")";
    if (r.damped_samples > 0) os << " [" << r.damped_samples << " damped samples]";
    os << "\n";
  }
  return os.str();
}


}  // namespace cleggtune

namespace cleggtune {

std::vector<std::string> SimulationFileNames(const StudyConfig& study, const SimulationWriteOptions& options) {
  std::vector<std::string> names = {"config.yaml", "metrics.json"};
  for (const ControllerConfig& c : study.controllers) names.push_back(SafeFileName(c.name) + ".csv");
  if (options.figures) {
    for (const std::string& f : SimulationFigureNames()) {
      names.push_back("figures/" + f + ".svg");
      names.push_back("figures/" + f + ".png");
    }
  }
  return names;
}

void WriteSimulation(const SimulationResult& result, OutputDirectory& dir, const SimulationWriteOptions& options) {
  OutputDirectory::Transaction run = dir.Begin();
  for (const RunResult& r : result.runs) {
    if (!r.log) continue;
    const std::string path = run.StagedPath(SafeFileName(r.controller) + ".csv");
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
    bool ok = true;
    FormatRunLogCsv(r, [&](const std::string& chunk) {
      ok = ok && std::fwrite(chunk.data(), 1, chunk.size(), file) == chunk.size();
      ThrowIfCancelled();
    });
    ok = (std::fflush(file) == 0) && ok;
    ok = (::fsync(::fileno(file)) == 0) && ok;
    ok = (std::fclose(file) == 0) && ok;
    if (!ok) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  }
  if (options.figures) {
    // Drawn into the staging area: they appear with the logs at Commit.
    run.StagedPath("figures/");
    for (const Figure& f : SimulationFigures(result, run.StagedPath("figures"))) {
      DrawFigure(f);
      ThrowIfCancelled();
    }
  }
  run.Write("config.yaml", ToYaml(result.study));
  run.Write("metrics.json", SimulationJson(result));
  ThrowIfCancelled();
  run.Commit();
}

}  // namespace cleggtune
