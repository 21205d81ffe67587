// Private: how the identification outputs print numbers (summary.json,
// identified.yaml, report.md, the excite log's comments, the figures).
#pragma once

#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "schema/yaml_reader.h"

namespace cleggtune::internal {

// A number in JSON; null when it is not finite.
inline nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline nlohmann::json Array(const std::array<double, 6>& a) {
  nlohmann::json j = nlohmann::json::array();
  for (double v : a) j.push_back(Number(v));
  return j;
}

// [B1, ..., B6] as YAML reads it back.
inline std::string YamlList(const std::array<double, 6>& a) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) s += (i ? ", " : "") + yaml::FormatNumber(a[i]);
  return s + "]";
}

// `digits` significant digits for tables and figures; "—" when not finite.
inline std::string Sig(double v, int digits = 6) {
  if (!std::isfinite(v)) return "—";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace cleggtune::internal
