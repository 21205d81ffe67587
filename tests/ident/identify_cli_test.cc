// End to end through the binary: `cleggtune excite` then `cleggtune
// identify --json`, and every bad input giving exit code 2, its message, and
// no results directory.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Output {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

class IdentifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-ident-cli");
  }
  void TearDown() override { fs::remove_all(dir_); }

  Output Run(const std::string& args) {
    const std::string cmd = std::string("'") + CLEGGTUNE_CLI + "' " + args + " > '" + (dir_ / "stdout").string() +
                            "' 2> '" + (dir_ / "stderr").string() + "'";
    const int status = std::system(cmd.c_str());
    Output o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = Slurp(dir_ / "stdout");
    o.err = Slurp(dir_ / "stderr");
    return o;
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // An identify study on `log` (relative to the temp dir), with extra
  // identification keys.
  std::string Study(const std::string& log, const std::string& identification = "{}") {
    Write(dir_ / "identify.yaml", "name: cli\nlogs:\n  - path: " + log +
                                      "\nidentification: " + identification + "\n");
    return Path("identify.yaml");
  }

  fs::path dir_;
};

TEST_F(IdentifyCli, ExciteThenIdentifyEndToEnd) {
  Write(dir_ / "excite.yaml", R"(
name: cli_excite
output: log.csv
columns: {t: time, u_ref: cmd_v, omega_ref: cmd_w, u: v, omega: w}
precision: 12
excitation: {duration: 30, sample_time: 0.01, jitter: 0.002,
             u_ref: {amplitude: 1.0, f_max: 1.0}, omega_ref: {amplitude: 1.5}}
noise: {relative: true, u_std: 0.01, omega_std: 0.01}
)");
  const Output e = Run("excite '" + Path("excite.yaml") + "' --json");
  ASSERT_EQ(e.code, 0) << e.err;
  const json ej = json::parse(e.out);
  EXPECT_EQ(ej["samples"], 3000);
  EXPECT_EQ(ej["study"], "cli_excite");
  ASSERT_TRUE(fs::exists(dir_ / "log.csv"));
  EXPECT_CONTAINS(e.err, "wrote");

  Study("log.csv\n    columns: {t: time, u_ref: cmd_v, omega_ref: cmd_w, u: v, omega: w}",
        "{loss: huber, validation_fraction: 0.3}");
  const Output r = Run("identify '" + Path("identify.yaml") + "' --json --out '" + Path("res") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);  // stdout is exactly one JSON object
  const double truth[6] = {0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  for (const char* key : {"study", "B", "std", "ci95", "identifiable", "fit_percent", "equation_error_B",
                          "termination", "wall_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["study"], "cli");
  ASSERT_EQ(j["B"].size(), 6u);
  for (int i : {0, 1, 3, 5}) {
    EXPECT_NEAR(j["B"][i].get<double>(), truth[i], 0.01 * truth[i]) << "B" << i + 1;
  }
  int inside = 0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(j["identifiable"][i].get<bool>());
    const double lo = j["ci95"][i][0], hi = j["ci95"][i][1];
    EXPECT_LT(lo, hi);
    inside += (lo <= truth[i] && truth[i] <= hi) ? 1 : 0;
  }
  EXPECT_GE(inside, 5);
  EXPECT_GT(j["fit_percent"]["u"].get<double>(), 95.0);
  EXPECT_GT(j["fit_percent"]["omega"].get<double>(), 95.0);
  EXPECT_EQ(j["termination"], "CONVERGENCE");
  EXPECT_GT(j["wall_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["equation_error_B"].size(), 6u);
  for (const char* f : {"identified.yaml", "summary.json", "report.md", "config.yaml", "fit.svg", "fit.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "res" / f)) << f;
  }
  EXPECT_EQ(json::parse(Slurp(dir_ / "res" / "summary.json"))["B"], j["B"]);
  EXPECT_CONTAINS(r.err, "output error (pass 1)");  // progress on stderr
}

TEST_F(IdentifyCli, BadLogsExitWithCodeTwoAndWriteNothing) {
  const std::string header = "t,u_ref,omega_ref,u,omega\n";
  struct Case {
    std::string csv, identification, expect;
  } cases[] = {
      {"time,u_ref,w_ref,u,omega\n0,0,0,0,0\n", "{}",
       "log.csv:1: logs[0].columns: column(s) not found: t = 't' (did you mean 'time'?), omega_ref = 'omega_ref'"},
      {header + "0,0,0,0,0\n0.01,0,0,x1,0\n", "{}", "log.csv:3: logs[0].columns.u: column 'u': 'x1' is not a number"},
      {header + "0,0,0,0,0\n0.01,0,nan,0,0\n", "{}", "log.csv:3: logs[0].columns.omega_ref: column 'omega_ref': 'nan'"},
      {header + "0,0,0,0,0\n0.02,0,0,0,0\n0.01,0,0,0,0\n", "{}",
       "log.csv:4: logs[0].columns.t: time must be strictly increasing"},
      {header + "0,0,0,0,0\n0.01,1,1,0,0\n0.02,1,1,0.1,0.1\n0.03,1,1,0.1,0.1\n", "{validation_fraction: 0}",
       "logs: fewer samples than parameters: the estimation data have 4 samples"},
  };
  for (const Case& c : cases) {
    Write(dir_ / "log.csv", c.csv);
    const Output o = Run("identify '" + Study("log.csv", c.identification) + "' --json --out '" + Path("res") + "'");
    EXPECT_EQ(o.code, 2) << c.expect;
    EXPECT_CONTAINS(o.err, c.expect);
    EXPECT_TRUE(o.out.empty()) << o.out;
    EXPECT_FALSE(fs::exists(dir_ / "res")) << c.expect;
  }
  // The missing-column message lists what the file has.
  Write(dir_ / "log.csv", "time,u_ref,w_ref,u,omega\n0,0,0,0,0\n");
  EXPECT_CONTAINS(Run("identify '" + Study("log.csv") + "'").err,
                  "the file has columns: time, u_ref, w_ref, u, omega");
  // A missing file.
  EXPECT_CONTAINS(Run("identify '" + Study("nope.csv") + "'").err, "nope.csv: logs[0].path: cannot open");
}

TEST_F(IdentifyCli, CeresFailureAndBadStudyKeysExitWithCodeTwo) {
  Write(dir_ / "excite.yaml", "name: e\noutput: log.csv\nexcitation: {duration: 5}\n");
  ASSERT_EQ(Run("excite '" + Path("excite.yaml") + "'").code, 0);
  const Output f = Run("identify '" + Study("log.csv", "{initial: [0.26, 0.25, 1.0e200, 1, 0, 1]}") + "' --out '" +
                       Path("res") + "'");
  EXPECT_EQ(f.code, 2);
  EXPECT_CONTAINS(f.err, "identify.yaml: identification: Ceres failed in output error");
  EXPECT_CONTAINS(f.err, "Residual and Jacobian evaluation failed");
  EXPECT_FALSE(fs::exists(dir_ / "res"));

  const Output k = Run("identify '" + Study("log.csv", "{los: huber}") + "'");
  EXPECT_EQ(k.code, 2);
  EXPECT_CONTAINS(k.err, "identify.yaml:4: identification.los: unknown key (did you mean 'loss'?)");

  Write(dir_ / "bad_excite.yaml", "name: e\nexcitation: {sample_time: 0.01, jitter: 0.01}\n");
  const Output b = Run("excite '" + Path("bad_excite.yaml") + "'");
  EXPECT_EQ(b.code, 2);
  EXPECT_CONTAINS(b.err, "excitation.jitter: must be < sample_time / 2");
}

}  // namespace
