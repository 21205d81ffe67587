#include "cleggtune/ident/platform_log.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "cleggtune/common/config_error.h"
#include "config/yaml_reader.h"

namespace cleggtune {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() >= 2 && ((s.front() == '"' && s.back() == '"') || (s.front() == '\'' && s.back() == '\''))) {
    s = s.substr(1, s.size() - 2);
  }
  return s;
}

std::vector<std::string_view> Split(std::string_view line, char delimiter) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    cells.push_back(Trim(line.substr(start, end == std::string_view::npos ? end : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return cells;
}

bool IsBlankOrComment(std::string_view line) {
  const std::string_view s = Trim(line);
  return s.empty() || s.front() == '#';
}

}  // namespace

const char* ToString(InputHold hold) {
  return hold == InputHold::kLinear ? "linear" : "zoh";
}

bool ParseInputHold(const std::string& name, InputHold* hold) {
  if (name == "zoh") *hold = InputHold::kZeroOrderHold;
  else if (name == "linear") *hold = InputHold::kLinear;
  else return false;
  return true;
}

PlatformLog ReadPlatformLog(const std::string& path, const LogColumns& columns,
                            const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, key + ".path", "cannot open the log file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParsePlatformLog(text.str(), path, columns, key);
}

PlatformLog ParsePlatformLog(const std::string& text, const std::string& source,
                             const LogColumns& columns, const std::string& key) {
  PlatformLog log;
  log.source = source;
  std::string_view rest(text);
  int line_number = 0;
  auto next_line = [&](std::string_view* line) {
    if (rest.empty()) return false;
    const std::size_t end = rest.find('\n');
    *line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    ++line_number;
    return true;
  };

  std::string_view line;
  bool have_header = false;
  while (next_line(&line)) {
    if (!IsBlankOrComment(line)) {
      have_header = true;
      break;
    }
  }
  if (!have_header) throw ConfigError(source, 0, key, "the log has no header line (and no data)");
  const int header_line = line_number;
  char delimiter = ',';
  if (line.find(',') == std::string_view::npos) {
    if (line.find(';') != std::string_view::npos) delimiter = ';';
    else if (line.find('\t') != std::string_view::npos) delimiter = '\t';
  }
  const std::vector<std::string_view> header = Split(line, delimiter);
  std::string have;
  for (std::size_t j = 0; j < header.size(); ++j) {
    have += (j ? ", " : "") + std::string(header[j]);
  }

  const std::pair<const char*, const std::string*> wanted[5] = {
      {"t", &columns.t}, {"u_ref", &columns.u_ref}, {"omega_ref", &columns.omega_ref},
      {"u", &columns.u}, {"omega", &columns.omega}};
  int index[5];
  std::string missing;
  for (int c = 0; c < 5; ++c) {
    index[c] = -1;
    for (std::size_t j = 0; j < header.size(); ++j) {
      if (header[j] == *wanted[c].second) {
        index[c] = static_cast<int>(j);
        break;
      }
    }
    if (index[c] < 0) {
      // A hint among the columns no other quantity maps to: a close spelling
      // (a third of the name's letters; none for names under 3 letters), else
      // a column that starts with the name ('time' for 't').
      const std::string& name = *wanted[c].second;
      std::string hint, prefix_hint;
      std::size_t best = name.size() >= 3 ? (name.size() + 2) / 3 + 1 : 0;
      for (const auto& h : header) {
        bool taken = false;
        for (int o = 0; o < 5; ++o) taken = taken || (o != c && h == *wanted[o].second);
        if (taken) continue;
        const std::size_t d = yaml::EditDistance(std::string(h), name);
        if (d < best) {
          best = d;
          hint = " (did you mean '" + std::string(h) + "'?)";
        }
        if (prefix_hint.empty() && h.size() > name.size() && h.substr(0, name.size()) == name) {
          prefix_hint = " (did you mean '" + std::string(h) + "'?)";
        }
      }
      if (hint.empty()) hint = prefix_hint;
      missing += (missing.empty() ? "" : ", ") + std::string(wanted[c].first) + " = '" +
                 *wanted[c].second + "'" + hint;
    }
  }
  if (!missing.empty()) {
    throw ConfigError(source, header_line, key + ".columns",
                      "column(s) not found: " + missing + "; the file has columns: " + have +
                          " (map them with `columns: {t: ..., u_ref: ..., omega_ref: ..., u: ..., "
                          "omega: ...}`)");
  }

  std::vector<double>* targets[5] = {&log.t, &log.u_ref, &log.omega_ref, &log.u, &log.omega};
  while (next_line(&line)) {
    if (IsBlankOrComment(line)) continue;
    const std::vector<std::string_view> cells = Split(line, delimiter);
    for (int c = 0; c < 5; ++c) {
      const std::string column_key = key + ".columns." + wanted[c].first;
      const std::string what = "column '" + *wanted[c].second + "'";
      if (index[c] >= static_cast<int>(cells.size())) {
        throw ConfigError(source, line_number, column_key,
                          "the row has " + std::to_string(cells.size()) + " cells, the header " +
                              std::to_string(header.size()) + "; " + what + " is missing");
      }
      const std::string_view cell = cells[index[c]];
      double value = 0.0;
      const char* begin = cell.data();
      const char* end = cell.data() + cell.size();
      if (!cell.empty() && *begin == '+') ++begin;
      const auto [ptr, ec] = std::from_chars(begin, end, value);
      if (cell.empty() || ec != std::errc() || ptr != end) {
        throw ConfigError(source, line_number, column_key,
                          what + ": '" + std::string(cell) + "' is not a number");
      }
      if (!std::isfinite(value)) {
        throw ConfigError(source, line_number, column_key,
                          what + ": '" + std::string(cell) +
                              "' (NaN or infinite) is not allowed; drop or fill the sample");
      }
      targets[c]->push_back(value);
    }
    log.line.push_back(line_number);
    const std::size_t k = log.t.size() - 1;
    if (k > 0 && !(log.t[k] > log.t[k - 1])) {
      std::ostringstream why;
      why.precision(17);
      why << "time must be strictly increasing: t = " << log.t[k]
          << " is not greater than t = " << log.t[k - 1] << " on line " << log.line[k - 1];
      throw ConfigError(source, line_number, key + ".columns.t", why.str());
    }
  }
  if (log.t.empty()) throw ConfigError(source, header_line, key, "the log has a header but no data rows");
  return log;
}

std::string FormatPlatformLog(const PlatformLog& log, const LogColumns& columns, int precision,
                              const std::vector<std::string>& comments) {
  std::string out;
  for (const std::string& c : comments) out += "# " + c + "\n";
  out += columns.t + "," + columns.u_ref + "," + columns.omega_ref + "," + columns.u + "," +
         columns.omega + "\n";
  char buffer[64];
  auto append = [&](double v, int digits) {
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, digits);
    out.append(buffer, r.ptr);
  };
  const int time_digits = precision < 9 ? 9 : precision;
  for (std::size_t k = 0; k < log.size(); ++k) {
    append(log.t[k], time_digits);
    out += ',';
    append(log.u_ref[k], precision);
    out += ',';
    append(log.omega_ref[k], precision);
    out += ',';
    append(log.u[k], precision);
    out += ',';
    append(log.omega[k], precision);
    out += '\n';
  }
  return out;
}

}  // namespace cleggtune
