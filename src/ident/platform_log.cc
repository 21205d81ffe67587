// CSV identification logs: a streaming reader (records honour RFC 4180
// quotes; cells become doubles at once, so a log costs 8 bytes per value and
// never its text), the time-stamp conversion shared with the bag reader, and
// the writer.
#include "cleggtune/ident/platform_log.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

constexpr std::size_t kReadBlock = 1 << 20;            // bytes per read()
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

// Records of a text stream: lines, joined while a "..." quote is open. The
// text comes from a file descriptor in blocks, or from memory.
class RecordReader {
 public:
  RecordReader(int fd, std::uint64_t total, std::size_t max_record)
      : fd_(fd), total_(total), max_record_(max_record) {}
  RecordReader(std::string_view text, std::size_t max_record)
      : text_(text), total_(text.size()), eof_(true), max_record_(max_record) {}

  // The next record without its line break; false at the end. `line` is the
  // 1-based line the record starts on.
  bool Next(std::string_view* record, int* line) {
    if (!Ensure(0)) return false;
    std::size_t scan = pos_;
    std::size_t quotes = 0;
    const int first_line = line_ + 1;
    while (true) {
      const char* data = Data();
      const std::size_t size = Size();
      const void* nl = std::memchr(data + scan, '\n', size - scan);
      const std::size_t end = nl ? static_cast<const char*>(nl) - data : size;
      // A record over the cap is refused before more of it is buffered.
      if (end - pos_ > max_record_) TooLong(first_line, data + pos_, end - pos_);
      for (std::size_t k = scan; k < end; ++k) quotes += data[k] == '"';
      if (nl) {
        ++line_;
        if (quotes % 2 == 0) {
          *record = std::string_view(data + pos_, end - pos_);
          pos_ = end + 1;
          *line = first_line;
          return true;
        }
        scan = end + 1;
        continue;
      }
      // No line break in what is buffered: read more, or end the last record.
      // The quotes up to `end` are counted; Fill moves what is unconsumed to
      // the front of the buffer (and may reallocate it).
      const std::size_t counted = end - pos_;
      if (!eof_ && Fill()) {
        scan = pos_ + counted;
        continue;
      }
      if (pos_ >= Size()) return false;
      ++line_;
      *record = std::string_view(Data() + pos_, Size() - pos_);
      pos_ = Size();
      *line = first_line;
      return true;
    }
  }

  std::uint64_t bytes_done() const { return consumed_ + pos_; }
  std::uint64_t total() const { return total_; }
  const std::string& path() const { return path_; }
  void set_path(std::string p) { path_ = std::move(p); }

 private:
  [[noreturn]] void TooLong(int first_line, const char* start, std::size_t have) const {
    throw ConfigError(path_, first_line, "",
                      "line " + std::to_string(first_line) + " (at byte offset " +
                          std::to_string(consumed_ + pos_) + ") is longer than the " + CsvSizeText(max_record_) +
                          " a record may have (" + std::to_string(have) +
                          " bytes without its end were read; the rest of the file was not): " +
                          QuoteExcerpt(std::string_view(start, have)));
  }

  const char* Data() const { return fd_ >= 0 ? buffer_.data() : text_.data(); }
  std::size_t Size() const { return fd_ >= 0 ? buffer_.size() : text_.size(); }

  bool Ensure(std::size_t) {
    if (pos_ < Size()) return true;
    return !eof_ && Fill() && pos_ < Size();
  }

  // Drops what was consumed and appends the next block; false at the end.
  bool Fill() {
    if (fd_ < 0 || eof_) return false;
    if (pos_ > 0) {
      buffer_.erase(0, pos_);
      consumed_ += pos_;
      pos_ = 0;
    }
    const std::size_t old = buffer_.size();
    buffer_.resize(old + kReadBlock);
    ssize_t got;
    do {
      got = ::read(fd_, buffer_.data() + old, kReadBlock);
    } while (got < 0 && errno == EINTR);
    if (got < 0) {
      const int error = errno;
      buffer_.resize(old);
      throw ConfigError(path_, line_, "", std::string("cannot read the log: ") + std::strerror(error));
    }
    buffer_.resize(old + static_cast<std::size_t>(got));
    if (got == 0) eof_ = true;
    return got > 0;
  }

  int fd_ = -1;
  std::string_view text_;
  std::string buffer_;
  std::size_t pos_ = 0;
  std::uint64_t consumed_ = 0;
  std::uint64_t total_ = 0;
  bool eof_ = false;
  int line_ = 0;
  std::size_t max_record_ = kMaxCsvLineBytes;
  std::string path_;
};

// A time cell: integers (epoch nanoseconds have 19 digits) are kept exact
// relative to the first stamp of the file; the rest as doubles.
class StampBase {
 public:
  // Returns the stamp minus the base (the first stamp parsed), or false.
  bool Parse(std::string_view cell, double* value) {
    const char* b = cell.data();
    const char* e = b + cell.size();
    if (b != e && *b == '+') ++b;
    std::int64_t integer = 0;
    const auto ri = std::from_chars(b, e, integer);
    if (ri.ec == std::errc() && ri.ptr == e) {
      if (!have_) {
        have_ = true;
        integral_ = true;
        int_base_ = integer;
        double_base_ = static_cast<double>(integer);
      }
      *value = integral_ ? static_cast<double>(integer - int_base_)
                         : static_cast<double>(integer) - double_base_;
      return true;
    }
    double d = 0.0;
    const auto rd = std::from_chars(b, e, d);
    if (rd.ec != std::errc() || rd.ptr != e || !std::isfinite(d)) return false;
    if (!have_) {
      have_ = true;
      integral_ = false;
      double_base_ = d;
    }
    *value = integral_ ? (d - static_cast<double>(int_base_)) : d - double_base_;
    return true;
  }
  double base() const { return double_base_; }

 private:
  bool have_ = false;
  bool integral_ = false;
  std::int64_t int_base_ = 0;
  double double_base_ = 0.0;
};

enum Column { kT = 0, kURef, kOmegaRef, kU, kOmega, kTCommand, kColumns };
constexpr const char* kColumnKeys[kColumns] = {"t", "u_ref", "omega_ref", "u", "omega", "t_command"};

std::string Fmt(double v, int digits = 6) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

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

// The (upper) median, reordering `v` in place (no copy: v may hold the
// intervals of a 10-million-sample log).
double MedianInPlace(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

double SecondsPerUnit(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kSeconds: return 1.0;
    case TimeUnit::kMilliseconds: return 1e-3;
    case TimeUnit::kMicroseconds: return 1e-6;
    case TimeUnit::kNanoseconds: return 1e-9;
    case TimeUnit::kAuto: return 0.0;
  }
  return 0.0;
}

PlatformLog SingleRateLog(std::vector<double> t, std::vector<double> u_ref, std::vector<double> omega_ref,
                          std::vector<double> u, std::vector<double> omega, std::string source) {
  PlatformLog log;
  log.source = std::move(source);
  log.command.t = t;
  log.command.u_ref = std::move(u_ref);
  log.command.omega_ref = std::move(omega_ref);
  log.t = std::move(t);
  log.u = std::move(u);
  log.omega = std::move(omega);
  return log;
}

std::size_t HeldCommandIndex(const CommandSeries& c, double time, std::size_t hint) {
  const std::size_t n = c.t.size();
  if (n == 0) return 0;
  std::size_t k = std::min(hint, n - 1);
  if (c.t[k] > time) {
    // Backwards: binary search on the prefix.
    const auto it = std::upper_bound(c.t.begin(), c.t.begin() + k, time);
    return it == c.t.begin() ? 0 : static_cast<std::size_t>(it - c.t.begin()) - 1;
  }
  while (k + 1 < n && c.t[k + 1] <= time) ++k;
  return k;
}

std::array<double, 2> CommandAt(const CommandSeries& c, double time, InputHold hold, std::size_t* hint) {
  if (c.t.empty()) return {0.0, 0.0};
  const std::size_t k = HeldCommandIndex(c, time, hint ? *hint : 0);
  if (hint) *hint = k;
  if (hold == InputHold::kLinear && k + 1 < c.t.size() && time > c.t[k]) {
    const double s = (time - c.t[k]) / (c.t[k + 1] - c.t[k]);
    return {c.u_ref[k] + s * (c.u_ref[k + 1] - c.u_ref[k]), c.omega_ref[k] + s * (c.omega_ref[k + 1] - c.omega_ref[k])};
  }
  return {c.u_ref[k], c.omega_ref[k]};
}

void FinishLogTimes(PlatformLog* log, double raw_base, TimeUnit unit,
                    const std::optional<std::array<double, 2>>& window, const std::string& key,
                    int header_line) {
  LogTimeBase& tb = log->time;
  const double first_command = log->command.t.empty() ? 0.0 : log->command.t.front();
  std::vector<double> steps;
  steps.reserve(log->t.size());
  for (std::size_t k = 1; k < log->t.size(); ++k) steps.push_back(log->t[k] - log->t[k - 1]);
  const double raw_step = MedianInPlace(steps);
  const bool have_steps = !steps.empty();
  steps = {};  // free it before the log is transformed
  const double raw_origin = raw_base + first_command;
  auto is_date = [](double seconds) { return seconds >= 946684800.0 && seconds < 4102444800.0; };  // 2000..2100
  const TimeUnit units[4] = {TimeUnit::kSeconds, TimeUnit::kMilliseconds, TimeUnit::kMicroseconds,
                             TimeUnit::kNanoseconds};
  tb.detected = unit == TimeUnit::kAuto;
  if (unit == TimeUnit::kAuto) {
    TimeUnit chosen = TimeUnit::kAuto;
    for (TimeUnit u : units) {
      if (is_date(raw_origin * SecondsPerUnit(u))) {
        chosen = u;
        tb.reason = std::string("the first stamp ") + Fmt(raw_origin, 13) + " is a date since the epoch in " +
                    ToString(u);
      }
    }
    if (chosen == TimeUnit::kAuto && !have_steps) {
      chosen = TimeUnit::kSeconds;
      tb.reason = "a single measurement: seconds assumed";
    }
    if (chosen == TimeUnit::kAuto) {
      double best = std::numeric_limits<double>::infinity();
      for (TimeUnit u : units) {
        const double step = raw_step * SecondsPerUnit(u);
        if (!(step >= kMinMedianInterval && step <= kMaxMedianInterval)) continue;
        const double distance = std::abs(std::log10(step / 0.01));
        if (distance < best) {
          best = distance;
          chosen = u;
        }
      }
      if (chosen == TimeUnit::kAuto) {
        throw ConfigError(log->source, header_line, key + ".time_unit",
                          "time_unit: auto cannot tell the unit of the stamps: the median step " + Fmt(raw_step) +
                              " (in the file's unit) is outside [1e-4, 1] s in s, ms, us and ns alike; give "
                              "time_unit: s | ms | us | ns");
      }
      tb.reason = std::string("median step ") + Fmt(raw_step) + " is " + Fmt(raw_step * SecondsPerUnit(chosen)) +
                  " s in " + ToString(chosen) + ", the unit that puts it nearest 10 ms";
    }
    unit = chosen;
  }
  tb.unit = unit;
  const double scale = SecondsPerUnit(unit);
  tb.origin_seconds = raw_origin * scale;
  tb.epoch = is_date(tb.origin_seconds);
  for (double& t : log->command.t) t = (t - first_command) * scale;
  for (double& t : log->t) t = (t - first_command) * scale;
  tb.median_interval = raw_step * scale;
  if (have_steps && !(tb.median_interval >= kMinMedianInterval && tb.median_interval <= kMaxMedianInterval)) {
    throw ConfigError(log->source, header_line, key + ".time_unit",
                      "the median interval between measurements is " + Fmt(tb.median_interval) + " s with time_unit " +
                          ToString(unit) + (tb.detected ? " (detected: " + tb.reason + ")" : "") +
                          "; it must lie in [1e-4, 1] s: the unit of the stamps is wrong (give time_unit: s | ms | "
                          "us | ns) or this is not a velocity log");
  }

  // Measurements before the first command have no input: dropped.
  auto keep_measurements = [&](double from, double to) {
    std::size_t a = static_cast<std::size_t>(std::lower_bound(log->t.begin(), log->t.end(), from) - log->t.begin());
    std::size_t b = static_cast<std::size_t>(std::upper_bound(log->t.begin(), log->t.end(), to) - log->t.begin());
    if (a == 0 && b == log->t.size()) return std::size_t{0};
    auto cut = [&](auto& v) {
      if (v.empty()) return;
      v.erase(v.begin() + b, v.end());
      v.erase(v.begin(), v.begin() + a);
    };
    const std::size_t dropped = log->t.size() - (b - a);
    cut(log->t);
    cut(log->u);
    cut(log->omega);
    cut(log->line);
    return dropped;
  };
  if (const std::size_t before = keep_measurements(0.0, std::numeric_limits<double>::infinity())) {
    log->notes.push_back(std::to_string(before) + " measurement(s) before the first command dropped");
  }
  if (window) {
    const double t0 = (*window)[0], t1 = (*window)[1];
    const std::size_t dropped = keep_measurements(t0, t1);
    // Commands: from the one holding at t0 to the last one at or before t1.
    CommandSeries& c = log->command;
    const std::size_t a = HeldCommandIndex(c, t0);
    std::size_t b = static_cast<std::size_t>(std::upper_bound(c.t.begin(), c.t.end(), t1) - c.t.begin());
    b = std::max(b, a + 1);
    for (auto* v : {&c.t, &c.u_ref, &c.omega_ref}) {
      v->erase(v->begin() + b, v->end());
      v->erase(v->begin(), v->begin() + a);
    }
    log->notes.push_back("window [" + Fmt(t0) + ", " + Fmt(t1) + "] s: " + std::to_string(log->t.size()) +
                         " measurements kept, " + std::to_string(dropped) + " dropped");
  }
  if (log->t.size() < (window || have_steps ? 2u : 1u)) {
    throw ConfigError(log->source, header_line, key + (window ? ".window" : ""),
                      "only " + std::to_string(log->t.size()) +
                          " measurement(s) at or after the first command" + (window ? " inside the window" : "") +
                          "; at least 2 are needed");
  }
}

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

std::string ColumnNameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.front() == ' ' || name.back() == ' ' || name.front() == '\t' || name.back() == '\t')
    return "has surrounding spaces";
  for (char c : name) {
    switch (c) {
      case '#': return "contains '#' (a comment in a CSV)";
      case ',': return "contains ',' (the CSV delimiter)";
      case ';': return "contains ';' (a CSV delimiter)";
      case '\t': return "contains a tab (a CSV delimiter)";
      case '"': case '\'': return "contains a quote";
      case '\n': case '\r': return "contains a line break";
      default: break;
    }
  }
  return "";
}

std::string FormatPlatformLog(const PlatformLog& log, const LogColumns& columns, int precision,
                              const std::vector<std::string>& comments) {
  std::string out;
  // A comment is one line: a path or name with a line break in it must not
  // start a data row.
  for (const std::string& c : comments) out += "# " + EscapeControlCharacters(c) + "\n";
  out += columns.t + "," + columns.u_ref + "," + columns.omega_ref + "," + columns.u + "," + columns.omega + "\n";
  char buffer[64];
  auto append = [&](double v, int digits) {
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, digits);
    out.append(buffer, r.ptr);
  };
  const int time_digits = precision < 9 ? 9 : precision;
  const CommandSeries& c = log.command;
  std::size_t i = 0, k = 0;  // next command, next measurement
  while (i < c.size() || k < log.size()) {
    const bool take_c = i < c.size() && (k >= log.size() || c.t[i] <= log.t[k]);
    const bool take_m = k < log.size() && (i >= c.size() || log.t[k] <= c.t[i]);
    append(take_c ? c.t[i] : log.t[k], time_digits);
    out += ',';
    if (take_c) append(c.u_ref[i], precision);
    out += ',';
    if (take_c) append(c.omega_ref[i], precision);
    out += ',';
    if (take_m) append(log.u[k], precision);
    out += ',';
    if (take_m) append(log.omega[k], precision);
    out += '\n';
    i += take_c;
    k += take_m;
  }
  return out;
}

}  // namespace cleggtune
