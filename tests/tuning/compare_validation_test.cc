// `cleggtune compare` reads results directories as what they are: the
// objectives must be two distinct metric names (summary.json names the
// file and key, recipe.yaml the line), summary.json of the wrong types
// names the file and the key, front rows whose objectives or gains are not
// finite are skipped and said so, and a file linked out of the directory is
// refused. Copies of the committed results (no tuning run).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/compare_results.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

class CompareValidation : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing_util::FreshTestDirectory("cleggtune-compare-validation");
    const fs::path source = fs::path(CLEGGTUNE_SOURCE_DIR) / "results";
    fs::create_directories(root_ / "pareto");
    for (const char* f : {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv", "front_SMC_Clegg.csv"})
      fs::copy_file(source / "pareto_paper" / f, root_ / "pareto" / f);
    fs::create_directories(root_ / "family");
    for (const char* f : {"study.yaml", "recipe.yaml", "front_SMC.csv", "front_SMC_Clegg.csv"})
      fs::copy_file(source / "reset_family" / f, root_ / "family" / f);
  }
  void TearDown() override { fs::remove_all(root_); }

  Output Compare(const std::string& dir) {
    return RunCli("compare '" + (root_ / dir).string() + "' --no-figure --out '" + (root_ / "out").string() + "'",
                  root_);
  }
  void ExpectRefused(const std::string& dir, const std::vector<std::string>& parts) {
    const Output o = Compare(dir);
    EXPECT_EQ(o.code, 2) << o.err;
    for (const std::string& p : parts) EXPECT_CONTAINS(o.err, p);
    EXPECT_FALSE(fs::exists(root_ / "out")) << "nothing is written for a refused comparison";
  }
  nlohmann::json Summary() { return nlohmann::json::parse(ReadText(root_ / "pareto" / "summary.json")); }
  void SetSummary(const nlohmann::json& j) { WriteText(root_ / "pareto" / "summary.json", j.dump(2)); }

  fs::path root_;
};

TEST_F(CompareValidation, DuplicateOrUnknownObjectivesAreRefused) {
  const std::string summary = (root_ / "pareto" / "summary.json").string();
  nlohmann::json j = Summary();
  j["objectives"] = {"IAE", "IAE"};
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": objectives[1]: the two objectives must differ, both are 'IAE'"});
  j["objectives"] = {"IAE", "FOO"};
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": objectives[1]: unknown metric 'FOO' (one of IAE,"});
  j["objectives"] = {"IAE"};
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": objectives: expected a list of 2 metric names, got 1 item(s)"});
  // Without a summary.json the recipe's objectives are read with its line.
  const fs::path recipe = root_ / "family" / "recipe.yaml";
  std::string text = ReadText(recipe);
  text.replace(text.find("objectives: [IAE, TVu]"), 22, "objectives: [IAE, IAE]");
  WriteText(recipe, text);
  ExpectRefused("family", {recipe.string() + ":6: objectives[1]: the two objectives must differ"});
  // A recipe there names no other file.
  WriteText(recipe, "include: " + (root_ / "secret.yaml").string() + "\n" + text);
  ExpectRefused("family", {recipe.string() + ":1: include: a results directory's recipe.yaml is resolved"});
}

TEST_F(CompareValidation, SummaryJsonOfTheWrongTypesNamesTheFileAndTheKey) {
  const std::string summary = (root_ / "pareto" / "summary.json").string();
  nlohmann::json j = Summary();
  j["controllers"][1]["controller"] = 42;
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": controllers[1].controller: expected a string, got a number"});
  j = Summary();
  j["status"] = nlohmann::json::array();
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": status: expected a string, got a list"});
  j["status"] = "completed";
  j["controllers"][0]["type"] = "smc\x1b[31m";
  SetSummary(j);
  ExpectRefused("pareto", {summary + ": controllers[0].type: unknown controller type 'smc\\x1b[31m'"});
  WriteText(root_ / "pareto" / "summary.json", "{\"study\": ");
  ExpectRefused("pareto", {summary + ": not a JSON file:"});
}

TEST_F(CompareValidation, RowsThatAreNotFiniteAreSkippedAndSaidSo) {
  const fs::path front = root_ / "pareto" / "front_SMC.csv";
  std::string text = ReadText(front);
  // The first data row's IAE (column 6) becomes nan, the second's kD inf.
  std::size_t line2 = text.find('\n') + 1;
  std::size_t c = line2;
  for (int k = 0; k < 5; ++k) c = text.find(',', c) + 1;
  text.replace(c, text.find(',', c) - c, "nan");
  std::size_t line3 = text.find('\n', line2) + 1;
  c = text.find(',', text.find(',', line3) + 1) + 1;
  text.replace(c, text.find(',', c) - c, "inf");
  WriteText(front, text);
  const std::size_t rows = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1;
  const TunedResults r = LoadTunedResults((root_ / "pareto").string());
  ASSERT_EQ(r.fronts.at(0).name, "SMC");
  EXPECT_EQ(r.fronts[0].points.size(), rows - 2);
  for (const auto& p : r.fronts[0].points) EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_CONTAINS(r.notes[0], "2 row(s) of " + front.string() + " skipped: an objective or a gain is not a finite number");
  const Output o = Compare("pareto");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(ReadText(root_ / "out" / "report.md"), "2 row(s) of " + front.string() + " skipped");
}

TEST_F(CompareValidation, AFileLinkedOutOfTheDirectoryIsRefused) {
  WriteText(root_ / "secret.json", "{\"SECRET\": 1}");
  fs::remove(root_ / "pareto" / "summary.json");
  fs::create_symlink(root_ / "secret.json", root_ / "pareto" / "summary.json");
  ExpectRefused("pareto", {"summary.json", "is a symbolic link that leads out of"});
  const Output o = Compare("pareto");
  EXPECT_EQ(o.err.find("SECRET"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace cleggtune::tuning
