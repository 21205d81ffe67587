// The input peaks of the front CSVs (docs/tuning.md, the front_<controller>.csv
// row): a study with limits gets peak_u .. peak_dth3 and, with
// limits.wheel_speed, peak_wheel_R/L, each max_k |.| of a nominal run of the
// point, as `simulate` logs it; a study without limits has no such column.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/csv.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

constexpr double kWheelRadius = 0.1, kTrackWidth = 0.4;

// studies/pareto_ci.yaml cut to SMC and a few evaluations, with `limits`.
fs::path WriteStudy(const fs::path& dir, const std::string& limits) {
  const fs::path study = dir / "study.yaml";
  std::ofstream(study) << "name: peaks_ci\n"
                          "scenario: "
                       << (fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/paper.yaml").string()
                       << "\n"
                          "simulation: {duration: 10}\n"
                          "disturbances:\n"
                          "  - {start: 5.0, end: 5.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                       << limits
                       << "tuning: " << (fs::path(CLEGGTUNE_SOURCE_DIR) / "tuning/ci_small.yaml").string()
                       << "\n"
                          "tune: [SMC]\n";
  return study;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::size_t Column(const std::string& name) const {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  }
};

Table ReadTable(const fs::path& file) {
  std::istringstream in(ReadText(file));
  Table t;
  std::string line;
  std::getline(in, line);
  t.header = SplitCsvLine(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(SplitCsvLine(line));
  return t;
}

TEST(FrontPeaks, StudyWithLimitsCarriesThePeaksOfASimulateRun) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-peaks");
  const fs::path study = WriteStudy(dir,
                                    "limits: {wheel_speed: 6, wheel_radius: 0.1, track_width: 0.4, "
                                    "joint_velocity: 0.3}\n");
  const fs::path out = dir / "results";
  const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure --evaluations 40", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  const Table front = ReadTable(out / "front_SMC.csv");
  const std::vector<std::string> peaks = {"peak_u",    "peak_omega", "peak_dth1",   "peak_dth2",
                                          "peak_dth3", "peak_wheel_R", "peak_wheel_L"};
  // After the metrics, before on_bound.
  const std::size_t first = front.Column("peak_u");
  ASSERT_LT(first, front.header.size());
  EXPECT_EQ(front.header[first - 1], "ITAE");
  for (std::size_t i = 0; i < peaks.size(); ++i) EXPECT_EQ(front.header[first + i], peaks[i]);
  EXPECT_EQ(front.header[first + peaks.size()], "on_bound");
  // Not in evaluations.csv: --resume never sees them.
  EXPECT_EQ(ReadText(out / "evaluations.csv").find("peak_"), std::string::npos);

  // The knee's peaks are those of `simulate knee.yaml`'s logged run.
  const std::size_t knee_col = front.Column("knee");
  const auto knee = std::find_if(front.rows.begin(), front.rows.end(),
                                 [&](const std::vector<std::string>& r) { return r[knee_col] == "1"; });
  ASSERT_NE(knee, front.rows.end());
  const fs::path sim = dir / "sim";
  const Output s = RunCli("simulate '" + (out / "knee.yaml").string() + "' --out '" + sim.string() + "'", dir);
  ASSERT_EQ(s.code, 0) << s.err;
  const Table log = ReadTable(sim / "SMC_knee.csv");
  ASSERT_FALSE(log.rows.empty());
  std::vector<double> expected(peaks.size(), 0.0);
  const char* inputs[] = {"U_u", "U_omega", "U_dth1", "U_dth2", "U_dth3"};
  for (const auto& row : log.rows) {
    double U[5];
    for (int i = 0; i < 5; ++i) {
      U[i] = std::stod(row[log.Column(inputs[i])]);
      expected[static_cast<std::size_t>(i)] = std::max(expected[static_cast<std::size_t>(i)], std::abs(U[i]));
    }
    const double half = 0.5 * U[1] * kTrackWidth;
    expected[5] = std::max(expected[5], std::abs((U[0] + half) / kWheelRadius));
    expected[6] = std::max(expected[6], std::abs((U[0] - half) / kWheelRadius));
  }
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    const double v = std::stod((*knee)[first + i]);
    // The log has 10 significant digits.
    EXPECT_NEAR(v, expected[i], 1e-8 * std::max(1.0, expected[i])) << peaks[i];
  }
  // Never above the limits (the wheel scaling puts the faster wheel at its
  // limit up to rounding), and both limits bind on the low-IAE end of this
  // front: the peaks show it.
  bool wheel_binds = false, joint_binds = false;
  for (const auto& row : front.rows) {
    const double wheel =
        std::max(std::stod(row[front.Column("peak_wheel_R")]), std::stod(row[front.Column("peak_wheel_L")]));
    const double joint = std::stod(row[front.Column("peak_dth1")]);
    EXPECT_LE(wheel, 6.0 * (1 + 1e-12));
    EXPECT_LE(joint, 0.3);
    wheel_binds = wheel_binds || wheel >= 6.0 * (1 - 1e-12);
    joint_binds = joint_binds || joint == 0.3;
  }
  EXPECT_TRUE(wheel_binds);
  EXPECT_TRUE(joint_binds);
  fs::remove_all(dir);
}

TEST(FrontPeaks, WithoutWheelSpeedNoWheelColumns) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-peaks-list");
  const fs::path study = WriteStudy(dir, "limits: [2, 4, 3, 3, 3]\n");
  const fs::path out = dir / "results";
  const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure --evaluations 12", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string header = ReadText(out / "front_SMC.csv").substr(0, ReadText(out / "front_SMC.csv").find('\n'));
  EXPECT_NE(header.find(",ITAE,peak_u,peak_omega,peak_dth1,peak_dth2,peak_dth3,on_bound,"), std::string::npos) << header;
  EXPECT_EQ(header.find("wheel"), std::string::npos) << header;
  fs::remove_all(dir);
}

TEST(FrontPeaks, StudyWithoutLimitsHasTheSameFrontFileAsBefore) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-peaks-none");
  const fs::path study = WriteStudy(dir, "");
  const fs::path out = dir / "results";
  const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure --evaluations 12", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string text = ReadText(out / "front_SMC.csv");
  // The header of every front file written before the peaks.
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "rank,lambda1,kD,delta,K_Cl,IAE,ISE,TVu,TVu_D,max_error,resets,ITAE,on_bound,bounds,knee,subproblem");
  EXPECT_EQ(text.find("peak_"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
