// Private: evaluations.csv, the persistent archive of a tuning study.
//
//   controller,subproblem,<parameters...>,status,feasible,<metrics...>,progress,
//   exceeded:<bound>...,message
//
// with one exceeded:<bound> column per `max` constraint ("exceeded:max_error<=0.2"):
// Evaluation::exceeded, the progress at which the run first exceeded that
// bound (empty: not exceeded).
//
// Numbers are written in the shortest form that reads back to the same bits
// (common/number_format.h's ShortestRoundTrip), so a resumed study replays
// exactly what was computed.
// Rows are appended one whole line at a time while a study runs; a reader
// skips a torn last line (a crash mid-write) and any malformed row.
#pragma once

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "cleggtune/tuning/front_search.h"

namespace cleggtune::tuning::internal {

struct EvaluationRow {
  std::string controller;
  std::string subproblem;
  std::vector<double> parameters;
  Evaluation evaluation;
  bool feasible = false;
  // Whether the file had an exceeded column for every bound asked for; if
  // not, `evaluation.exceeded` is all NaN and `other_exceedance` says
  // whether an exceeded column of other bounds holds a value.
  bool exceeded_known = true;
  bool other_exceedance = false;
};

// The `max` bounds a study's evaluations are recorded against: their labels
// (MaxBoundLabels) and, for the resume checks, metric index and value.
struct RecordedBounds {
  std::vector<std::string> labels;
  std::vector<MaxBound> bounds;
};

std::string CsvField(const std::string& text);  // quoted when it holds , " or a newline

std::string EvaluationsHeader(const std::vector<std::string>& parameter_names,
                              const std::vector<std::string>& metric_names,
                              const std::vector<std::string>& bound_labels = {});
std::string EvaluationRowCsv(const std::string& controller, const ArchiveEntry& entry);
std::string EvaluationRowCsv(const EvaluationRow& row);

// Rows of a file whose header has these parameter and metric columns (in any
// order; extra columns ignored). Throws std::runtime_error naming the file
// when the header lacks a needed column.
std::vector<EvaluationRow> ReadEvaluationsCsv(const std::string& path,
                                              const std::vector<std::string>& parameter_names,
                                              const std::vector<std::string>& metric_names,
                                              const std::vector<std::string>& bound_labels = {});

// Whether a row read back for --resume can be trusted: a completed run took
// exactly `samples` samples, its metrics are finite, the catalogue's
// nonnegative metrics and stop_time are >= 0 (its whole ones, the resets,
// whole numbers unless !whole_resets: a robust mean or cvar); a run that
// stopped early took fewer. `metric_names` gives the row's metric order.
// Rows recorded against other `max` bounds than `bounds` (an earlier recipe
// or version) are kept only where the record is provably the same: a
// completed run that exceeded none of the old bounds and whose final
// metrics satisfy the new ones (they only grow, so it never exceeded them);
// its exceeded entries are then set to NaN. Gains are finite, except that a
// gain the row's controller type does not have (`absent[i]`, indexed like
// the row's parameters; empty: none) is written as an empty cell and is set
// to NaN whatever the cell holds (older files hold 0 for K_Cl there, or nan).
// A metric column the file lacks (older than that metric) reads as NaN: the
// row is not plausible.
bool PlausibleRow(EvaluationRow& row, const std::vector<std::string>& metric_names, long samples,
                  const RecordedBounds& bounds = {}, bool whole_resets = true,
                  const std::vector<bool>& absent = {});

// Data rows (lines after the header) of an evaluations.csv.
long CountDataRows(const std::string& path);

// Appends whole lines (each flushed) to a file; thread-safe.
class AppendLog {
 public:
  explicit AppendLog(const std::string& path);  // throws std::runtime_error
  ~AppendLog();
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;
  void Append(const std::string& line);  // `line` ends with '\n'
  void Close();

 private:
  std::mutex mutex_;
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace cleggtune::tuning::internal
