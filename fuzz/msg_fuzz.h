// The ros2msg and CDR targets: a parsed schema's numeric fields as concrete
// paths, and a CDR message decoded by them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "ident/bag/ros2_message.h"

namespace cleggtune::fuzz {

// NumericPaths() with its array notations made concrete ("covariance[0..35]"
// -> "covariance[35]" or "[0]", "points[i]" -> "points[1]" or "[0]",
// alternately), at most `max` of them.
inline std::vector<std::string> ConcretePaths(const bag::MsgSchema& schema, std::size_t max) {
  std::vector<std::string> out;
  for (const std::string& p : schema.NumericPaths()) {
    if (out.size() >= max) break;
    const bool last = out.size() % 2 == 1;
    std::string concrete;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i] != '[') {
        concrete += p[i];
        continue;
      }
      const std::size_t close = p.find(']', i);
      if (close == std::string::npos) break;
      const std::string inside = p.substr(i + 1, close - i - 1);
      std::string index = "0";
      const std::size_t dots = inside.find("..");
      if (last && dots != std::string::npos) index = inside.substr(dots + 2);
      else if (last && inside == "i") index = "1";
      concrete += "[" + index + "]";
      i = close;
    }
    out.push_back(concrete);
  }
  return out;
}

// Decodes `data` with the fields `paths` of `schema` (the reader refuses a
// path the documented way, std::invalid_argument; Extract returns false for
// a bad message).
inline void DecodeWith(const bag::MsgSchema& schema, const std::vector<std::string>& paths,
                       const std::uint8_t* data, std::size_t size) {
  Tolerant(
      [&] {
        const bag::CdrFieldReader reader(schema, paths);
        std::vector<double> values(reader.size());
        std::string error;
        (void)reader.Extract(data, size, values.data(), &error);
      },
      Tolerance{.invalid_argument = true});
}

}  // namespace cleggtune::fuzz
