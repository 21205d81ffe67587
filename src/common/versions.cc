#include "cleggtune/common/versions.h"

#include <nlopt.h>
#include <sundials/sundials_config.h>

#include <Eigen/Core>
#include <ceres/version.h>
#include <nlohmann/json.hpp>

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune {

std::vector<std::pair<std::string, std::string>> ComponentVersions() {
  auto dotted = [](int a, int b, int c) {
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  };
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);  // the library loaded, not the header
  return {
      {"cleggtune", CLEGGTUNE_VERSION},
      {"SUNDIALS", SUNDIALS_VERSION},
      {"NLopt", dotted(major, minor, bugfix)},
      {"Ceres", dotted(CERES_VERSION_MAJOR, CERES_VERSION_MINOR, CERES_VERSION_REVISION)},
      {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"nlohmann_json",
       dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)},
  };
}

}  // namespace cleggtune
