#include "cleggtune/common/csv.h"

namespace cleggtune {
bool SplitCsvRecord(std::string_view record, std::vector<std::string>* fields, const CsvDialect& dialect) {
  std::vector<std::string_view> views;
  std::deque<std::string> scratch;
  const bool closed = SplitCsvRecord(record, dialect, &views, &scratch);
  fields->assign(views.begin(), views.end());
  return closed;
}

std::vector<std::string> SplitCsvLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string> fields;
  SplitCsvRecord(line, &fields);
  return fields;
}

char DetectCsvDelimiter(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return ',';
  if (header.find(';') != std::string_view::npos) return ';';
  if (header.find('\t') != std::string_view::npos) return '\t';
  return ',';
}

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += "\"\"";
    else if (c == '\n' || c == '\r') quoted += ' ';  // one record per line
    else quoted += c;
  }
  return quoted + "\"";
}

}  // namespace cleggtune
