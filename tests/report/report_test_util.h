// Shared by the tests of tests/report: a short study (4 s, small grids) and
// a temporary directory / subprocess helper.
#pragma once

#include "test_util/cli_runner.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace cleggtune::testing_util {

namespace fs = std::filesystem;

// Corners at 1, 2, 3 s and a disturbance at [1.5, 1.7) s, gains that settle
// on every platform variant, and a reproduce block with tiny sweeps.
inline const char* kShortReproduceStudy = R"(name: short_repro
simulation: {sample_time: 0.01, duration: 4, integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}}
reference: {type: inclined_square, side: 0.2, tilt_deg: 20, edge_time: 1}
disturbances:
  - {start: 1.5, end: 1.7, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}
reproduce:
  integrator: study
  tail_window: 1
  stability_map: {lambda1: {min: 1, max: 100, points: 4}, kD: {min: 0.1, max: 10, points: 3}}
  k_cl: [0, 0.5, 1]
  sample_times: [0.01, 0.02]
  noise_levels: [0, 1.0e-3]
  saturation: {levels: [0, 0.5]}
  monte_carlo: {runs: 4, band: 0.2, seed: 3}
)";

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("cleggtune-report-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" +
             info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  fs::path path_;
};

}  // namespace cleggtune::testing_util
