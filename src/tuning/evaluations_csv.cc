#include "tuning/evaluations_csv.h"

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/tuning/closed_loop_problem.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace cleggtune::tuning::internal {
namespace {

constexpr const char* kExceededPrefix = "exceeded:";

bool ParseDouble(const std::string& s, double* out) {
  if (s == "nan") {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (s == "inf") {
    *out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (s == "-inf") {
    *out = -std::numeric_limits<double>::infinity();
    return true;
  }
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  const auto result = std::from_chars(begin, end, *out);
  return result.ec == std::errc() && result.ptr == end;
}

}  // namespace

std::string CsvField(const std::string& text) { return cleggtune::CsvField(text); }

std::string EvaluationsHeader(const std::vector<std::string>& parameter_names,
                              const std::vector<std::string>& metric_names,
                              const std::vector<std::string>& bound_labels) {
  std::string h = "controller,subproblem";
  for (const std::string& p : parameter_names) {
    h += ',';
    h += p;
  }
  h += ",status,feasible";
  for (const std::string& m : metric_names) {
    h += ',';
    h += m;
  }
  h += ",progress";
  for (const std::string& b : bound_labels) {
    std::string label = kExceededPrefix;
    label += b;
    h += ',';
    h += CsvField(label);
  }
  h += ",message\n";
  return h;
}

std::string EvaluationRowCsv(const EvaluationRow& row) {
  std::string s = CsvField(row.controller);
  const auto add = [&s](const std::string& field) {
    s += ',';
    s += field;
  };
  add(CsvField(row.subproblem));
  // A gain the row's type lacks (NaN) is an empty cell, as in the front files.
  for (double p : row.parameters) add(std::isnan(p) ? std::string() : ShortestRoundTrip(p));
  add(!row.evaluation.status.empty() ? row.evaluation.status : row.evaluation.completed ? "ok" : "diverged");
  add(row.feasible ? "1" : "0");
  for (double m : row.evaluation.metrics) add(ShortestRoundTrip(m));
  add(ShortestRoundTrip(row.evaluation.progress));
  for (double p : row.evaluation.exceeded) add(std::isnan(p) ? std::string() : ShortestRoundTrip(p));
  add(CsvField(row.evaluation.message));
  s += '\n';
  return s;
}

std::string EvaluationRowCsv(const std::string& controller, const ArchiveEntry& entry) {
  EvaluationRow row;
  row.controller = controller;
  row.subproblem = entry.subproblem;
  row.parameters = entry.parameters;
  row.evaluation = entry.evaluation;
  row.feasible = entry.feasible;
  return EvaluationRowCsv(row);
}

std::vector<EvaluationRow> ReadEvaluationsCsv(const std::string& path,
                                              const std::vector<std::string>& parameter_names,
                                              const std::vector<std::string>& metric_names,
                                              const std::vector<std::string>& bound_labels) {
  // Streamed a line at a time with the CSV line cap (docs/failure.md): a
  // file of a million-character line is refused at that line, not read whole.
  InputFile file = InputFile::Open(path, "evaluations file");
  std::FILE* stream = file.stream();
  std::vector<EvaluationRow> rows;
  std::vector<std::string> fields;
  std::map<std::string, std::size_t> column;
  bool have_header = false;
  std::string line;
  std::uint64_t offset = 0;  // of the line being read
  for (int line_number = 1;; ++line_number) {
    line.clear();
    int c = 0;
    while ((c = std::getc(stream)) != EOF && c != '\n') {
      if (line.size() >= kMaxCsvLineBytes) {
        throw ConfigError(path, line_number, "",
                          "line " + std::to_string(line_number) + " (at byte offset " + std::to_string(offset) +
                              ") is longer than " + CsvSizeText(kMaxCsvLineBytes) +
                              ": not an evaluations file written by cleggtune");
      }
      line.push_back(static_cast<char>(c));
    }
    if (c == EOF) {
      if (std::ferror(stream)) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
      break;  // end of file; a torn last line (no line break) is not a record
    }
    offset += line.size() + 1;
    if (line.empty()) continue;
    if (!SplitCsvRecord(line, &fields)) continue;  // an unbalanced quote: not a record
    CheckCsvCells(std::vector<std::string_view>(fields.begin(), fields.end()), {}, path, line_number,
                  kMaxCsvCellBytes);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) column[fields[i]] = i;
      std::vector<std::string> needed = {"controller", "subproblem", "status", "progress", "message"};
      needed.insert(needed.end(), parameter_names.begin(), parameter_names.end());
      // A metric column may be missing (a file written before that metric
      // existed): its values read as NaN, so PlausibleRow rejects the rows
      // and they are evaluated again.
      for (const std::string& n : needed) {
        if (!column.count(n)) throw std::runtime_error("'" + path + "' has no column '" + n + "'");
      }
      have_header = true;
      continue;
    }
    if (fields.size() != column.size()) continue;
    EvaluationRow row;
    row.controller = fields[column["controller"]];
    row.subproblem = fields[column["subproblem"]];
    bool ok = true;
    for (const std::string& p : parameter_names) {
      // An empty cell (or "nan", as older files wrote it): a gain the row's type lacks.
      const std::string& cell = fields[column[p]];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!cell.empty()) ok = ok && ParseDouble(cell, &v);
      row.parameters.push_back(v);
    }
    for (const std::string& m : metric_names) {
      double v = std::numeric_limits<double>::quiet_NaN();
      if (const auto it = column.find(m); it != column.end()) ok = ok && ParseDouble(fields[it->second], &v);
      row.evaluation.metrics.push_back(v);
    }
    const std::string& status = fields[column["status"]];
    // Any run ending (RunStatus) but a cancelled one, which is never a result.
    RunStatus parsed = RunStatus::kOk;
    ok = ok && ParseEnum(status, &parsed) && parsed != RunStatus::kCancelled;
    row.evaluation.completed = status == "ok";
    row.evaluation.status = status;
    ok = ok && ParseDouble(fields[column["progress"]], &row.evaluation.progress);
    row.evaluation.message = fields[column["message"]];
    if (column.count("feasible")) row.feasible = fields[column["feasible"]] == "1";
    // The exceeded columns of the bounds asked for, if the file has them all.
    row.evaluation.exceeded.assign(bound_labels.size(), std::numeric_limits<double>::quiet_NaN());
    for (const std::string& b : bound_labels) row.exceeded_known = row.exceeded_known && column.count(kExceededPrefix + b);
    for (const auto& [name, index] : column) {
      if (name.rfind(kExceededPrefix, 0) != 0) continue;
      const auto it = std::find(bound_labels.begin(), bound_labels.end(), name.substr(std::strlen(kExceededPrefix)));
      const std::string& cell = fields[index];
      if (it != bound_labels.end() && row.exceeded_known) {
        double v = std::numeric_limits<double>::quiet_NaN();
        if (!cell.empty()) ok = ok && ParseDouble(cell, &v);
        row.evaluation.exceeded[static_cast<std::size_t>(it - bound_labels.begin())] = v;
      } else if (!cell.empty()) {
        row.other_exceedance = true;
      }
    }
    if (ok) rows.push_back(std::move(row));
  }
  return rows;
}

bool PlausibleRow(EvaluationRow& row, const std::vector<std::string>& metric_names, long samples,
                  const RecordedBounds& bounds, bool whole_resets, const std::vector<bool>& absent) {
  if (row.evaluation.metrics.size() != metric_names.size()) return false;
  for (std::size_t i = 0; i < metric_names.size(); ++i) {
    const double v = row.evaluation.metrics[i];
    const std::string& name = metric_names[i];
    // delay_margin is NaN ("nan") where it was not computed (checked below);
    // a value recorded against other `max` bounds may have had another
    // tracking criterion (the max_error bound): computed again.
    if (name == kDelayMarginMetric) {
      if (std::isnan(v)) continue;
      if (!std::isfinite(v) || v < 0 || !row.exceeded_known) return false;
      continue;
    }
    if (!std::isfinite(v)) return false;
    const MetricInfo* metric = FindMetric(name);
    if (((metric && metric->nonnegative) || name == "stop_time") && v < 0) return false;
    // A robust mean or cvar of a count need not be whole.
    if (metric && metric->whole && whole_resets && v != std::floor(v)) return false;
    if (name == "samples") {
      if (v != std::floor(v) || v < 0) return false;
      if (row.evaluation.completed && v != static_cast<double>(samples)) return false;
      if (!row.evaluation.completed && v > static_cast<double>(samples)) return false;
    }
  }
  const double p = row.evaluation.progress;
  if (!(p >= 0 && p <= 1)) return false;
  if (row.evaluation.exceeded.size() != bounds.bounds.size()) return false;
  for (double x : row.evaluation.exceeded) {
    if (!std::isnan(x) && !(x > 0 && x <= 1)) return false;
  }
  if (row.evaluation.status == "constraint") {
    // Stopped at an exceeded bound: which one must be on record.
    bool any = false;
    for (double x : row.evaluation.exceeded) any = any || !std::isnan(x);
    if (!any) return false;
  }
  if (!row.exceeded_known) {
    // Recorded against other bounds: only a run that went to the end with
    // none of them exceeded has a full record, and then the new bounds were
    // exceeded iff the final metrics exceed them.
    if (!row.evaluation.completed || row.other_exceedance) return false;
    for (const MaxBound& b : bounds.bounds) {
      const auto m = static_cast<std::size_t>(b.metric);
      if (m >= row.evaluation.metrics.size() || !(row.evaluation.metrics[m] <= b.max)) return false;
    }
    row.exceeded_known = true;
  }
  // A margin not computed is on record only for a run that failed or
  // exceeded a `max` bound; any other (e.g. a row of a file written before
  // the recipe constrained the margin) is evaluated again, not replayed as
  // infeasible.
  for (std::size_t i = 0; i < metric_names.size(); ++i) {
    if (metric_names[i] != kDelayMarginMetric || !std::isnan(row.evaluation.metrics[i])) continue;
    const bool exceeded = std::any_of(row.evaluation.exceeded.begin(), row.evaluation.exceeded.end(),
                                      [](double x) { return !std::isnan(x); });
    if (row.evaluation.completed && !exceeded) return false;
  }
  for (std::size_t i = 0; i < row.parameters.size(); ++i) {
    if (i < absent.size() && absent[i]) {
      // Absent whatever the cell holds: files written before the empty-cell
      // convention hold 0 for K_Cl of a type without a reset.
      row.parameters[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (!std::isfinite(row.parameters[i])) return false;
  }
  return true;
}

long CountDataRows(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  long lines = 0;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (!header) {
      header = true;
      continue;
    }
    ++lines;
  }
  return lines;
}

AppendLog::AppendLog(const std::string& path) : path_(path) {
  file_ = OpenForAppend(path);  // refuses a device, FIFO or symbolic link planted there
}

AppendLog::~AppendLog() { Close(); }

void AppendLog::Append(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!file_) return;
  // One fwrite + fflush per record: a crash tears at most the last line,
  // which the reader skips.
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw std::runtime_error("cannot append to '" + path_ + "': " + std::strerror(errno));
}

void AppendLog::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace cleggtune::tuning::internal
