// CSV identification logs: a streaming reader (records honour RFC 4180
// quotes, ident/csv_records.h; cells become doubles at once, so a log costs 8
// bytes per value and never its text). The stamps become seconds in
// FinishLogTimes (ident/log_time_base.cc), shared with the bag reader.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <deque>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/ident/platform_log.h"
#include "schema/yaml_reader.h"
#include "ident/csv_records.h"

namespace cleggtune {
namespace {

using internal::RecordReader;
using internal::StampBase;

constexpr std::uint64_t kProgressEvery = 4ull << 20;  // bytes between progress calls
constexpr std::uint64_t kEstimateAfterRows = 4096;      // rows read before the columns are reserved

std::string_view TrimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool IsBlankOrComment(std::string_view line) {
  const std::string_view s = TrimSpaces(line);
  return s.empty() || s.front() == '#';
}

enum Column { kT = 0, kURef, kOmegaRef, kU, kOmega, kTCommand, kColumns };
constexpr const char* kColumnKeys[kColumns] = {"t", "u_ref", "omega_ref", "u", "omega", "t_command"};

const std::string& NameOf(const LogColumns& c, int column) {
  switch (column) {
    case kT: return c.t;
    case kURef: return c.u_ref;
    case kOmegaRef: return c.omega_ref;
    case kU: return c.u;
    case kOmega: return c.omega;
    default: return c.t_command;
  }
}

PlatformLog ParseRecords(RecordReader& reader, const std::string& source, const LogReadOptions& options,
                         const std::string& key) {
  const LogColumns& columns = options.columns;
  PlatformLog log;
  log.source = source;
  std::string_view record;
  int line_number = 0;
  bool have_header = false;
  bool first_record = true;
  while (reader.Next(&record, &line_number)) {
    if (first_record && record.size() >= 3 && record.substr(0, 3) == "\xEF\xBB\xBF") record.remove_prefix(3);
    first_record = false;
    if (!IsBlankOrComment(record)) {
      have_header = true;
      break;
    }
  }
  if (!have_header) throw ConfigError(source, 0, key, "the log has no header line (and no data)");
  const int header_line = line_number;
  // Cells are trimmed; "..." (RFC 4180, "" for a quote, delimiters and line
  // breaks allowed inside) and '...' are unquoted.
  CsvDialect dialect;
  dialect.delimiter = DetectCsvDelimiter(record);
  dialect.trim = true;
  dialect.single_quotes = true;
  std::deque<std::string> scratch;
  std::vector<std::string_view> header_views;
  SplitCsvRecord(record, dialect, &header_views, &scratch);
  CheckCsvCells(header_views, {}, source, line_number, options.max_cell_bytes);
  const std::vector<std::string> header(header_views.begin(), header_views.end());
  std::string have;
  // The columns as a message lists them: at most 20, each a bounded excerpt.
  constexpr std::size_t kListedColumns = 20;
  for (std::size_t j = 0; j < header.size() && j < kListedColumns; ++j)
    have += (j ? ", " : "") + EscapeForMessage(header[j]);
  if (header.size() > kListedColumns) have += ", ... (" + std::to_string(header.size()) + " columns)";

  const bool per_topic_time = !columns.t_command.empty();
  const int wanted_columns = per_topic_time ? kColumns : kTCommand;
  int index[kColumns];
  std::string missing;
  for (int c = 0; c < wanted_columns; ++c) {
    index[c] = -1;
    const std::string& name = NameOf(columns, c);
    int count = 0;
    std::string where;
    for (std::size_t j = 0; j < header.size(); ++j) {
      if (header[j] != name) continue;
      if (index[c] < 0) index[c] = static_cast<int>(j);
      where += (count++ ? " and " : "") + std::to_string(j + 1);
    }
    if (count > 1) {
      throw ConfigError(source, header_line, key + ".columns." + kColumnKeys[c],
                        "column '" + name + "' appears " + std::to_string(count) + " times (columns " + where +
                            "); which one is meant is ambiguous: rename one of them");
    }
    if (index[c] < 0) {
      // A hint among the columns no other quantity maps to: a close spelling
      // (a third of the name's letters; none for names under 3 letters), else
      // a column that starts with the name ('time' for 't').
      std::string hint, prefix_hint;
      std::size_t best = name.size() >= 3 ? (name.size() + 2) / 3 + 1 : 0;
      for (const auto& h : header) {
        bool taken = false;
        for (int o = 0; o < wanted_columns; ++o) taken = taken || (o != c && h == NameOf(columns, o));
        if (taken) continue;
        const std::size_t d = yaml::EditDistance(h, name);
        if (d < best) {
          best = d;
          hint = " (did you mean '" + EscapeForMessage(h) + "'?)";
        }
        if (prefix_hint.empty() && h.size() > name.size() && h.substr(0, name.size()) == name) {
          prefix_hint = " (did you mean '" + EscapeForMessage(h) + "'?)";
        }
      }
      if (hint.empty()) hint = prefix_hint;
      missing += (missing.empty() ? "" : ", ") + std::string(kColumnKeys[c]) + " = '" + name + "'" + hint;
    }
  }
  if (!missing.empty()) {
    throw ConfigError(source, header_line, key + ".columns",
                      "column(s) not found: " + missing + "; the file has columns: " + have +
                          " (map them with `columns: {t: ..., u_ref: ..., omega_ref: ..., u: ..., "
                          "omega: ...}`)");
  }
  int needed = 0;
  for (int c = 0; c < wanted_columns; ++c) needed = std::max(needed, index[c] + 1);

  StampBase stamps;
  std::vector<std::string_view> cells;
  std::vector<int> command_line;
  std::uint64_t rows = 0, next_progress = kProgressEvery;
  auto number = [&](int c, std::string_view cell, double* value) {
    const std::string column_key = key + ".columns." + kColumnKeys[c];
    const std::string what = "column '" + NameOf(columns, c) + "'";
    const char* begin = cell.data();
    const char* end = cell.data() + cell.size();
    if (!cell.empty() && *begin == '+') ++begin;
    const auto [ptr, ec] = std::from_chars(begin, end, *value);
    if (cell.empty() || ec != std::errc() || ptr != end) {
      throw ConfigError(source, line_number, column_key, what + ": " + QuoteExcerpt(cell) + " is not a number");
    }
    if (!std::isfinite(*value)) {
      throw ConfigError(source, line_number, column_key,
                        what + ": " + QuoteExcerpt(cell) + " (NaN or infinite) is not allowed; drop or fill the sample");
    }
  };
  auto stamp = [&](int c, std::string_view cell, double* value) {
    if (!stamps.Parse(cell, value)) {
      double ignored;
      number(c, cell, &ignored);  // throws with the reason
      throw ConfigError(source, line_number, key + ".columns." + kColumnKeys[c],
                        "column '" + NameOf(columns, c) + "': " + QuoteExcerpt(cell) + " is not a time stamp");
    }
  };
  auto increasing = [&](const std::vector<double>& t, const std::vector<int>& lines, int c, const char* topic) {
    const std::size_t k = t.size() - 1;
    if (k > 0 && !(t[k] > t[k - 1])) {
      std::ostringstream why;
      why.precision(17);
      why << "time must be strictly increasing: t = " << t[k] + stamps.base()
          << " is not greater than t = " << t[k - 1] + stamps.base() << " on line " << lines[k - 1] << " (" << topic
          << ")";
      throw ConfigError(source, line_number, key + ".columns." + kColumnKeys[c], why.str());
    }
  };

  while (reader.Next(&record, &line_number)) {
    if (IsBlankOrComment(record)) continue;
    if (reader.bytes_done() >= next_progress) {
      ThrowIfCancelled();
      if (options.progress) options.progress({reader.bytes_done(), reader.total(), rows});
      next_progress = reader.bytes_done() + kProgressEvery;
    }
    ++rows;
    if (rows == kEstimateAfterRows && reader.total() > reader.bytes_done()) {
      // Reserve for the whole file from the bytes per row so far (+5 %), so
      // that the columns never reallocate: a 10-million-row log then peaks
      // at its size in doubles, not at twice that.
      const double per_row = static_cast<double>(reader.bytes_done()) / static_cast<double>(rows);
      const std::size_t expected =
          static_cast<std::size_t>(1.05 * static_cast<double>(reader.total()) / per_row) + kEstimateAfterRows;
      for (auto* v : {&log.t, &log.u, &log.omega, &log.command.t, &log.command.u_ref, &log.command.omega_ref}) {
        v->reserve(expected);
      }
      log.line.reserve(expected);
    }
    scratch.clear();  // before the split: the cells may point into it
    SplitCsvRecord(record, dialect, &cells, &scratch);
    CheckCsvCells(cells, header, source, line_number, options.max_cell_bytes);
    if (static_cast<int>(cells.size()) < needed) {
      for (int c = 0; c < wanted_columns; ++c) {
        if (index[c] >= static_cast<int>(cells.size())) {
          throw ConfigError(source, line_number, key + ".columns." + kColumnKeys[c],
                            "the row has " + std::to_string(cells.size()) + " cells, the header " +
                                std::to_string(header.size()) + "; column '" + NameOf(columns, c) + "' is missing");
        }
      }
    }
    const std::string_view c_ur = cells[index[kURef]], c_wr = cells[index[kOmegaRef]];
    const std::string_view c_u = cells[index[kU]], c_w = cells[index[kOmega]];
    const bool has_command = !c_ur.empty() || !c_wr.empty();
    const bool has_measurement = !c_u.empty() || !c_w.empty();
    if (!has_command && !has_measurement) {
      throw ConfigError(source, line_number, key + ".columns",
                        "the row has neither a command (" + columns.u_ref + ", " + columns.omega_ref +
                            ") nor a measurement (" + columns.u + ", " + columns.omega + ")");
    }
    // A topic's cells come together: half a message is an error, not a hold.
    auto pair = [&](int a, int b, std::string_view ca, std::string_view cb) {
      if (ca.empty() == cb.empty()) return;
      const int empty = ca.empty() ? a : b, full = ca.empty() ? b : a;
      throw ConfigError(source, line_number, key + ".columns." + kColumnKeys[empty],
                        "column '" + NameOf(columns, empty) + "': '' is not a number (the row has '" +
                            NameOf(columns, full) + "' but not '" + NameOf(columns, empty) +
                            "'; a topic's cells are either all given or all empty)");
    };
    pair(kURef, kOmegaRef, c_ur, c_wr);
    pair(kU, kOmega, c_u, c_w);
    if (has_command) {
      double t = 0, ur = 0, wr = 0;
      const int tc = per_topic_time ? kTCommand : kT;
      stamp(tc, cells[index[tc]], &t);
      number(kURef, c_ur, &ur);
      number(kOmegaRef, c_wr, &wr);
      log.command.t.push_back(t);
      log.command.u_ref.push_back(ur);
      log.command.omega_ref.push_back(wr);
      command_line.push_back(line_number);
      increasing(log.command.t, command_line, tc, "commands");
    } else if (per_topic_time && !cells[index[kTCommand]].empty()) {
      throw ConfigError(source, line_number, key + ".columns.t_command",
                        "the row has a command stamp but no " + columns.u_ref + " / " + columns.omega_ref);
    }
    if (has_measurement) {
      double t = 0, u = 0, w = 0;
      stamp(kT, cells[index[kT]], &t);
      number(kU, c_u, &u);
      number(kOmega, c_w, &w);
      log.t.push_back(t);
      log.u.push_back(u);
      log.omega.push_back(w);
      log.line.push_back(line_number);
      increasing(log.t, log.line, kT, "measurements");
    }
  }
  ThrowIfCancelled();
  if (options.progress) options.progress({reader.total(), reader.total(), rows});
  if (log.t.empty() && log.command.t.empty()) {
    throw ConfigError(source, header_line, key, "the log has a header but no data rows");
  }
  if (log.command.t.empty()) {
    throw ConfigError(source, header_line, key + ".columns",
                      "the log has no command (no row with " + columns.u_ref + " and " + columns.omega_ref + ")");
  }
  if (log.t.empty()) {
    throw ConfigError(source, header_line, key + ".columns",
                      "the log has no measurement (no row with " + columns.u + " and " + columns.omega + ")");
  }
  // Give back large slack only (shrinking copies the column, which would
  // double the peak for a column that is already nearly full).
  for (auto* v : {&log.t, &log.u, &log.omega, &log.command.t, &log.command.u_ref, &log.command.omega_ref}) {
    if (v->capacity() > v->size() + v->size() / 4 + 1024) v->shrink_to_fit();
  }
  if (log.line.capacity() > log.line.size() + log.line.size() / 4 + 1024) log.line.shrink_to_fit();
  FinishLogTimes(&log, stamps.base(), options.time_unit, options.window, key, header_line);
  return log;
}


}  // namespace

PlatformLog ReadPlatformLog(const std::string& path, const LogReadOptions& options, const std::string& key) {
  InputFile file = [&] {
    try {
      return InputFile::Open(path, "log");
    } catch (const ConfigError& e) {
      std::string why = e.what();
      const std::string prefix = path + ": ";
      if (why.compare(0, prefix.size(), prefix) == 0) why = why.substr(prefix.size());
      throw ConfigError(path, 0, key + ".path", why);
    }
  }();
  RecordReader reader(file.fd(), file.size(), options.max_line_bytes);
  reader.set_path(path);
  return ParseRecords(reader, path, options, key);
}

PlatformLog ParsePlatformLog(const std::string& text, const std::string& source, const LogReadOptions& options,
                             const std::string& key) {
  RecordReader reader(std::string_view(text), options.max_line_bytes);
  reader.set_path(source);
  return ParseRecords(reader, source, options, key);
}

}  // namespace cleggtune
