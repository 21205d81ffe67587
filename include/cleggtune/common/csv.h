// CSV records as cleggtune reads and writes them (RFC 4180): fields are
// separated by a delimiter; a field that starts with '"' is quoted and runs
// to the closing '"', with "" standing for one '"' and delimiters and line
// breaks inside being data. A quote inside an unquoted field is an ordinary
// character, and text between a closing quote and the next delimiter is not
// part of the field (RFC 4180 allows neither; both are read leniently).
//
// The one splitter serves the identification logs (streamed, trimmed, any
// delimiter), the tuning archive evaluations.csv, the front CSVs (compare,
// pick) and plant_samples.csv; the one field quoter serves their writers.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace cleggtune {

class InputFile;

// Every CSV cleggtune reads has a longest line and a longest cell
// (docs/failure.md): a reader stops at the first line over the cap without
// reading the rest of the file, and a message quotes a bounded excerpt.
inline constexpr std::size_t kMaxCsvLineBytes = 1u << 20;  // 1 MiB per line (record)
inline constexpr std::size_t kMaxCsvCellBytes = 64u << 10;  // 64 KiB per cell
// The files of a results directory that pick, compare and the reports read
// back (fronts, plant samples): a 10000-point front is about 3 MB.
inline constexpr std::uintmax_t kMaxResultsCsvBytes = 64u << 20;  // 64 MiB

struct CsvLimits {
  std::size_t max_line_bytes = kMaxCsvLineBytes;
  std::size_t max_cell_bytes = kMaxCsvCellBytes;
};

// "1 MiB", "64 KiB", "100 bytes": a cap as messages state it.
std::string CsvSizeText(std::uintmax_t bytes);

// A comma-separated file read whole: the header and each data row with the
// line it is on (blank lines skipped). One record per line, as cleggtune's
// writers make them (CsvField keeps every record on one line).
struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  // 1-based line of each row
};

// Reads `file` line by line with the limits: a line longer than
// max_line_bytes is refused as soon as that many bytes are buffered (the rest
// of the file is not read), and so is a cell longer than max_cell_bytes.
// Throws ConfigError(path, line, column name, ...) with the byte offset of
// the line and a bounded excerpt; an empty file is an error too.
CsvTable ReadCsvTable(InputFile& file, const CsvLimits& limits = {});

// Throws ConfigError(path, line, ...) when one of `cells` is longer than
// `max_cell_bytes` (`header` names the column when it has one).
void CheckCsvCells(const std::vector<std::string_view>& cells, const std::vector<std::string>& header,
                   const std::string& path, int line, std::size_t max_cell_bytes);

struct CsvDialect {
  char delimiter = ',';
  // Spaces and tabs around a field are not part of it (nor a '\r' at the end
  // of an unquoted field, as a CRLF file leaves it), and a quoted field may
  // follow spaces. Off: every byte between delimiters belongs to the field.
  bool trim = false;
  // With `trim`: a field written in single quotes, 'like this', loses them.
  bool single_quotes = false;
};

// Splits one record (without its line break) into `fields`. The views point
// into `record` or, for quoted fields with "" escapes, into strings appended
// to `scratch` (which must outlive the views; clear it between records).
// Returns false when a quoted field is not closed: that field then runs to
// the end of the record.
inline bool SplitCsvRecord(std::string_view record, const CsvDialect& dialect,
                           std::vector<std::string_view>* fields, std::deque<std::string>* scratch);
// The same into strings.
bool SplitCsvRecord(std::string_view record, std::vector<std::string>* fields, const CsvDialect& dialect = {});

// A line as std::getline returns it, split with the default dialect; a '\r'
// at its end (a CRLF file) is dropped first. An unclosed quote runs to the
// end of the line. For the comma-separated files cleggtune writes and reads
// back (fronts, plant samples).
std::vector<std::string> SplitCsvLine(std::string_view line);

// The delimiter of a file, decided on its header line: ',' when the line has
// a comma; otherwise ';' or a tab when it has one (in that order); else ','.
char DetectCsvDelimiter(std::string_view header);

// `text` as one field of a comma-separated record: as it is unless it holds
// ',', '"' or a line break; then quoted, with '"' doubled and each line break
// (\n or \r) replaced by a space, so that every record stays on one line.
std::string CsvField(std::string_view text);


// ---- inline: the log reader splits every row --------------------------------

namespace internal {
inline std::string_view TrimCsvSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace internal

inline bool SplitCsvRecord(std::string_view record, const CsvDialect& dialect,
                           std::vector<std::string_view>* fields, std::deque<std::string>* scratch) {
  fields->clear();
  // Locals: the pushes below could alias `dialect` for the compiler.
  const char delimiter = dialect.delimiter;
  const bool trim = dialect.trim, single_quotes = dialect.single_quotes;
  const std::size_t n = record.size();
  std::size_t i = 0;
  while (true) {
    if (trim) {
      while (i < n && (record[i] == ' ' || record[i] == '\t') && record[i] != delimiter) ++i;
    }
    if (i < n && record[i] == '"') {
      // A quoted field: up to the closing quote; "" is one quote.
      std::size_t j = i + 1;
      bool escaped = false;
      while (j < n) {
        if (record[j] == '"') {
          if (j + 1 < n && record[j + 1] == '"') {
            escaped = true;
            j += 2;
            continue;
          }
          break;
        }
        ++j;
      }
      const bool closed = j < n;
      std::string_view inner = record.substr(i + 1, (closed ? j : n) - i - 1);
      if (escaped) {
        std::string unescaped;
        unescaped.reserve(inner.size());
        for (std::size_t k = 0; k < inner.size(); ++k) {
          unescaped += inner[k];
          if (inner[k] == '"' && k + 1 < inner.size() && inner[k + 1] == '"') ++k;
        }
        scratch->push_back(std::move(unescaped));
        inner = scratch->back();
      }
      fields->push_back(inner);
      if (!closed) return false;
      // Whatever follows the closing quote up to the delimiter is dropped.
      const std::size_t end = record.find(delimiter, j);
      if (end == std::string_view::npos) return true;
      i = end + 1;
      continue;
    }
    const std::size_t end = record.find(delimiter, i);
    std::string_view field = record.substr(i, end == std::string_view::npos ? end : end - i);
    if (trim) {
      field = internal::TrimCsvSpaces(field);
      if (single_quotes && field.size() >= 2 && field.front() == '\'' && field.back() == '\'') {
        field = field.substr(1, field.size() - 2);
      }
    }
    fields->push_back(field);
    if (end == std::string_view::npos) return true;
    i = end + 1;
  }
}

}  // namespace cleggtune
