// What `excite` writes: the CSV log with its comments, and the JSON summary
// `excite --json` prints.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/ident/ident_study.h"
#include "schema/yaml_reader.h"
#include "ident/ident_text.h"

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

}  // namespace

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

std::size_t WriteExcite(const ExciteResult& result, const std::string& output) {
  const std::filesystem::path parent = std::filesystem::path(output).parent_path();
  if (!parent.empty()) EnsureDirectory(parent.string());
  const std::string csv = ExciteLogCsv(result.study, result.excitation);
  ThrowIfCancelled();  // a Ctrl-C while the log was formatted: the previous log stays
  WriteFileAtomic(output, csv);
  return csv.size();
}

}  // namespace cleggtune
