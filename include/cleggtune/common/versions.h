// The versions cleggtune was built with (and, for NLopt, runs with): for
// `cleggtune --version` and bug reports. Cheap: no subprocess, no I/O.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace cleggtune {

// {"cleggtune", "0.1.0"}, {"SUNDIALS", "6.4.1"}, {"NLopt", "2.7.1"},
// {"Ceres", "2.1.0"}, {"Eigen", "3.4.0"}, {"nlohmann_json", "3.11.2"}, in
// that order.
std::vector<std::pair<std::string, std::string>> ComponentVersions();

}  // namespace cleggtune
