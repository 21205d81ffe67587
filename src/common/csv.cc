#include "cleggtune/common/csv.h"

namespace cleggtune {
namespace {

std::string_view TrimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool SplitCsvRecord(std::string_view record, const CsvDialect& dialect, std::vector<std::string_view>* fields,
                    std::deque<std::string>* scratch) {
  fields->clear();
  const char delimiter = dialect.delimiter;
  const std::size_t n = record.size();
  std::size_t i = 0;
  while (true) {
    if (dialect.trim) {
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
    if (dialect.trim) {
      field = TrimSpaces(field);
      if (dialect.single_quotes && field.size() >= 2 && field.front() == '\'' && field.back() == '\'') {
        field = field.substr(1, field.size() - 2);
      }
    }
    fields->push_back(field);
    if (end == std::string_view::npos) return true;
    i = end + 1;
  }
}

bool SplitCsvRecord(std::string_view record, std::vector<std::string>* fields, const CsvDialect& dialect) {
  std::vector<std::string_view> views;
  std::deque<std::string> scratch;
  const bool closed = SplitCsvRecord(record, dialect, &views, &scratch);
  fields->assign(views.begin(), views.end());
  return closed;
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
