// The excite and identify workflows' pure steps (ident_study.h): the logs
// of a study read, the excitation simulated, the platform identified. The
// study files are read in ident/excite_study_keys.cc and
// ident/identify_study_keys.cc; the outputs are written in excite_output.cc,
// identify_summary.cc and ident_report.cc.
#include "cleggtune/ident/ident_study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/study/simulation_study.h"
#include "schema/yaml_reader.h"

namespace cleggtune {

std::vector<PlatformLog> ReadStudyLogs(const IdentifyStudy& study,
                                       const std::function<void(std::size_t, const LogReadProgress&)>& progress) {
  std::vector<PlatformLog> logs;
  for (std::size_t l = 0; l < study.logs.size(); ++l) {
    const LogSource& src = study.logs[l];
    LogProgressCallback report;
    if (progress) report = [&, l](const LogReadProgress& p) { progress(l, p); };
    logs.push_back(ReadLogSource(src, report));
  }
  return logs;
}

std::uint64_t EstimateExciteBytes(const ExciteStudy& study) {
  const ExcitationConfig& c = study.excitation;
  const double n = std::max(0.0, std::round(c.duration / c.sample_time));
  // A CSV row: t with at least 9 significant digits, four velocities with
  // `precision`; each with sign, point, exponent and delimiter (8 bytes).
  const double row_text = (std::max(study.precision, 9) + 8) + 4.0 * (study.precision + 8) + 1;
  const double bytes = n * (10.0 * sizeof(double) + row_text);
  return bytes >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
}

void CheckExciteMemory(const ExciteStudy& study, std::uint64_t limit) {
  const std::uint64_t need = EstimateExciteBytes(study);
  if (need <= limit) return;
  const auto gib = [](std::uint64_t b) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f GiB", static_cast<double>(b) / (1024.0 * 1024.0 * 1024.0));
    return std::string(text);
  };
  throw ConfigError(study.path, 0, "excitation.duration",
                    "an excitation log of " +
                        std::to_string(std::llround(study.excitation.duration / study.excitation.sample_time)) +
                        " samples needs about " + gib(need) + " of memory, more than the " + gib(limit) +
                        " allowed (half of this machine's memory); shorten the duration or lengthen sample_time");
}

ExciteResult RunExcite(const ExciteStudy& study) {
  CheckExciteMemory(study, LogMemoryLimit());
  ExciteResult result;
  result.study = study;
  try {
    result.excitation = GenerateExcitation(study.excitation);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(study.path, 0, "excitation", e.what());
  } catch (const Cancelled&) {
    throw;
  } catch (const std::runtime_error& e) {  // the simulation overflowed: B and the excitation do not fit
    throw ConfigError(study.path, 0, "plant.B", e.what());
  }
  return result;
}

IdentifyResult RunIdentify(const IdentifyStudy& study, std::vector<PlatformLog> logs,
                           const IdentificationCallback& progress) {
  IdentificationResult result;
  try {
    result = IdentifyPlatform(logs, study.options, progress);
  } catch (const IdentificationError& e) {
    throw ConfigError(study.path, 0, "identification", e.what());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(study.path, 0, "logs", e.what());
  }
  if (study.fail_if_unidentifiable && !result.not_identifiable.empty()) {
    std::string names;
    for (const auto& n : result.not_identifiable) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError(study.path, 0, "identification.fail_if_unidentifiable",
                      "not identifiable from these logs: " + names +
                          " (condition number " + yaml::FormatNumber(result.condition_number) +
                          "); nothing was written");
  }
  return IdentifyResult{study, std::move(logs), std::move(result)};
}

}  // namespace cleggtune
