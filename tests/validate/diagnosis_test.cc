// The diagnosis (validate/diagnosis.h) on the closed-loop fixtures of
// tests/data/validate (written by the npm MCAP / CDR writer from simulate
// runs of known truths, fixtures.json): inside.mcap is the model itself,
// outside.mcap has B1, B2 x 1.2 and a 0.06 s latency the model lacks.
#include "cleggtune/validate/diagnosis.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/identification.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

const std::string kDir = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/validate/";

const nlohmann::json& Manifest() {
  static const nlohmann::json j = [] {
    std::ifstream in(kDir + "fixtures.json");
    return nlohmann::json::parse(in);
  }();
  return j;
}

// The model under test, as validate reads it from identified.yaml.
ValidatedModel ModelUnderTest() {
  const YAML::Node y = YAML::LoadFile(std::string(CLEGGTUNE_SOURCE_DIR) + "/results/identify_platform/identified.yaml");
  ValidatedModel m;
  for (std::size_t i = 0; i < 6; ++i) m.B[i] = y["plant"]["B"][i].as<double>();
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = 0; j < 6; ++j) m.covariance[i][j] = y["identification"]["covariance"][i][j].as<double>();
  m.has_covariance = true;
  m.input_delay = y["plant"]["input_delay"].as<double>();
  m.input_delay_std = 0.0;  // fixed in that file
  m.residual_std = {y["identification"]["measurement_noise"]["u_std"].as<double>(),
                    y["identification"]["measurement_noise"]["omega_std"].as<double>()};
  return m;
}

PlatformLog Recording(const std::string& name, const BagLogOptions& options = {}) {
  return ReadBagLog(kDir + name + ".mcap", options, "logs[0]");
}

const ParameterCheck& Check(const Diagnosis& d, const std::string& name) {
  for (const ParameterCheck& c : d.checks)
    if (c.name == name) return c;
  throw std::out_of_range("no check " + name);
}

// One diagnosis per fixture (each a refit of a few seconds), with identify's
// defaults and the delay estimated, as validate runs it.
const Diagnosis& Diagnosed(const std::string& name) {
  static std::map<std::string, Diagnosis> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    IdentificationOptions options;
    options.estimate_input_delay = true;
    it = cache.emplace(name, DiagnoseModel({Recording(name)}, ModelUnderTest(), options)).first;
  }
  return it->second;
}

std::array<double, 6> TruthB(const std::string& name) {
  std::array<double, 6> b{};
  for (std::size_t i = 0; i < 6; ++i) b[i] = Manifest()["fixtures"][name]["truth"]["B"][i].get<double>();
  return b;
}

TEST(Diagnosis, ModelUnderTestIsTheInsideTruth) {
  // The fixture's truth is the very model (a guard against a stale fixture).
  EXPECT_EQ(TruthB("inside"), ModelUnderTest().B);
  EXPECT_EQ(Manifest()["fixtures"]["inside"]["truth"]["input_delay"].get<double>(), 0.0);
  const std::array<double, 6> out = TruthB("outside"), in = TruthB("inside");
  EXPECT_DOUBLE_EQ(out[0], 1.2 * in[0]);
  EXPECT_DOUBLE_EQ(out[1], 1.2 * in[1]);
  for (std::size_t i = 2; i < 6; ++i) EXPECT_EQ(out[i], in[i]);
  EXPECT_EQ(Manifest()["fixtures"]["outside"]["truth"]["input_delay"].get<double>(), 0.06);
}

TEST(Diagnosis, InsideRecordingMovesNothing) {
  const Diagnosis& d = Diagnosed("inside");
  ASSERT_TRUE(d.ran) << d.why_not;
  EXPECT_TRUE(d.moved.empty()) << d.summary;
  EXPECT_EQ(d.next_step, "none");
  ASSERT_EQ(d.checks.size(), 9u);
  const std::array<double, 6> truth = TruthB("inside");
  for (std::size_t i = 0; i < 6; ++i) {
    const ParameterCheck& c = d.checks[i];
    EXPECT_EQ(c.name, kParameterNames[i]);
    EXPECT_FALSE(c.moved) << c.name << " z " << c.z;
    if (!c.tested) continue;
    // The refit is within its interval of the truth, at the rule's width
    // (3 stds: six 95 % intervals would all hold only 74 % of the time).
    EXPECT_LE(std::abs(c.refit - truth[i]), kMovedZ * c.refit_std) << c.name << " " << c.refit;
    EXPECT_LE(c.z, kMovedZ);
  }
  EXPECT_TRUE(Check(d, "B1").tested);
  EXPECT_TRUE(Check(d, "B2").tested);
  EXPECT_TRUE(Check(d, "B4").tested);
  EXPECT_TRUE(Check(d, "B6").tested);
  const ParameterCheck& delay = Check(d, "input_delay");
  EXPECT_TRUE(delay.tested);
  EXPECT_FALSE(delay.moved);
  EXPECT_LE(delay.refit, delay.refit_ci95[1]);
  EXPECT_LE(delay.refit_ci95[0], 0.0 + 1e-12);  // the truth (0) inside the refit's interval
  // The recording's odometry noise (0.0033 m/s, 0.0069 rad/s, fixtures.json) is
  // below the model's plain residual std: the noise did not move.
  EXPECT_FALSE(Check(d, "noise_u").moved);
  EXPECT_FALSE(Check(d, "noise_omega").moved);
  EXPECT_NEAR(Check(d, "noise_u").refit, Manifest()["odometry_noise_std"]["u"].get<double>(), 3e-4);
  EXPECT_NEAR(Check(d, "noise_omega").refit, Manifest()["odometry_noise_std"]["omega"].get<double>(), 7e-4);
  EXPECT_NE(d.summary.find("Nothing moved"), std::string::npos) << d.summary;
}

TEST(Diagnosis, OutsideRecordingMovesTheLatencyAndTheChangedB) {
  const Diagnosis& d = Diagnosed("outside");
  ASSERT_TRUE(d.ran) << d.why_not;
  // Exactly what the truth changed: B1, B2 (x 1.2) and the latency.
  EXPECT_EQ(d.moved, (std::vector<std::string>{"B1", "B2", "input_delay"})) << d.summary;
  EXPECT_EQ(d.next_step, "re-identify");
  const double truth_delay = Manifest()["fixtures"]["outside"]["truth"]["input_delay"].get<double>();
  const ParameterCheck& delay = Check(d, "input_delay");
  EXPECT_TRUE(std::isinf(delay.z) || delay.z > kMovedZ) << delay.z;
  EXPECT_LE(delay.refit_ci95[0], truth_delay);
  EXPECT_GE(delay.refit_ci95[1], truth_delay);
  const std::array<double, 6> truth = TruthB("outside");
  for (std::size_t i : {0u, 1u}) {
    const ParameterCheck& c = d.checks[i];
    EXPECT_GT(c.z, 10.0) << c.name;
    EXPECT_NEAR(c.refit, truth[i], 0.02 * truth[i]) << c.name;  // the refit finds the 20 % change
  }
  EXPECT_NE(d.summary.find("re-identify"), std::string::npos) << d.summary;
  EXPECT_NE(d.summary.find("input_delay"), std::string::npos) << d.summary;
}

TEST(Diagnosis, NextStepFollowsTheMetricsWhenNothingMoved) {
  // The first 20 s of the inside recording (a refit of its own).
  BagLogOptions window;
  window.window = std::array<double, 2>{0.0, 20.0};
  const std::vector<PlatformLog> logs{Recording("inside", window)};
  IdentificationOptions options;
  options.estimate_input_delay = false;  // (the delay profile is most of a refit's time)
  const ValidatedModel model = ModelUnderTest();
  const Diagnosis worse = DiagnoseModel(logs, model, options, MetricsOutcome::kOutsideWorse);
  ASSERT_TRUE(worse.ran) << worse.why_not;
  EXPECT_TRUE(worse.moved.empty()) << worse.summary;
  EXPECT_EQ(worse.next_step, "retune");

  // A model that claims less noise than the recording has: the noise moved.
  ValidatedModel quiet = model;
  quiet.residual_std = {0.001, 0.002};
  const Diagnosis noisy = DiagnoseModel(logs, quiet, options, MetricsOutcome::kOutsideWorse);
  ASSERT_TRUE(noisy.ran) << noisy.why_not;
  EXPECT_EQ(noisy.moved, (std::vector<std::string>{"noise_u", "noise_omega"})) << noisy.summary;
  EXPECT_EQ(noisy.next_step, "widen the robust spread");
}

TEST(Diagnosis, ChecksThatCannotBeMadeAreNotTested) {
  BagLogOptions window;
  window.window = std::array<double, 2>{0.0, 20.0};
  ValidatedModel model = ModelUnderTest();
  model.residual_std = {NAN, NAN};  // a model file without measurement noise
  IdentificationOptions options;
  options.estimate_input_delay = false;  // the delay held at 0
  options.fixed[2] = true;               // B3 held at the model's value
  options.fixed_value[2] = model.B[2];
  const Diagnosis d = DiagnoseModel({Recording("inside", window)}, model, options);
  ASSERT_TRUE(d.ran) << d.why_not;
  for (const char* name : {"B3", "input_delay", "noise_u", "noise_omega"}) {
    const ParameterCheck& c = Check(d, name);
    EXPECT_FALSE(c.tested) << name;
    EXPECT_FALSE(c.moved) << name;
    EXPECT_TRUE(std::isnan(c.z)) << name;
    EXPECT_FALSE(c.note.empty()) << name;
  }
  EXPECT_TRUE(Check(d, "B1").tested);
  EXPECT_TRUE(d.moved.empty()) << d.summary;
  EXPECT_EQ(d.next_step, "none");
  EXPECT_NE(d.summary.find("Not tested: B3 (held fixed"), std::string::npos) << d.summary;
  EXPECT_NE(d.summary.find("noise_u (the model reports no measurement noise)"), std::string::npos) << d.summary;
}

TEST(Diagnosis, TooShortRecordingDoesNotRun) {
  BagLogOptions window;
  window.window = std::array<double, 2>{0.0, 0.5};  // 51 measurements, 35 to fit on
  const Diagnosis d = DiagnoseModel({Recording("inside", window)}, ModelUnderTest(), IdentificationOptions{});
  EXPECT_FALSE(d.ran);
  EXPECT_NE(d.why_not.find("too short"), std::string::npos) << d.why_not;
  EXPECT_NE(d.why_not.find("at least 100"), std::string::npos) << d.why_not;
  EXPECT_TRUE(d.checks.empty());
  EXPECT_EQ(d.next_step, "none");
  EXPECT_NE(d.summary.find("too short"), std::string::npos);
}

TEST(Diagnosis, RecordingWithoutCommandsDoesNotRun) {
  PlatformLog log = Recording("inside");
  log.command = CommandSeries{};
  const Diagnosis d = DiagnoseModel({log}, ModelUnderTest(), IdentificationOptions{});
  EXPECT_FALSE(d.ran);
  EXPECT_NE(d.why_not.find("no commands"), std::string::npos) << d.why_not;
}

TEST(Diagnosis, InvalidArgumentsThrow) {
  const PlatformLog log = Recording("inside", BagLogOptions{});
  EXPECT_THROW(DiagnoseModel({}, ModelUnderTest(), IdentificationOptions{}), std::invalid_argument);
  ValidatedModel bad = ModelUnderTest();
  bad.B[0] = NAN;
  EXPECT_THROW(DiagnoseModel({log}, bad, IdentificationOptions{}), std::invalid_argument);
  bad = ModelUnderTest();
  bad.input_delay_std = -1.0;
  EXPECT_THROW(DiagnoseModel({log}, bad, IdentificationOptions{}), std::invalid_argument);
  IdentificationOptions options;
  options.validation_fraction = 2.0;
  EXPECT_THROW(DiagnoseModel({log}, ModelUnderTest(), options), std::invalid_argument);
}

// The bag reader reads what the independent writer wrote: every topic of each
// fixture against the simulate log rows kept in fixtures.json.
TEST(ValidateFixtures, BagReaderReadsTheSimulateLog) {
  for (const std::string name : {"inside", "outside"}) {
    SCOPED_TRACE(name);
    const nlohmann::json& f = Manifest()["fixtures"][name];
    const std::int64_t t0 = std::stoll(Manifest()["t0_ns"].get<std::string>());
    std::vector<BagSeriesRequest> requests(5);
    requests[0].topic = "/odom";
    requests[0].fields = {"pose.pose.position.x", "pose.pose.position.y", "pose.pose.orientation.z",
                          "pose.pose.orientation.w", "twist.twist.linear.x", "twist.twist.angular.z"};
    requests[1].topic = "/joint_states";
    requests[1].fields = {"position[0]", "position[1]", "position[2]"};
    requests[2].topic = "/cmd_vel";
    requests[2].fields = {"linear.x", "angular.z"};
    requests[3].topic = "/arm_controller/commands";
    requests[3].fields = {"data[0]", "data[1]", "data[2]"};
    requests[4].topic = "/ee_target";
    requests[4].fields = {"point.x", "point.y", "point.z"};
    BagInfo info;
    const std::vector<BagSeries> s = ReadBagSeries(kDir + name + ".mcap", requests, "", {}, &info);
    EXPECT_EQ(info.compression, "zstd");
    const std::size_t n = f["samples"].get<std::size_t>();
    for (const BagSeries& series : s) ASSERT_EQ(series.stamp_ns.size(), n) << series.topic;
    EXPECT_TRUE(s[0].header_stamps);
    EXPECT_FALSE(s[2].header_stamps);  // Twist: the log time
    // Every message of every topic at its control instant t_k = k Ts (integer ns).
    for (const BagSeries& series : s)
      for (std::size_t k = 0; k < n; ++k)
        ASSERT_EQ(series.stamp_ns[k], t0 + static_cast<std::int64_t>(k) * 10'000'000) << series.topic << " " << k;
    for (const nlohmann::json& row : f["rows"]) {
      const std::size_t k = row["k"].get<std::size_t>();
      const auto v = [&](const char* c) { return row[c].get<double>(); };
      const std::int64_t stamp = t0 + std::llround(v("t") * 1e9);
      for (const BagSeries& series : s) EXPECT_EQ(series.stamp_ns[k], stamp) << series.topic << " " << k;
      // Positions, joints, commands and the target: the log's doubles exactly.
      EXPECT_EQ(s[0].values[0][k], v("x"));
      EXPECT_EQ(s[0].values[1][k], v("y"));
      EXPECT_NEAR(2.0 * std::atan2(s[0].values[2][k], s[0].values[3][k]), v("psi"), 1e-12);
      EXPECT_EQ(s[0].values[4][k], v("odom_u"));
      EXPECT_EQ(s[0].values[5][k], v("odom_omega"));
      // The twist is the log's u, omega plus the odometry noise (< 6 std).
      EXPECT_NEAR(s[0].values[4][k], v("u"), 6 * Manifest()["odometry_noise_std"]["u"].get<double>());
      EXPECT_NEAR(s[0].values[5][k], v("omega"), 6 * Manifest()["odometry_noise_std"]["omega"].get<double>());
      EXPECT_EQ(s[1].values[0][k], v("theta1"));
      EXPECT_EQ(s[1].values[1][k], v("theta2"));
      EXPECT_EQ(s[1].values[2][k], v("theta3"));
      EXPECT_EQ(s[2].values[0][k], v("U_u"));
      EXPECT_EQ(s[2].values[1][k], v("U_omega"));
      EXPECT_EQ(s[3].values[0][k], v("U_dth1"));
      EXPECT_EQ(s[3].values[1][k], v("U_dth2"));
      EXPECT_EQ(s[3].values[2][k], v("U_dth3"));
      EXPECT_EQ(s[4].values[0][k], v("hd_x"));
      EXPECT_EQ(s[4].values[1][k], v("hd_y"));
      EXPECT_EQ(s[4].values[2][k], v("hd_z"));
    }
    // As an identification log: the commands and the odometry twist, every sample.
    const PlatformLog log = Recording(name);
    EXPECT_EQ(log.command.size(), n);
    EXPECT_EQ(log.size(), n);
    EXPECT_EQ(log.command.t.front(), 0.0);
    EXPECT_NEAR(log.t.back(), f["duration"].get<double>(), 1e-9);
  }
}

// The fixtures are what the committed truth studies simulate: the rows kept in
// fixtures.json against a fresh `cleggtune simulate` of each (to the
// integrator's rounding, should the loop's arithmetic change by an ulp).
TEST(ValidateFixtures, ComeFromTheTruthStudies) {
  const std::filesystem::path dir = testing_util::FreshTestDirectory("validate-fixtures");
  for (const std::string name : {"inside", "outside"}) {
    SCOPED_TRACE(name);
    const std::filesystem::path out = dir / name;
    const testing_util::Output o =
        testing_util::RunCli("simulate '" + kDir + "truth_" + name + ".yaml' --out '" + out.string() + "'", dir);
    ASSERT_EQ(o.code, 0) << o.err;
    std::istringstream csv(testing_util::ReadText(out / "SMC_Clegg.csv"));
    std::string line;
    std::getline(csv, line);
    std::vector<std::string> header;
    for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
    std::vector<std::vector<double>> rows;
    while (std::getline(csv, line)) {
      std::vector<double> row;
      for (std::istringstream r(line); std::getline(r, line, ',');) row.push_back(std::stod(line));
      rows.push_back(std::move(row));
    }
    const nlohmann::json& f = Manifest()["fixtures"][name];
    ASSERT_EQ(rows.size(), f["samples"].get<std::size_t>());
    for (const nlohmann::json& kept : f["rows"]) {
      const std::size_t k = kept["k"].get<std::size_t>();
      for (const auto& [column, value] : kept.items()) {
        if (column == "k" || column.rfind("odom_", 0) == 0) continue;
        const auto at = std::find(header.begin(), header.end(), column);
        ASSERT_NE(at, header.end()) << column;
        const double v = value.get<double>();
        EXPECT_NEAR(rows[k][static_cast<std::size_t>(at - header.begin())], v, 1e-9 * (1.0 + std::abs(v)))
            << column << " row " << k;
      }
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune
