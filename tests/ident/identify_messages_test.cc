// identify's messages for three mistakes a new user makes (issue 25 item 6):
// the command and odometry topics given the other way round, a window that
// reaches past the log, and the intervals of a fit that is not usable. The
// hostile inputs are the shipped bag fixtures (tests/data/bags, written by
// the npm MCAP writer and python's sqlite3) used wrongly, and CSV logs and
// results built here.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/log_source.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

const std::string kBags = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

class IdentifyMessages : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-ident-messages"); }
  void TearDown() override { fs::remove_all(dir_); }

  struct Output {
    int code = -1;
    std::string out, err;
  };
  Output Run(const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && '" + std::string(CLEGGTUNE_CLI) + "' " + args + " > '" +
                            (dir_ / "stdout").string() + "' 2> '" + (dir_ / "stderr").string() + "'";
    const int status = std::system(cmd.c_str());
    Output o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = Slurp(dir_ / "stdout");
    o.err = Slurp(dir_ / "stderr");
    return o;
  }
  // The files of the test directory (nothing else may appear on an error).
  std::set<std::string> Files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    names.erase("stdout");
    names.erase("stderr");
    return names;
  }
  fs::path dir_;
};

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---- swapped topics ----

TEST(SwappedTopics, TheCommandTopicIsAnOdometryAndTheOdometryTopicATwist) {
  BagLogOptions swapped;
  swapped.command_topic = "/odom";
  swapped.odometry_topic = "/cmd_vel";
  // Both storages: MCAP and a rosbag2 sqlite3 directory.
  for (const std::string& bag : {kBags + "short_plain.mcap", kBags + "short_sqlite"}) {
    const std::string e = ErrorOf([&] { ReadBagLog(bag, swapped, "logs[0]"); });
    EXPECT_CONTAINS(e, bag + ": logs[0].topics: command and odometry topics swapped? topics.command /odom is a "
                             "nav_msgs/msg/Odometry (a measurement type) and topics.odometry /cmd_vel is a "
                             "geometry_msgs/msg/Twist (a command type); give topics: {command: /cmd_vel, "
                             "odometry: /odom}");
    EXPECT_EQ(e.find("no default fields"), std::string::npos) << e;
  }
}

TEST(SwappedTopics, AnOdometryCommandWithoutATwistOdometryIsNotCalledSwapped) {
  // The odometry topic is not a command type (here: not in the bag): the
  // reader's own message stands.
  BagLogOptions odd;
  odd.command_topic = "/odom";
  odd.odometry_topic = "/missing";
  const std::string e = ErrorOf([&] { ReadBagLog(kBags + "short_plain.mcap", odd, "logs[0]"); });
  EXPECT_CONTAINS(e, "logs[0].fields: topic /odom is a nav_msgs/msg/Odometry, which has no default fields");
  EXPECT_EQ(e.find("swapped"), std::string::npos) << e;
}

TEST_F(IdentifyMessages, SwappedTopicsExitWithCode2AndWriteNothing) {
  Write(dir_ / "swapped.yaml", "name: swapped\nlogs:\n  - path: " + kBags +
                                   "short_plain.mcap\n    topics: {command: /odom, odometry: /cmd_vel}\n");
  const auto before = Files();
  const Output o = Run("identify swapped.yaml --out out");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "logs[0].topics: command and odometry topics swapped?");
  EXPECT_EQ(Files(), before);
}

// ---- a window past the log ----

TEST_F(IdentifyMessages, AWindowPastTheEndOfA20SecondBagIsAnErrorAtItsLine) {
  // README's window on the 20-s fixture.
  Write(dir_ / "window.yaml", "name: window\nlogs:\n  - path: " + kBags +
                                  "long_zstd.mcap\n    window: [5, 125]\n");
  const auto before = Files();
  const Output o = Run("identify window.yaml --out out");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "window.yaml:4: logs[0].window: window [5, 125] s reaches past the end of the log " + kBags +
                             "long_zstd.mcap: its measurements span [0.0116251, 19.9932] s from the first command; give a "
                             "window inside that span");
  EXPECT_EQ(Files(), before);
}

TEST(WindowPastTheLog, EveryKindOfLogAndAWindowInsideTheSpanIsKept) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-window-csv");
  // A CSV log of 1 s (101 measurements every 10 ms).
  std::string csv = "t,u_ref,omega_ref,u,omega\n";
  for (int k = 0; k <= 100; ++k) csv += std::to_string(0.01 * k) + ",0.2,0.1,0.1,0.05\n";
  Write(dir / "log.csv", csv);
  const auto study = [&](const std::string& window) {
    Write(dir / "s.yaml", "name: s\nlogs:\n  - path: log.csv\n    window: " + window + "\n");
    return LoadIdentifyStudy((dir / "s.yaml").string());
  };
  const std::string e = ErrorOf([&] { ReadStudyLogs(study("[0.5, 3]")); });
  EXPECT_CONTAINS(e, (dir / "s.yaml").string() + ":4: logs[0].window: window [0.5, 3] s reaches past the end of the "
                                                 "log " + (dir / "log.csv").string() + ": its measurements span [0, 1] s");
  // Within one measurement interval of the end: the whole log, no error.
  EXPECT_EQ(ReadStudyLogs(study("[0, 1.005]")).at(0).size(), 101u);
  EXPECT_EQ(ReadStudyLogs(study("[0.5, 0.9]")).at(0).size(), 41u);
  // A window that starts after the end says where the log ends too.
  EXPECT_CONTAINS(ErrorOf([&] { ReadStudyLogs(study("[2, 3]")); }),
                  "inside the window [2, 3] s (the log's measurements span [0, 1] s from the first command)");
  // A bag read on its own (no study): the same span in its time base.
  BagLogOptions inside;
  inside.window = std::array<double, 2>{5.0, 15.0};
  const PlatformLog log = ReadBagLog(kBags + "long_zstd.mcap", inside, "logs[0]");
  EXPECT_NEAR(log.time.span[1], 19.993, 1e-3);
  fs::remove_all(dir);
}

// ---- the intervals of an unusable fit ----

IdentificationResult UnusableFit() {
  IdentificationResult r;
  r.B = {0.26, 0.25, -5e-4, 1.0, 0.0026, 1.07};
  for (int i = 0; i < 6; ++i) {
    r.std_error[i] = 1e-9;  // absurdly tight, as a fit of the wrong model gives
    r.ci95[i] = {r.B[i] - 2e-9, r.B[i] + 2e-9};
    r.identifiable[i] = true;
    r.covariance[i][i] = 1e-18;
  }
  r.covariance_ok = true;
  r.input_delay.estimated = true;
  r.input_delay.value = 0.05;
  r.input_delay.std_error = 1e-9;
  r.input_delay.ci95 = {0.05 - 2e-9, 0.05 + 2e-9};
  r.input_delay.covariance_ok = true;
  r.usable = false;
  r.unusable_reasons = {"validation fit u 12 % < min_fit_percent 60 %"};
  return r;
}

TEST(UnusableFit, NoWriterPresentsItsIntervals) {
  const IdentifyStudy study = ParseIdentifyStudy("name: t\nlogs:\n  - " + kBags + "short_plain.mcap\n", "study.yaml");
  const IdentificationResult r = UnusableFit();
  ASSERT_FALSE(r.IntervalsDetermined());

  const nlohmann::json j = nlohmann::json::parse(IdentifySummaryJson(study, r));
  for (const nlohmann::json& p : j.at("parameters")) {
    EXPECT_TRUE(p.at("ci95").is_null()) << p;
    EXPECT_TRUE(p.at("std").is_null()) << p;
  }
  for (const nlohmann::json& c : j.at("ci95")) EXPECT_TRUE(c.is_null());
  for (const nlohmann::json& s : j.at("std")) EXPECT_TRUE(s.is_null());
  EXPECT_EQ(j.at("covariance").at("interval"), "not determined: the fit is not usable");
  EXPECT_TRUE(j.at("covariance").at("matrix").is_null());
  EXPECT_TRUE(j.at("input_delay").at("ci95").is_null());
  EXPECT_TRUE(j.at("input_delay").at("std").is_null());

  const std::string yaml = IdentifiedYaml(study, r);
  EXPECT_CONTAINS(yaml, "usable: false");
  EXPECT_CONTAINS(yaml, "  std: [null, null, null, null, null, null]  # not determined: the fit is not usable\n");
  EXPECT_CONTAINS(yaml, "  covariance: null  # not determined: the fit is not usable\n");
  EXPECT_CONTAINS(yaml, "input_delay: {std: null, ci95: null");
  EXPECT_EQ(yaml.find("1e-09"), std::string::npos) << yaml;

  const std::string md = IdentifyReport(study, r, "");
  EXPECT_CONTAINS(md, "| — | — (not determined: fit not usable) |");
  EXPECT_CONTAINS(md, "Intervals: not determined: the fit is not usable");
  EXPECT_CONTAINS(md, "interval not determined: the fit is not usable");
  EXPECT_EQ(md.find("95 % interval ["), std::string::npos) << md;
  EXPECT_EQ(md.find("ceres::Covariance"), std::string::npos);

  // A usable fit keeps them.
  IdentificationResult usable = r;
  usable.usable = true;
  usable.unusable_reasons.clear();
  const nlohmann::json u = nlohmann::json::parse(IdentifySummaryJson(study, usable));
  EXPECT_FALSE(u.at("parameters").at(0).at("ci95").is_null());
  EXPECT_EQ(u.at("covariance").at("interval"), "estimate +- 1.96 std (normal, 95 %)");
  EXPECT_CONTAINS(IdentifyReport(study, usable, ""), "Intervals: estimate ± 1.96 std");
}

TEST_F(IdentifyMessages, TheCliPrintsNoIntervalForAnUnusableFit) {
  // The noisy 20-s fixture cannot meet min_fit_percent 99.99.
  Write(dir_ / "strict.yaml", "name: strict\nlogs:\n  - " + kBags +
                                  "long_zstd.mcap\nidentification: {min_fit_percent: 99.99}\n");
  const Output o = Run("identify strict.yaml --out out");
  ASSERT_EQ(o.code, 1) << o.err;
  EXPECT_CONTAINS(o.err, "error: the identified model is not usable");
  EXPECT_CONTAINS(o.out, "not determined: the fit is not usable");
  EXPECT_EQ(o.out.find("  ["), std::string::npos) << o.out;
  const std::string yaml = Slurp(dir_ / "out" / "identified.yaml");
  EXPECT_CONTAINS(yaml, "usable: false");
  EXPECT_CONTAINS(yaml, "covariance: null  # not determined: the fit is not usable");
}

}  // namespace
}  // namespace cleggtune
