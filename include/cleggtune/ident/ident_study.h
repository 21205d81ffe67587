// The two workflows of platform identification and their study files:
//
//   cleggtune excite   studies/excite_platform.yaml    -> a CSV log (known B)
//   cleggtune identify studies/identify_platform.yaml  -> results/<name>/
//
// Each has the shape of every workflow:
//   excite:   LoadExciteStudy -> RunExcite (pure) -> ExciteResult -> WriteExcite
//   identify: LoadIdentifyStudy + ReadStudyLogs (the input) -> RunIdentify
//             (pure) -> IdentifyResult -> WriteIdentify
// Loading and reading validate everything (unknown keys with "did you mean",
// ranges, every log's columns and cells) before anything is computed or
// written; bad input throws ConfigError naming the file, line and key. The
// Run functions neither read nor write files nor print; the text builders
// (ExciteLogCsv, IdentifySummaryJson, ...) return strings, and the Write
// functions write each file atomically.
#pragma once

#include <cstdint>

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/excitation.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/log_source.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

// ---- excite ----------------------------------------------------------------

struct ExciteStudy {
  std::string path;    // the study file ("" when parsed from text)
  std::string name = "excite";
  ExcitationConfig excitation;
  std::string output;  // the CSV to write, resolved against the study file
  LogColumns columns;  // header names to write
  int precision = 10;  // significant digits of the velocities in the CSV
};

ExciteStudy LoadExciteStudy(const std::string& path);
ExciteStudy ParseExciteStudy(const std::string& text, const std::string& file_label);
// The resolved study (every default written out) as YAML that
// LoadExciteStudy accepts again from `directory` (`output` is written
// relative to it).
std::string ExciteStudyYaml(const ExciteStudy& study, const std::string& directory);
// Every key of an excite study file (type, default, unit, range or choices,
// doc), for `cleggtune keys` and the docs.
std::vector<KeyDoc> ExciteKeysDoc();

// The log as CSV, with '#' comment lines recording the study, B, seeds and
// noise (ReadPlatformLog skips them).
std::string ExciteLogCsv(const ExciteStudy& study, const ExcitationResult& result);
// {"study", "output", "samples", "duration", "sample_time", "B", "noise_std":
// {"u", "omega"}, "outliers", "wall_ms"}
std::string ExciteJson(const ExciteStudy& study, const ExcitationResult& result,
                       const std::string& output, double wall_ms);

// The excite workflow's result: the study as run and the simulated log.
struct ExciteResult {
  ExciteStudy study;
  ExcitationResult excitation;
};

// GenerateExcitation with the study's configuration (no files, no printing).
// An excitation the simulation cannot follow (the state overflows: B and the
// inputs do not fit) or that GenerateExcitation refuses becomes ConfigError
// naming the study file.
// Before anything is allocated, the memory the log needs is estimated
// (EstimateExciteBytes) and checked against the limit `simulate --out`
// uses (half of this machine's memory, study/simulation_study.h).
ExciteResult RunExcite(const ExciteStudy& study);

// Bytes the excite workflow holds at its peak: the log's columns, the
// noise-free outputs and the work arrays (10 doubles a sample) and the CSV
// text (about 90 bytes a row at precision 10).
std::uint64_t EstimateExciteBytes(const ExciteStudy& study);
// Throws ConfigError(study file, "excitation.duration") when the estimate is
// above `limit` bytes, with both numbers.
void CheckExciteMemory(const ExciteStudy& study, std::uint64_t limit);

// Writes ExciteLogCsv atomically to `output` (the study's `output`, or the
// CLI's --out), creating its directory; returns the bytes written.
std::size_t WriteExcite(const ExciteResult& result, const std::string& output);

// ---- identify --------------------------------------------------------------

struct IdentifyStudy {
  std::string path;  // the study file
  std::string name = "identify";
  std::vector<LogSource> logs;
  IdentificationOptions options;
  // Known parameters (e.g. the B of a synthetic log), compared in the report.
  std::optional<std::array<double, 6>> reference_B;
  // true: parameters that are not identifiable make `identify` fail (exit 2,
  // nothing written) instead of being reported with null intervals.
  bool fail_if_unidentifiable = false;
  bool plots = true;
};

IdentifyStudy LoadIdentifyStudy(const std::string& path);
IdentifyStudy ParseIdentifyStudy(const std::string& text, const std::string& file_label);
// Every key of an identification study file: logs[] (each a path, or a map
// whose keys are those of the file's kind, ident/log_source.h) and
// identification.*.
std::vector<KeyDoc> IdentifyKeysDoc();

// Reads every log of the study with its kind's reader (ident/log_source.h;
// ConfigError on a bad file, column, cell, topic or field; Cancelled on
// Ctrl-C). `progress` gets (log index, bytes
// done / total) on long reads.
std::vector<PlatformLog> ReadStudyLogs(const IdentifyStudy& study,
                                       const std::function<void(std::size_t, const LogReadProgress&)>& progress = {});

// The identify workflow's result: the study as run, its logs as read (the
// figures draw them, summary.json reports their time bases) and the fit.
struct IdentifyResult {
  IdentifyStudy study;
  std::vector<PlatformLog> logs;
  IdentificationResult identification;
};

// IdentifyPlatform with the study's options on `logs` (ReadStudyLogs(study)),
// which the result keeps; no files, no printing. Bad input (too few samples,
// Ceres failure, and unidentifiable parameters with fail_if_unidentifiable)
// becomes ConfigError naming the study file; Ctrl-C throws Cancelled.
IdentifyResult RunIdentify(const IdentifyStudy& study, std::vector<PlatformLog> logs,
                           const IdentificationCallback& progress = {});

// summary.json (the object `identify --json` prints, docs/json.md: study, B, std, ci95,
// identifiable, fit_percent, equation_error_B, termination, wall_ms, ...).
// Unknown values (not identifiable) are null.
// With the logs as read, each log's entry also tells its time base (unit,
// how it was decided, origin) and what reading dropped.
std::string IdentifySummaryJson(const IdentifyStudy& study, const IdentificationResult& result,
                                int indent = 2, const std::vector<PlatformLog>& logs = {});
// identified.yaml: `usable: true|false` (the acceptance rule; studies refuse
// to include a plant from a file with `usable: false`), a top-level `plant:`
// block with the identified B (which a study includes with `plant:
// path/to/identified.yaml`), and an `identification:` block with the
// uncertainty and provenance.
std::string IdentifiedYaml(const IdentifyStudy& study, const IdentificationResult& result);
// report.md: the tables of estimates, intervals, fit and solver outcome.
std::string IdentifyReport(const IdentifyStudy& study, const IdentificationResult& result,
                           const std::string& figure_note, const std::vector<PlatformLog>& logs = {});
// The resolved study (every default written out) as YAML that
// LoadIdentifyStudy accepts again from `directory` (log paths are written
// relative to it).
std::string IdentifyStudyYaml(const IdentifyStudy& study, const std::string& directory);

// The files WriteIdentify writes (for OutputDirectory::CheckTargets before
// the fit).
std::vector<std::string> IdentifyOutputFiles();

// Writes identified.yaml, summary.json, report.md, config.yaml and (when
// study.plots and gnuplot is available) fit.svg / fit.png and resid.svg /
// resid.png (the residual correlations) into `out` as one set (a
// transaction: the previous set stays whole until this one is complete).
// Returns notes (e.g. why the figure was skipped).
std::vector<std::string> WriteIdentify(OutputDirectory& out, const IdentifyResult& result);

}  // namespace cleggtune
