// Identification logs of the platform: the commanded velocities u_ref,
// omega_ref (the inputs u_r, omega_r of eq. 9) and the measured velocities
// u, omega, each topic at its own, arbitrarily spaced time stamps.
//
// In memory a log is two compact column sets of doubles, one per topic:
//   command:   t, u_ref, omega_ref   (the inputs, held from their own stamps)
//   measured:  t, u, omega           (the outputs, compared at their stamps)
// All times are seconds from the log's first command (whatever the unit and
// origin of the file: see TimeUnit). A single-rate CSV, whose rows pair a
// command with a measurement, is the special case where both share stamps.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/csv.h"
#include "cleggtune/common/enum_table.h"

namespace cleggtune {

// How the logged inputs are reconstructed between their samples.
enum class InputHold {
  kZeroOrderHold,  // u_ref(t) = u_ref[c] on [t_c, t_{c+1}) (default)
  kLinear,         // linear interpolation between u_ref[c] and u_ref[c+1]
};

template <>
struct EnumTable<InputHold> {
  static constexpr EnumEntry<InputHold> kEntries[] = {
      {InputHold::kZeroOrderHold, "zoh", "each command holds from its stamp to the next (zero-order hold)"},
      {InputHold::kLinear, "linear", "linear interpolation between consecutive commands"},
  };
};

// Unit of the time stamps in a CSV log (bags are always nanoseconds).
enum class TimeUnit { kAuto, kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };

template <>
struct EnumTable<TimeUnit> {
  static constexpr EnumEntry<TimeUnit> kEntries[] = {
      {TimeUnit::kAuto, "auto",
       "decided from the stamps: a date since the epoch in s, ms, us or ns, else the median interval"},
      {TimeUnit::kSeconds, "s", "seconds"},
      {TimeUnit::kMilliseconds, "ms", "milliseconds"},
      {TimeUnit::kMicroseconds, "us", "microseconds"},
      {TimeUnit::kNanoseconds, "ns", "nanoseconds"},
  };
};
double SecondsPerUnit(TimeUnit unit);  // 1, 1e-3, 1e-6, 1e-9 (0 for kAuto)

// Median sample interval (s) a log must have after the unit conversion: a
// figure outside means the unit is wrong (or the log is not a velocity log).
inline constexpr double kMinMedianInterval = 1e-4;
inline constexpr double kMaxMedianInterval = 1.0;

// The commands (inputs), one entry per command message.
struct CommandSeries {
  std::vector<double> t;          // s from the first command, strictly increasing
  std::vector<double> u_ref;      // m/s    commanded linear velocity  (u_r)
  std::vector<double> omega_ref;  // rad/s  commanded angular velocity (omega_r)
  std::size_t size() const { return t.size(); }
};

// How the log's stamps were turned into seconds from the first command.
struct LogTimeBase {
  TimeUnit unit = TimeUnit::kSeconds;  // the unit of the file's stamps
  bool detected = false;               // unit chosen by `time_unit: auto`
  std::string reason;                  // why auto chose it (for stderr and the report)
  // The first command's stamp in the file, in seconds of its own origin
  // (e.g. 1.7e9 for epoch stamps); all times of the log are relative to it.
  double origin_seconds = 0.0;
  bool epoch = false;             // origin looks like a date (2000..2100)
  double median_interval = 0.0;   // s, of the measurements
  // The first and last measurement at or after the first command, s, before
  // a window is applied: what a window can select from.
  std::array<double, 2> span{0.0, 0.0};
  std::string stamps;             // bags: "header" / "receive" per topic, for the report
};

struct PlatformLog {
  std::string source;  // file path (or a label) for messages and reports
  CommandSeries command;
  // The measurements (outputs): the samples of the fit.
  std::vector<double> t;      // s from the first command, strictly increasing
  std::vector<double> u;      // m/s    measured linear velocity
  std::vector<double> omega;  // rad/s  measured angular velocity
  std::vector<int> line;      // 1-based line in `source` per measurement (empty if not a CSV)
  LogTimeBase time;
  std::vector<std::string> notes;  // what reading did (dropped samples, window)

  std::size_t size() const { return t.size(); }  // measurements
  // Line of measurement k for messages (0 when unknown).
  int LineOf(std::size_t k) const { return k < line.size() ? line[k] : 0; }
  // True when the commands are stamped exactly like the measurements (a
  // single-rate log).
  bool SharedStamps() const { return command.t == t; }
};

// A single-rate log: command k and measurement k share the stamp t[k] (s).
PlatformLog SingleRateLog(std::vector<double> t, std::vector<double> u_ref,
                          std::vector<double> omega_ref, std::vector<double> u,
                          std::vector<double> omega, std::string source = "log");

// Index of the command that holds at time `time` (the last one with
// t_c <= time; 0 before the first), found from `hint` onwards (pass the
// previous answer when times increase; 0 otherwise).
std::size_t HeldCommandIndex(const CommandSeries& c, double time, std::size_t hint = 0);
// The inputs at `time` as the hold reconstructs them.
std::array<double, 2> CommandAt(const CommandSeries& c, double time, InputHold hold,
                                std::size_t* hint = nullptr);

// Header names of the log columns (any order; extra columns are ignored).
struct LogColumns {
  std::string t = "t";  // the measurements' stamps (and the commands', unless t_command)
  std::string u_ref = "u_ref";
  std::string omega_ref = "omega_ref";
  std::string u = "u";
  std::string omega = "omega";
  // A separate time column for the commands (a CSV with one time column per
  // topic); "" when `t` stamps both.
  std::string t_command;
};

struct LogReadProgress {
  std::uint64_t bytes_done = 0, bytes_total = 0;
  std::uint64_t rows = 0;  // data rows (CSV) or messages (bags) so far
};
using LogProgressCallback = std::function<void(const LogReadProgress&)>;

struct LogReadOptions {
  LogReadOptions() = default;
  LogReadOptions(LogColumns c) : columns(std::move(c)) {}  // NOLINT: implicit, columns are the usual option
  LogColumns columns;
  TimeUnit time_unit = TimeUnit::kAuto;
  // Keep only [t0, t1] (s from the first command): measurements inside it,
  // and the commands that hold there (including the one active at t0).
  std::optional<std::array<double, 2>> window;
  LogProgressCallback progress;  // every ~4 MiB on long reads
  // A record (a line, or the lines a quoted cell spans) longer than this is
  // refused as soon as that many bytes are buffered, without reading the
  // rest of the file; so is a cell longer than max_cell_bytes (common/csv.h).
  std::size_t max_line_bytes = kMaxCsvLineBytes;
  std::size_t max_cell_bytes = kMaxCsvCellBytes;
};

// Reads a CSV log, streaming (the file is never held in memory; cells become
// doubles at once). The header is the first line that is neither blank nor a
// comment ('#'), after an optional UTF-8 byte-order mark; the delimiter is ','
// (or ';' / tab when the header has no comma); cells may have surrounding
// spaces or quotes (RFC 4180 "..." with "" inside, also in the header).
//
// Each row holds a command (u_ref and omega_ref), a measurement (u and
// omega), or both; a topic's cells are all empty on rows where it had no
// message (a sparse log). With columns.t_command the commands take their
// stamps from that column (a time column per topic).
//
// Then the stamps are converted (FinishLogTimes). Throws ConfigError (file =
// the log, line = the offending line, key = `key` + ".columns.x" etc.) for a
// file that is not a regular file, a missing or duplicated column (the
// message lists the file's columns), a non-numeric, NaN or infinite cell,
// half a topic's cells, a short row, and a topic's time stamp that is not
// greater than its previous one. Polls the cancellation flag (throws
// Cancelled). `key` names the config entry (e.g. "logs[0]").
PlatformLog ReadPlatformLog(const std::string& path, const LogReadOptions& options,
                            const std::string& key = "log");
PlatformLog ParsePlatformLog(const std::string& text, const std::string& source,
                             const LogReadOptions& options, const std::string& key = "log");

// Raw stamps -> seconds from the first command. `log`'s times are in the
// file's unit relative to `raw_base` (a stamp of the file, so that epoch
// nanoseconds stay exact in doubles). With `unit` auto the unit is chosen
// from the magnitude of the first command's stamp (a date between 2000 and
// 2100 in s, ms, us or ns) or else from the median measurement interval (the
// unit that puts it nearest 10 ms within [1e-4, 1] s: steps up to 0.316 in
// the file's unit read as s), and recorded in log->time. Measurements before the first command
// are dropped (noted); then `window` applies. Throws ConfigError (file
// `log->source`, key `key`.time_unit / .window) when the median measurement
// interval is outside [kMinMedianInterval, kMaxMedianInterval] s, when auto
// cannot decide, or when the window leaves fewer than 2 measurements.
void FinishLogTimes(PlatformLog* log, double raw_base, TimeUnit unit,
                    const std::optional<std::array<double, 2>>& window, const std::string& key,
                    int header_line = 0);

// The first reason `name` cannot be a column name of a CSV that this reader
// reads back the same ("" if none): empty, '#', ',', ';', tab, quotes, line
// breaks, or surrounding spaces.
std::string ColumnNameProblem(const std::string& name);

// CSV text of a log: optional '#' comment lines, a header with `columns`'
// names, then the rows with `precision` significant digits (time stamps get
// at least 9, so that jittered stamps survive). A single-rate log has one
// row per sample; otherwise the rows merge both topics by time and leave a
// topic's cells empty where it had no message (readable by ReadPlatformLog).
std::string FormatPlatformLog(const PlatformLog& log, const LogColumns& columns = {},
                              int precision = 12,
                              const std::vector<std::string>& comments = {});

}  // namespace cleggtune
