#include "cleggtune/common/csv.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"

namespace cleggtune {

std::string CsvSizeText(std::uintmax_t bytes) {
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes >= (1u << 10) && bytes % (1u << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

void CheckCsvCells(const std::vector<std::string_view>& cells, const std::vector<std::string>& header,
                   const std::string& path, int line, std::size_t max_cell_bytes) {
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (cells[c].size() <= max_cell_bytes) continue;
    const std::string name = c < header.size() ? EscapeForMessage(header[c]) : "";
    throw ConfigError(path, line, name,
                      "cell " + std::to_string(c + 1) + (name.empty() ? "" : " ('" + name + "')") + " is " +
                          std::to_string(cells[c].size()) + " bytes, longer than the " + CsvSizeText(max_cell_bytes) +
                          " a cell may have: " + QuoteExcerpt(cells[c]));
  }
}

CsvTable ReadCsvTable(InputFile& file, const CsvLimits& limits) {
  CsvTable table;
  table.path = file.path();
  std::string buffer;       // unconsumed bytes, starting at a line start
  std::uint64_t offset = 0;  // byte offset of buffer[0] in the file
  int line = 0;
  std::vector<std::string_view> views;
  std::deque<std::string> scratch;
  char block[1 << 16];
  const auto take = [&](std::string_view text) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    if (text.empty() && line > 1) return;
    scratch.clear();
    SplitCsvRecord(text, CsvDialect{}, &views, &scratch);
    CheckCsvCells(views, table.header, table.path, line, limits.max_cell_bytes);
    if (line == 1) {
      table.header.assign(views.begin(), views.end());
    } else {
      table.rows.emplace_back(views.begin(), views.end());
      table.lines.push_back(line);
    }
  };
  std::size_t scan = 0;  // bytes of `buffer` known to hold no line break
  while (true) {
    const std::size_t nl = buffer.find('\n', scan);
    if (nl != std::string::npos) {
      if (nl > limits.max_line_bytes) scan = nl;  // reported below
      else {
        take(std::string_view(buffer).substr(0, nl));
        buffer.erase(0, nl + 1);
        offset += nl + 1;
        scan = 0;
        continue;
      }
    } else {
      scan = buffer.size();
    }
    if (scan > limits.max_line_bytes) {
      throw ConfigError(table.path, line + 1, "",
                        "line " + std::to_string(line + 1) + " (at byte offset " + std::to_string(offset) +
                            ") is longer than the " + CsvSizeText(limits.max_line_bytes) +
                            " a line may have; stopped reading there: " + QuoteExcerpt(buffer));
    }
    ssize_t got;
    do {
      got = ::read(file.fd(), block, sizeof block);
    } while (got < 0 && errno == EINTR);
    if (got < 0) {
      throw ConfigError(table.path, line, "", std::string("cannot read: ") + std::strerror(errno));
    }
    if (got == 0) {
      if (!buffer.empty()) {
        take(buffer);
        offset += buffer.size();
        buffer.clear();
      }
      break;
    }
    buffer.append(block, static_cast<std::size_t>(got));
  }
  if (line == 0) throw ConfigError(table.path, 0, "", "the file is empty (expected a CSV header line)");
  return table;
}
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
