// `cleggtune simulate` says when a run does not settle (stderr, and
// "settles"/"warning" in the JSON), from the same evidence as the
// reproduction's report, with or without logs; `--plot` draws the time
// responses into DIR/figures/.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;

class SettleAndPlot : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-settle");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

// The default scenario (dynamic platform, 40 s): the paper's gains keep
// oscillating by about a metre, the check gains settle (SPEC §4's values).
const char* kPaperGains = R"(name: paper_gains
simulation: {integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}}
controllers:
  - {name: Paper, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
  - {name: Check, type: smc, lambda1: 10, kD: 1, delta: 0.2}
)";

// max of norm_e over t >= t_end - window, from a written log.
double TailMaxFromCsv(const fs::path& csv, double window) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  const std::size_t norm_e = header.size() - 1;
  EXPECT_EQ(header[norm_e], "norm_e");
  std::vector<double> t, e;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    t.push_back(std::stod(cells[0]));
    e.push_back(std::stod(cells[norm_e]));
  }
  double best = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= t.back() - window - 1e-9) best = std::max(best, e[k]);
  return best;
}

TEST_F(SettleAndPlot, ARunThatDoesNotSettleIsWarnedAboutAndOneThatDoesIsNot) {
  const fs::path study = Write("paper_gains.yaml", kPaperGains);
  const Output o = RunCli("simulate " + study.string() + " --json", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  const auto& paper = j["runs"][0];
  const auto& check = j["runs"][1];
  EXPECT_EQ(paper["status"], "ok");  // it ends ok: without the warning a bare `ok`
  EXPECT_EQ(paper["settles"], false);
  EXPECT_GT(paper["tail_max_error"].get<double>(), 0.5);  // ~1.08 m of oscillation
  ASSERT_TRUE(paper.contains("warning"));
  EXPECT_NE(paper["warning"].get<std::string>().find("Paper does not settle: max ||e|| over the last 10 s is"),
            std::string::npos)
      << paper["warning"];
  EXPECT_NE(o.err.find("warning: Paper does not settle"), std::string::npos) << o.err;
  EXPECT_EQ(check["settles"], true);
  EXPECT_LT(check["tail_max_error"].get<double>(), 0.05);
  EXPECT_FALSE(check.contains("warning"));
  EXPECT_EQ(o.err.find("Check does not settle"), std::string::npos) << o.err;
  EXPECT_EQ(j["settle"]["tail_window"], 10.0);
  EXPECT_EQ(j["settle"]["tracking_bound"], 0.05);

  // The text table says so too.
  const Output text = RunCli("simulate " + study.string(), dir_);
  EXPECT_NE(text.out.find("ok, does not settle"), std::string::npos) << text.out;

  // With logs (--out) the evidence comes from the log, without from the
  // tail each run keeps: the same numbers, and the log's own norm_e column.
  const fs::path out = dir_ / "out";
  const Output logged = RunCli("simulate " + study.string() + " --json --out " + out.string(), dir_);
  ASSERT_EQ(logged.code, 0) << logged.err;
  const auto jl = nlohmann::json::parse(logged.out);
  for (int i = 0; i < 2; ++i) {
    const double tail = j["runs"][i]["tail_max_error"].get<double>();
    EXPECT_EQ(jl["runs"][i]["tail_max_error"].get<double>(), tail) << i;
    EXPECT_EQ(jl["runs"][i]["settles"], j["runs"][i]["settles"]) << i;
    const std::string csv = i == 0 ? "Paper.csv" : "Check.csv";
    EXPECT_NEAR(TailMaxFromCsv(out / csv, 10.0), tail, 1e-9 * std::max(1.0, tail)) << csv;
  }
  // metrics.json holds the same verdicts.
  const auto metrics = nlohmann::json::parse(ReadText(out / "metrics.json"));
  EXPECT_EQ(metrics["runs"][0]["settles"], false);
  EXPECT_EQ(metrics["runs"][1]["settles"], true);
}

TEST_F(SettleAndPlot, PlotDrawsTheTimeResponsesIntoTheSet) {
  const fs::path study = Write("short.yaml", R"(name: short
simulation: {duration: 5, integrator: {method: erk}}
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}
)");
  const fs::path out = dir_ / "out";
  const Output o = RunCli("simulate " + study.string() + " --out " + out.string() + " --plot", dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  for (const char* name : {"errors", "control_norms", "resets"}) {
    const fs::path svg = out / "figures" / (std::string(name) + ".svg");
    const fs::path png = out / "figures" / (std::string(name) + ".png");
    ASSERT_TRUE(fs::exists(svg)) << svg;
    ASSERT_TRUE(fs::exists(png)) << png;
    const std::string s = ReadText(svg);
    EXPECT_NE(s.find("<svg"), std::string::npos) << name;
    EXPECT_NE(s.find("t (s)"), std::string::npos) << name;  // the time axis, with its unit
    EXPECT_NE(s.find("SMC+Clegg"), std::string::npos) << name;  // one curve per controller, in the key
    EXPECT_GT(fs::file_size(svg), 20000u) << name;  // curves of 500 samples, not an empty frame
    const std::string p = ReadText(png);
    EXPECT_EQ(p.substr(1, 3), "PNG") << name;
    EXPECT_GT(fs::file_size(png), 10000u) << name;
  }
  // Units on the value axes (gnuplot writes e_x's subscript as its own text).
  EXPECT_NE(ReadText(out / "figures/errors.svg").find("(m)"), std::string::npos);
  EXPECT_NE(ReadText(out / "figures/control_norms.svg").find("|u| (m/s)"), std::string::npos);
  EXPECT_NE(ReadText(out / "figures/control_norms.svg").find("(rad/s)"), std::string::npos);
  EXPECT_NE(ReadText(out / "figures/resets.svg").find("resets (cumulative count)"), std::string::npos);
  // They are part of the set: listed in the manifest with the logs.
  const std::string manifest = ReadText(out / ".cleggtune-manifest");
  EXPECT_NE(manifest.find("figures/errors.svg"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("SMC.csv"), std::string::npos) << manifest;

  // --plot needs --out.
  const Output no_out = RunCli("simulate " + study.string() + " --plot", dir_);
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--plot requires --out"), std::string::npos) << no_out.err;
}

}  // namespace
