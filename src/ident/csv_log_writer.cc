// The CSV writer of identification logs (what `excite` writes and the CSV
// reader reads back) and the rule for column names that survive the round
// trip.
#include <charconv>
#include <string>
#include <vector>

#include "cleggtune/common/excerpt.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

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
