#include "cleggtune/common/number_format.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace cleggtune {
namespace {

// snprintf of one double with a precision: into a stack buffer when it fits
// (every "%g" does), else sized exactly (a "%f" of 1e300 has 300 digits).
void AppendFormatted(std::string& out, const char* format, int digits, double v) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof buffer, format, digits, v);
  if (n < 0) return;
  if (static_cast<std::size_t>(n) < sizeof buffer) {
    out.append(buffer, static_cast<std::size_t>(n));
    return;
  }
  const std::size_t start = out.size();
  out.resize(start + static_cast<std::size_t>(n) + 1);
  std::snprintf(out.data() + start, static_cast<std::size_t>(n) + 1, format, digits, v);
  out.resize(start + static_cast<std::size_t>(n));
}

}  // namespace

void AppendSignificant(std::string& out, double v, int digits) { AppendFormatted(out, "%.*g", digits, v); }

std::string Significant(double v, int digits) {
  std::string s;
  AppendSignificant(s, v, digits);
  return s;
}

std::string Significant(double v, int digits, std::string_view non_finite) {
  return std::isfinite(v) ? Significant(v, digits) : std::string(non_finite);
}

std::string Fixed(double v, int digits) {
  std::string s;
  AppendFormatted(s, "%.*f", digits, v);
  return s;
}

std::string Fixed(double v, int digits, std::string_view non_finite) {
  return std::isfinite(v) ? Fixed(v, digits) : std::string(non_finite);
}

std::string ShortestRoundTrip(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

void AppendShortest(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
  } else {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
    out.append(buffer, result.ptr);
  }
}

std::string YamlNumber(double value) {
  std::string s = ShortestRoundTrip(value);
  if (s == "inf") return ".inf";
  if (s == "-inf") return "-.inf";
  if (s == "nan" || s == "-nan") return ".nan";
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

}  // namespace cleggtune
