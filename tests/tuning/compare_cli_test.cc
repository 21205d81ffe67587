// `cleggtune tune` on a mix of controller types in one study, and
// `cleggtune compare` on its results: the front files carry every gain of
// every type, the comparison reads them back, and bad inputs exit with 2.
#include <unistd.h>

#include <cmath>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/tuning/compare_results.h"
#include "cleggtune/tuning/tuning_study.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

// A 5-s scenario (disturbance inside it) and a tiny budget: seconds of work.
const char* kStudy = R"(name: family_mix
scenario: %SOURCE%/studies/paper.yaml
simulation: {duration: 5}
disturbances:
  - {start: 2.0, end: 2.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
tuning:
  gains: null
  gains_by_controller:
    FORE: [lambda1, kD, pole]
  front: {points: 3}
  budget: {evaluations: 40, seconds: 60, starts: 1}
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: FORE, type: smc_reset, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5, pole: 2, gamma: 0}
  - {name: STA, type: sta, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5}
)";

class FamilyTune : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-compare-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    std::string text = kStudy;
    text.replace(text.find("%SOURCE%"), 8, CLEGGTUNE_SOURCE_DIR);
    std::ofstream(*dir_ / "study.yaml") << text;
    tune_ = new Output(RunCli("tune '" + (*dir_ / "study.yaml").string() + "' --threads 2 --no-figure --out '" +
                                  (*dir_ / "tuned").string() + "'",
                              *dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete tune_;
  }
  static fs::path Tuned() { return *dir_ / "tuned"; }
  static fs::path* dir_;
  static Output* tune_;
};
fs::path* FamilyTune::dir_ = nullptr;
Output* FamilyTune::tune_ = nullptr;

std::vector<std::string> Header(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

// A gain a type lacks is an empty cell of evaluations.csv: --resume must
// replay those rows like any other (it once rejected every row of a mixed
// study as "not finite" and simulated everything again).
TEST_F(FamilyTune, ResumeReplaysEveryEvaluationOfAMixedStudy) {
  ASSERT_EQ(tune_->code, 0) << tune_->err;
  const fs::path copy = *dir_ / "resumed";
  fs::remove_all(copy);
  fs::copy(Tuned(), copy, fs::copy_options::recursive);
  const Output o = RunCli("tune '" + (*dir_ / "study.yaml").string() + "' --threads 2 --no-figure --resume --out '" +
                              copy.string() + "'",
                          *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const json j = json::parse(ReadText(copy / "summary.json"));
  EXPECT_EQ(j["resume_rejected"], 0);
  for (const json& c : j["controllers"]) {
    EXPECT_EQ(c["simulated"], 0) << c["controller"];
    EXPECT_GT(c["replayed"].get<long>(), 0) << c["controller"];
  }
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_FORE.csv", "front_STA.csv"})
    EXPECT_EQ(ReadText(copy / f), ReadText(Tuned() / f)) << f;
}

TEST_F(FamilyTune, OneStudyTunesEveryTypeAndTheFrontsCarryTheirGains) {
  ASSERT_EQ(tune_->code, 0) << tune_->err;
  const std::vector<std::string> gains = {"lambda1", "kD", "delta", "K_Cl", "pole", "gamma", "k1", "k2"};
  for (const char* f : {"front_SMC.csv", "front_FORE.csv", "front_STA.csv"}) {
    const std::vector<std::string> h = Header(Tuned() / f);
    ASSERT_GE(h.size(), 10u) << f;
    EXPECT_EQ(std::vector<std::string>(h.begin() + 1, h.begin() + 9), gains) << f;
    EXPECT_EQ(h[9], "IAE") << f;
  }
  const TunedResults loaded = LoadTunedResults(Tuned().string());
  ASSERT_EQ(loaded.fronts.size(), 3u);
  const json summary = json::parse(ReadText(Tuned() / "summary.json"));
  for (std::size_t i = 0; i < 3; ++i) {
    const ComparedFront& f = loaded.fronts[i];
    const json& c = summary["controllers"][i];
    EXPECT_EQ(f.name, c["controller"].get<std::string>());
    EXPECT_EQ(f.type, c["type"].get<std::string>());
    ASSERT_EQ(f.points.size(), c["front"].size()) << f.name;
    ASSERT_FALSE(f.points.empty()) << f.name;
    for (std::size_t k = 0; k < f.points.size(); ++k) {
      EXPECT_EQ(f.points[k][0], c["front"][k]["IAE"].get<double>());
      EXPECT_EQ(f.points[k][1], c["front"][k]["TVu"].get<double>());
    }
    // Each point's gains: the searched ones inside the type's box, the
    // others the configured value, and NaN (an empty cell) for gains the
    // type does not have (K_Cl where there is no reset).
    for (const std::vector<double>& g : f.gains) {
      ASSERT_EQ(g.size(), 8u);
      if (f.type == "sta") {
        EXPECT_TRUE(std::isnan(g[1]));  // kD: not a gain of sta
        EXPECT_GE(g[6], 0.01);
        EXPECT_LE(g[6], 30.0);
        EXPECT_TRUE(g[7] == 0.0 || (g[7] >= 0.01 && g[7] <= 30.0)) << g[7];
      } else if (f.name == "FORE") {
        EXPECT_EQ(g[2], 0.2);   // delta: not searched by FORE
        EXPECT_EQ(g[3], 0.5);   // K_Cl: not searched
        EXPECT_EQ(g[5], 0.0);   // gamma: not searched
        EXPECT_TRUE(g[4] == 0.0 || (g[4] >= 0.05 && g[4] <= 50.0)) << g[4];
        EXPECT_TRUE(std::isnan(g[6]));  // k1: not a gain of smc_reset
      } else {
        EXPECT_TRUE(std::isnan(g[3]));  // K_Cl: smc has no reset
        EXPECT_TRUE(std::isnan(g[4]));  // pole: not a gain of smc
      }
    }
  }
  // The searched gains as summary.json states them: FORE's pole with its zero band.
  const json& fore = summary["controllers"][1]["searched_gains"];
  ASSERT_EQ(fore.size(), 3u);
  EXPECT_EQ(fore[2]["name"], "pole");
  EXPECT_EQ(fore[2]["zero"], true);
  EXPECT_EQ(fore[0]["zero"], false);
  EXPECT_EQ(summary["controllers"][2]["configured"]["k1"], 1.0);
  EXPECT_TRUE(summary["controllers"][2]["configured"]["kD"].is_null());  // not a gain of sta
  // The report's knee snippet names each type's own keys only.
  const std::string md = ReadText(Tuned() / "report.md");
  EXPECT_CONTAINS(md, "type: sta, lambda1: ");
  const std::size_t knee = md.find("{name: \"STA knee\", type: sta,");
  ASSERT_NE(knee, std::string::npos) << md;
  const std::string line = md.substr(knee, md.find('\n', knee) - knee);
  EXPECT_EQ(line.find("kD"), std::string::npos) << line;
  EXPECT_CONTAINS(line, ", k1: ");
  EXPECT_CONTAINS(line, ", k2: ");
}

TEST_F(FamilyTune, CompareWritesTheVerdictsOfTheDefaultPairs) {
  ASSERT_EQ(tune_->code, 0) << tune_->err;
  const fs::path out = *dir_ / "cmp";
  const Output o = RunCli("compare '" + Tuned().string() + "' --no-figure --out '" + out.string() + "'", *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "family_mix (dynamic platform)");
  EXPECT_CONTAINS(o.out, "FORE vs SMC:");
  EXPECT_CONTAINS(o.out, "STA vs SMC:");
  const json j = json::parse(ReadText(out / "comparison.json"));
  ASSERT_EQ(j["groups"].size(), 1u);
  const json& g = j["groups"][0];
  ASSERT_EQ(g["fronts"].size(), 3u);
  ASSERT_EQ(g["pairs"].size(), 2u);
  EXPECT_EQ(g["pairs"][0]["a"], "FORE");
  EXPECT_EQ(g["pairs"][0]["b"], "SMC");
  // The common hypervolumes are those `tune` computed on its common normalisation.
  const json summary = json::parse(ReadText(Tuned() / "summary.json"));
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string name = g["fronts"][i]["controller"];
    EXPECT_NEAR(g["fronts"][i]["common_hypervolume"].get<double>(),
                summary["common"]["hypervolume"][name].get<double>(), 1e-12)
        << name;
  }
  const std::string md = ReadText(out / "report.md");
  EXPECT_CONTAINS(md, "## family_mix (dynamic platform)");
  EXPECT_CONTAINS(md, "### Verdicts");
  EXPECT_CONTAINS(md, "Figure: not drawn (disabled)");
  // An explicit pair.
  const Output p = RunCli("compare '" + Tuned().string() + "' --no-figure --pair STA:FORE --out '" + out.string() + "'",
                          *dir_);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_CONTAINS(p.out, "STA vs FORE:");
  EXPECT_EQ(p.out.find("FORE vs SMC"), std::string::npos);
}

TEST_F(FamilyTune, CompareNeedsNoSummaryJson) {
  // Results committed without their summary.json (it repeats the fronts):
  // the objectives come from recipe.yaml, the controllers from study.yaml.
  ASSERT_EQ(tune_->code, 0) << tune_->err;
  const fs::path lean = *dir_ / "lean";
  fs::create_directories(lean);
  for (const char* f : {"study.yaml", "recipe.yaml", "front_SMC.csv", "front_FORE.csv", "front_STA.csv"})
    fs::copy_file(Tuned() / f, lean / f, fs::copy_options::overwrite_existing);
  const TunedResults full = LoadTunedResults(Tuned().string());
  const TunedResults part = LoadTunedResults(lean.string());
  EXPECT_EQ(part.study, "family_mix");
  EXPECT_EQ(part.status, "");
  EXPECT_EQ(part.objectives, full.objectives);
  EXPECT_EQ(part.scenario_key, full.scenario_key);
  ASSERT_EQ(part.fronts.size(), full.fronts.size());
  for (std::size_t i = 0; i < full.fronts.size(); ++i) {
    EXPECT_EQ(part.fronts[i].name, full.fronts[i].name);
    EXPECT_EQ(part.fronts[i].type, full.fronts[i].type);
    EXPECT_EQ(part.fronts[i].points, full.fronts[i].points);
    // NaN (a gain the type does not have) compares equal to NaN here.
    ASSERT_EQ(part.fronts[i].gains.size(), full.fronts[i].gains.size());
    for (std::size_t k = 0; k < full.fronts[i].gains.size(); ++k) {
      const auto& a = part.fronts[i].gains[k];
      const auto& b = full.fronts[i].gains[k];
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t g = 0; g < a.size(); ++g)
        EXPECT_TRUE(a[g] == b[g] || (std::isnan(a[g]) && std::isnan(b[g]))) << i << " " << k << " " << g;
    }
  }
  // Without a front file a controller is not among the tuned ones.
  fs::remove(lean / "front_STA.csv");
  EXPECT_EQ(LoadTunedResults(lean.string()).fronts.size(), 2u);
}

TEST_F(FamilyTune, CompareRefusesBadInputsWithExitCodeTwo) {
  ASSERT_EQ(tune_->code, 0) << tune_->err;
  const fs::path out = *dir_ / "bad";
  Output o = RunCli("compare '" + (*dir_).string() + "' --out '" + out.string() + "'", *dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "summary.json: does not exist (nor does recipe.yaml beside it)");
  o = RunCli("compare '" + Tuned().string() + "' '" + Tuned().string() + "' --out '" + out.string() + "'", *dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "controller 'SMC' is also in");
  o = RunCli("compare '" + Tuned().string() + "' --pair STA:nobody --out '" + out.string() + "'", *dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "'STA:nobody' names a controller that no compared scenario has");
  o = RunCli("compare '" + Tuned().string() + "' --pair STA --out '" + out.string() + "'", *dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "expected VARIANT:BASE");
  // A front file cut short.
  const fs::path broken = *dir_ / "broken";
  fs::create_directories(broken);
  for (const auto& e : fs::directory_iterator(Tuned()))
    if (e.is_regular_file() && e.path().filename().string()[0] != '.') fs::copy_file(e.path(), broken / e.path().filename());
  std::string csv = ReadText(broken / "front_STA.csv");
  csv.resize(csv.find('\n', csv.find('\n') + 1) + 8);
  std::ofstream(broken / "front_STA.csv", std::ios::trunc) << csv << "\n";
  o = RunCli("compare '" + broken.string() + "' --out '" + out.string() + "'", *dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "front_STA.csv:3: ");
  EXPECT_FALSE(fs::exists(out / "report.md")) << "nothing is written for bad input";
}

}  // namespace
}  // namespace cleggtune::tuning
