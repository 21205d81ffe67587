// Through the binary: identify from a bag, the acceptance rule (exit 1,
// `usable: false`, and downstream studies refusing that plant with exit 2),
// and hostile log inputs (devices, FIFOs, BOMs, duplicated columns, names
// that a CSV cannot carry).
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using nlohmann::json;

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";

class LogInputCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-loginput");
  }
  void TearDown() override { fs::remove_all(dir_); }
  Output Run(const std::string& args) { return cleggtune::testing_util::RunCli(args, dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name, std::ios::binary) << text; }
  fs::path dir_;
};

TEST_F(LogInputCli, IdentifiesFromABagAndReportsTimeUnitResidualsAndAcceptance) {
  Write("s.yaml", "name: bag\nlogs:\n  - path: " + kData +
                      "long_zstd.mcap\n    topics: {command: /cmd_vel, odometry: /odom}\n"
                      "identification: {reference_B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]}\nplots: false\n");
  const Output o = Run("identify '" + Path("s.yaml") + "' --json --out '" + Path("res") + "'");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "time unit ns");
  EXPECT_CONTAINS(o.err, "/odom (nav_msgs/msg/Odometry) twist.twist.linear.x, twist.twist.angular.z stamped by header.stamp");
  const json j = json::parse(o.out);
  EXPECT_EQ(j["usable"], true);
  EXPECT_NEAR(j["B"][0].get<double>(), 0.2604, 0.01 * 0.2604);
  EXPECT_EQ(j["residual_analysis"]["white"], true);
  EXPECT_EQ(j["residual_analysis"]["autocorrelation"][0]["lags"].size(), 26u);
  EXPECT_EQ(j["logs"][0]["time"]["unit"], "ns");
  EXPECT_EQ(j["logs"][0]["time"]["epoch"], true);
  EXPECT_EQ(j["logs"][0]["commands"], 400);
  const std::string report = cleggtune::testing_util::ReadText(dir_ / "res" / "report.md");
  EXPECT_CONTAINS(report, "## Residual analysis");
  EXPECT_CONTAINS(report, "**Verdict: residuals white");
  EXPECT_CONTAINS(report, "**Usable**");
  EXPECT_CONTAINS(report, "since the epoch");
  EXPECT_CONTAINS(cleggtune::testing_util::ReadText(dir_ / "res" / "identified.yaml"), "\nusable: true\n");
  // config.yaml is a study that reads the same bag again.
  const Output again = Run("identify '" + Path("res/config.yaml") + "' --json --out '" + Path("res2") + "'");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(json::parse(again.out)["B"], j["B"]);
}

TEST_F(LogInputCli, AFitBelowMinFitPercentExitsOneAndDownstreamStudiesRefuseThePlant) {
  Write("s.yaml", "name: strict\nlogs:\n  - path: " + kData +
                      "long_zstd.mcap\nidentification: {min_fit_percent: 99.5}\nplots: false\n");
  const Output o = Run("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'");
  EXPECT_EQ(o.code, 1) << o.err;
  EXPECT_CONTAINS(o.err, "the identified model is not usable");
  EXPECT_CONTAINS(o.err, "the validation fit of u is 98.");
  EXPECT_CONTAINS(o.err, "below min_fit_percent = 99.5 %");
  const std::string identified = cleggtune::testing_util::ReadText(dir_ / "res" / "identified.yaml");
  EXPECT_CONTAINS(identified, "\nusable: false\n");
  EXPECT_EQ(json::parse(cleggtune::testing_util::ReadText(dir_ / "res" / "summary.json"))["usable"], false);

  // simulate with `plant: identified.yaml`: exit 2 naming the file.
  Write("sim.yaml", "name: sim\nplant: res/identified.yaml\nsimulation: {duration: 1}\n"
                    "controllers:\n  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}\n");
  const Output s = Run("simulate '" + Path("sim.yaml") + "' --out '" + Path("simres") + "'");
  EXPECT_EQ(s.code, 2) << s.err;
  EXPECT_CONTAINS(s.err, "sim.yaml:2: plant: '" + Path("res/identified.yaml") + "' is marked `usable: false`");
  EXPECT_FALSE(fs::exists(dir_ / "simres"));
  // tune (through the scenario it extends) and reproduce load studies the same way.
  Write("tune.yaml", "name: t\nscenario: sim.yaml\ntuning: recipe.yaml\ntune: [SMC]\n");
  const Output t = Run("tune '" + Path("tune.yaml") + "' --out '" + Path("tuneres") + "'");
  EXPECT_EQ(t.code, 2) << t.err;
  EXPECT_CONTAINS(t.err, "is marked `usable: false`");
  const Output r = Run("reproduce '" + Path("sim.yaml") + "' --out '" + Path("repres") + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_CONTAINS(r.err, "is marked `usable: false`");
  // The same plant, usable: accepted.
  Write("s.yaml", "name: ok\nlogs:\n  - path: " + kData + "long_zstd.mcap\nplots: false\n");
  ASSERT_EQ(Run("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'").code, 0);
  const Output ok = Run("simulate '" + Path("sim.yaml") + "' --out '" + Path("simres") + "'");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST_F(LogInputCli, BagKeysAndCsvKeysAreCheckedAgainstWhatTheFileIs) {
  Write("a.yaml", "name: a\nlogs:\n  - path: " + kData + "short_sqlite/short_sqlite_0.db3\n    columns: {t: time}\n");
  const Output a = Run("identify '" + Path("a.yaml") + "'");
  EXPECT_EQ(a.code, 2);
  EXPECT_CONTAINS(a.err, "a.yaml:4: logs[0].columns: 'columns' is for CSV logs;");
  Write("log.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n");
  Write("b.yaml", "name: b\nlogs:\n  - path: log.csv\n    topics: {command: /x}\n");
  const Output b = Run("identify '" + Path("b.yaml") + "'");
  EXPECT_EQ(b.code, 2);
  EXPECT_CONTAINS(b.err, "b.yaml:4: logs[0].topics: 'topics' is for ROS 2 bags;");
  Write("c.yaml", "name: c\nlogs:\n  - path: " + kData + "long_zstd.mcap\n    topics: {command: /cmd, odometry: /odom}\n");
  const Output c = Run("identify '" + Path("c.yaml") + "' --out '" + Path("res") + "'");
  EXPECT_EQ(c.code, 2);
  EXPECT_CONTAINS(c.err, "logs[0].topics.command: the bag has no topic '/cmd'; its topics:");
  EXPECT_CONTAINS(c.err, "Topic: /cmd_vel | Type: geometry_msgs/msg/Twist | Count: 400 | Rate: 20");
  EXPECT_FALSE(fs::exists(dir_ / "res"));
}

TEST_F(LogInputCli, LogPathsThatAreNotRegularFilesAreRefused) {
  ASSERT_EQ(::mkfifo(Path("fifo.csv").c_str(), 0600), 0);
  for (const std::string& path : {std::string("/dev/zero"), Path("fifo.csv")}) {
    Write("s.yaml", "name: s\nlogs: ['" + path + "']\n");
    const Output o = Run("identify '" + Path("s.yaml") + "'");
    EXPECT_EQ(o.code, 2) << path;
    EXPECT_CONTAINS(o.err, path + ": logs[0].path: cannot open log '" + path + "': it is a");
  }
}

TEST_F(LogInputCli, BomIsStrippedDuplicatedColumnsAndHalfMessagesAreRefused) {
  std::string rows;
  for (int k = 0; k < 400; ++k) {
    rows += std::to_string(0.01 * k) + "," + (k % 50 < 25 ? "0.5" : "0.1") + ",0.2," + std::to_string(0.3) + ",0.1\n";
  }
  Write("bom.csv", "\xEF\xBB\xBFt,u_ref,omega_ref,u,omega\n" + rows);
  Write("s.yaml", "name: s\nlogs: [bom.csv]\nidentification: {min_fit_percent: -1000}\nplots: false\n");
  const Output bom = Run("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'");
  EXPECT_CONTAINS(bom.err, "400 commands, 400 measurements");  // the header's 't' was found
  EXPECT_EQ(bom.err.find("column(s) not found"), std::string::npos) << bom.err;

  Write("dup.csv", "t,u_ref,omega_ref,u,omega,u\n0,0,0,0,0,1\n");
  Write("d.yaml", "name: d\nlogs: [dup.csv]\n");
  const Output dup = Run("identify '" + Path("d.yaml") + "'");
  EXPECT_EQ(dup.code, 2);
  EXPECT_CONTAINS(dup.err, "dup.csv:1: logs[0].columns.u: column 'u' appears 2 times (columns 4 and 6)");

  Write("half.csv", "t,u_ref,omega_ref,u,omega\n0,0.1,,0,0\n");
  Write("h.yaml", "name: h\nlogs: [half.csv]\n");
  const Output half = Run("identify '" + Path("h.yaml") + "'");
  EXPECT_EQ(half.code, 2);
  EXPECT_CONTAINS(half.err, "half.csv:2: logs[0].columns.omega_ref: column 'omega_ref': '' is not a number (the row has "
                            "'u_ref' but not 'omega_ref'");
}

TEST_F(LogInputCli, ExciteRefusesColumnNamesACsvCannotCarryAndQuotedHeadersReadBack) {
  for (const std::string& bad : {std::string("a,b"), std::string("#t"), std::string("say \\\"hi\\\""),
                                 std::string("two\\nlines")}) {
    Write("e.yaml", "name: e\noutput: log.csv\ncolumns: {u: \"" + bad + "\"}\nexcitation: {duration: 1}\n");
    const Output o = Run("excite '" + Path("e.yaml") + "'");
    EXPECT_EQ(o.code, 2) << bad;
    EXPECT_CONTAINS(o.err, "e.yaml:3: columns.u: column name");
    EXPECT_FALSE(fs::exists(dir_ / "log.csv"));
  }
  // A header written by another tool with RFC 4180 quotes: "a,b" and "x""y".
  std::string rows;
  for (int k = 0; k < 5; ++k) rows += std::to_string(0.01 * k) + ",0,0," + std::to_string(0.1 * k) + ",0\n";
  Write("q.csv", "t,u_ref,omega_ref,\"odom,u\",\"w\"\"z\"\n" + rows);
  Write("q.yaml", "name: q\nlogs:\n  - path: q.csv\n    columns: {u: \"odom,u\", omega: 'w\"z'}\n"
                  "identification: {validation_fraction: 0, min_fit_percent: -1000}\nplots: false\n");
  const Output q = Run("identify '" + Path("q.yaml") + "' --out '" + Path("res") + "'");
  EXPECT_EQ(q.err.find("column(s) not found"), std::string::npos) << q.err;
  EXPECT_CONTAINS(q.err, "5 measurements");
}

}  // namespace
