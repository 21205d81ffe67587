// CSV records as cleggtune reads and writes them (RFC 4180): fields are
// separated by a delimiter; a field that starts with '"' is quoted and runs
// to the closing '"', with "" standing for one '"' and delimiters and line
// breaks inside being data. A quote inside an unquoted field is an ordinary
// character, and text between a closing quote and the next delimiter is not
// part of the field (RFC 4180 allows neither; both are read leniently).
//
// The one splitter serves the identification logs (streamed, trimmed, any
// delimiter), the tuning archive evaluations.csv and the front CSVs; the one
// field quoter serves their writers.
#pragma once

#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace cleggtune {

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
bool SplitCsvRecord(std::string_view record, const CsvDialect& dialect, std::vector<std::string_view>* fields,
                    std::deque<std::string>* scratch);
// The same into strings.
bool SplitCsvRecord(std::string_view record, std::vector<std::string>* fields, const CsvDialect& dialect = {});

// The delimiter of a file, decided on its header line: ',' when the line has
// a comma; otherwise ';' or a tab when it has one (in that order); else ','.
char DetectCsvDelimiter(std::string_view header);

// `text` as one field of a comma-separated record: as it is unless it holds
// ',', '"' or a line break; then quoted, with '"' doubled and each line break
// (\n or \r) replaced by a space, so that every record stays on one line.
std::string CsvField(std::string_view text);

}  // namespace cleggtune
