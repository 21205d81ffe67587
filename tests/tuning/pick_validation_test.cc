// `cleggtune pick` writes only what the controller type accepts: a front
// row edited to gains outside the type's ranges is refused with the file,
// line and key; rows with values that are not finite numbers are skipped
// (and counted); files of the results directory are read only inside it;
// a results path with a line break cannot inject YAML; summary.json of the
// wrong types names the file and the key. Each refusal exits 2 and writes
// nothing. The results directory is a copy of the committed
// results/pareto_paper (no tuning run).
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/pick.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

// Every file under `root` with its content: what a refused command must leave as it was.
std::map<std::string, std::string> Snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_symlink()) files[e.path().string()] = "-> " + fs::read_symlink(e.path()).string();
    else if (e.is_regular_file()) files[e.path().string()] = e.file_size() > (1 << 20) ? std::to_string(e.file_size()) : ReadText(e.path());
    else files[e.path().string()] = "(dir)";
  }
  return files;
}

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

class PickValidation : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing_util::FreshTestDirectory("cleggtune-pick-validation");
    results_ = root_ / "results";
    fs::create_directories(results_);
    const fs::path source = fs::path(CLEGGTUNE_SOURCE_DIR) / "results/pareto_paper";
    for (const char* f : {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv", "front_SMC_Clegg.csv"})
      fs::copy_file(source / f, results_ / f);
    fs::create_directories(root_ / "out");
  }
  void TearDown() override { fs::remove_all(root_); }

  // Sets `column` of data row `row` (1 = the first) of the SMC+Clegg front.
  void SetCell(int row, const std::string& column, const std::string& value) {
    const fs::path front = results_ / "front_SMC_Clegg.csv";
    std::istringstream in(ReadText(front));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    const auto split = [](const std::string& l) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      if (!l.empty() && l.back() == ',') cells.emplace_back();
      return cells;
    };
    const std::vector<std::string> header = split(lines[0]);
    std::vector<std::string> cells = split(lines[static_cast<std::size_t>(row)]);
    const auto it = std::find(header.begin(), header.end(), column);
    ASSERT_NE(it, header.end()) << column;
    cells[static_cast<std::size_t>(it - header.begin())] = value;
    std::string joined;
    for (std::size_t i = 0; i < cells.size(); ++i) joined += (i ? "," : "") + cells[i];
    lines[static_cast<std::size_t>(row)] = joined;
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    WriteText(front, text);
  }

  Output Pick(const std::string& rule, const fs::path& results = {}) {
    const fs::path dir = results.empty() ? results_ : results;
    return RunCli("pick '" + dir.string() + "' --controller SMC+Clegg " + rule + " --out '" + Out().string() +
                      "' --ros2-params clegg",
                  root_);
  }
  fs::path Out() const { return root_ / "out" / "picked.yaml"; }
  fs::path Ros2() const { return root_ / "out" / "picked_ros2_params.yaml"; }

  // A refused pick: exit 2, the message, and every file as it was.
  void ExpectRefused(const std::string& rule, const std::vector<std::string>& message) {
    const auto before = Snapshot(root_);
    const Output o = Pick(rule);
    EXPECT_EQ(o.code, 2) << rule << ": " << o.err;
    for (const std::string& m : message) EXPECT_CONTAINS(o.err, m);
    EXPECT_FALSE(fs::exists(Out())) << rule;
    EXPECT_FALSE(fs::exists(Ros2())) << rule;
    auto after = Snapshot(root_);
    after.erase((root_ / "stderr.txt").string());
    auto expected = before;
    expected.erase((root_ / "stderr.txt").string());
    EXPECT_EQ(after, expected) << rule << ": a refused pick changed files";
  }

  fs::path root_, results_;
};

TEST_F(PickValidation, GainsOutsideTheTypesRangeAreRefusedWithTheFileLineAndKey) {
  SetCell(1, "lambda1", "-5");
  ExpectRefused("--rank 1", {"front_SMC_Clegg.csv:2: lambda1:", "front row 1 cannot be used", "lambda1 must be > 0",
                             "got -5", "smc_clegg controller does not accept it"});
  SetCell(1, "lambda1", "1");
  SetCell(1, "K_Cl", "7");
  ExpectRefused("--rank 1", {"front_SMC_Clegg.csv:2: K_Cl:", "K_Cl must be in [0, 1], got 7"});
}

TEST_F(PickValidation, RowsWithValuesThatAreNotFiniteAreSkippedAndCounted) {
  // Row 1 has the front's largest TVu; a NaN there once won --minimise TVu
  // (no comparison with NaN is true). Rows with kD inf and an empty lambda1
  // are skipped too.
  SetCell(1, "TVu", "nan");
  SetCell(2, "kD", "inf");
  SetCell(3, "lambda1", "");
  const FrontTable front = ReadFrontTable((results_ / "front_SMC_Clegg.csv").string());
  int best_rank = 0;
  double best = 1e300;
  for (const FrontRow& r : front.rows) {
    if (r.rank <= 3) continue;
    if (front.Metric(r, "TVu") < best) {
      best = front.Metric(r, "TVu");
      best_rank = r.rank;
    }
  }
  const Output o = Pick("--minimise TVu");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "front row " + std::to_string(best_rank) + " of");
  EXPECT_CONTAINS(o.out, "skipped 3 front row(s) with a value that is not a finite number");
  EXPECT_CONTAINS(o.out, "front_SMC_Clegg.csv line 2, 3, 4)");
  // The written files hold the row's gains and parse as YAML.
  const StudyConfig picked = LoadStudyConfig(Out().string());
  EXPECT_EQ(picked.controllers.at(0).Get("kD"), front.rows[static_cast<std::size_t>(best_rank - 1)].gains[1]);

  // A skipped row named by --rank (or as the knee) is refused with the reason.
  fs::remove(Out());
  fs::remove(Ros2());
  ExpectRefused("--rank 2", {"front_SMC_Clegg.csv:3: --rank:", "front row 2 cannot be picked: kD is infinite"});
  ExpectRefused("--rank 3", {"front_SMC_Clegg.csv:4: --rank:", "lambda1 is empty or nan"});
  ExpectRefused("--rank 1", {"front row 1 cannot be picked: TVu is nan"});
}

TEST_F(PickValidation, AFrontWhereNoRowIsUsableIsRefused) {
  const FrontTable front = ReadFrontTable((results_ / "front_SMC_Clegg.csv").string());
  for (std::size_t r = 1; r <= front.rows.size(); ++r) SetCell(static_cast<int>(r), "IAE", "inf");
  ExpectRefused("--minimise TVu", {"no row of the front can be picked"});
}

TEST_F(PickValidation, FilesOfTheResultsDirectoryAreNotFollowedOutOfIt) {
  const fs::path secret = root_ / "secret.txt";
  WriteText(secret, "SECRET-FIRST-LINE: root:$y$j9T$hash\n");
  fs::remove(results_ / "study.yaml");
  fs::create_symlink(secret, results_ / "study.yaml");
  {
    const auto before = Snapshot(root_);
    const Output o = Pick("--knee");
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_CONTAINS(o.err, "study.yaml");
    EXPECT_CONTAINS(o.err, "is a symbolic link that leads out of");
    EXPECT_EQ(o.err.find("SECRET"), std::string::npos) << "the target's content is never printed: " << o.err;
    EXPECT_FALSE(fs::exists(Out()));
    auto after = Snapshot(root_);
    after.erase((root_ / "stderr.txt").string());
    auto expected = before;
    expected.erase((root_ / "stderr.txt").string());
    EXPECT_EQ(after, expected);
  }
  // A link that stays inside the directory is followed.
  fs::remove(results_ / "study.yaml");
  fs::copy_file(fs::path(CLEGGTUNE_SOURCE_DIR) / "results/pareto_paper/study.yaml", results_ / "study.copy.yaml");
  fs::create_symlink("study.copy.yaml", results_ / "study.yaml");
  EXPECT_EQ(Pick("--knee").code, 0);
  fs::remove(Out());
  fs::remove(Ros2());
  // The front and summary.json too.
  fs::rename(results_ / "front_SMC_Clegg.csv", root_ / "front_outside.csv");
  fs::create_symlink(root_ / "front_outside.csv", results_ / "front_SMC_Clegg.csv");
  ExpectRefused("--knee", {"front_SMC_Clegg.csv", "is a symbolic link that leads out of"});
}

TEST_F(PickValidation, AStudyYamlThatNamesOtherFilesIsRefused) {
  WriteText(results_ / "study.yaml", "scenario: " + (root_ / "secret.yaml").string() + "\n" +
                                         ReadText(results_ / "study.yaml"));
  ExpectRefused("--knee", {"study.yaml:1: scenario:", "names no other file"});
}

TEST_F(PickValidation, AResultsPathWithALineBreakCannotInjectYaml) {
  const fs::path odd = root_ / "res\nclegg: {ros__parameters: {kD: -1}}\nx";
  fs::rename(results_, odd);
  const Output o = Pick("--rank 2", odd);
  ASSERT_EQ(o.code, 0) << o.err;
  // The ROS 2 file has the one node, with the row's gains.
  const YAML::Node ros = YAML::LoadFile(Ros2().string());
  ASSERT_TRUE(ros.IsMap());
  EXPECT_EQ(ros.size(), 1u) << ReadText(Ros2());
  EXPECT_GT(ros["clegg"]["ros__parameters"]["kD"].as<double>(), 0.0) << ReadText(Ros2());
  // The study reads back, and every comment is one line.
  const StudyConfig picked = LoadStudyConfig(Out().string());
  EXPECT_EQ(picked.controllers.size(), 1u);
  EXPECT_CONTAINS(ReadText(Out()), "res\\nclegg: {ros__parameters: {kD: -1}}\\nx");
}

TEST_F(PickValidation, SummaryJsonOfTheWrongTypesNamesTheFileAndTheKey) {
  nlohmann::json j = nlohmann::json::parse(ReadText(results_ / "summary.json"));
  j["robust"] = {{"samples", "many"}, {"statistic", "max"}, {"alpha", 0.2}};
  WriteText(results_ / "summary.json", j.dump());
  ExpectRefused("--knee", {"summary.json: robust.samples: expected an integer, got a string 'many'"});
  j["robust"] = {{"samples", 4}, {"statistic", 3}};
  WriteText(results_ / "summary.json", j.dump());
  ExpectRefused("--knee", {"summary.json: robust.statistic: expected a string, got a number"});
  j.erase("robust");
  j["objectives"] = {"IAE", 7};
  WriteText(results_ / "summary.json", j.dump());
  ExpectRefused("--knee", {"summary.json: objectives[1]: expected a string, got a number"});
  j["objectives"] = {"IAE", "IAE"};
  WriteText(results_ / "summary.json", j.dump());
  ExpectRefused("--knee", {"summary.json: objectives[1]: the two objectives must differ"});
  WriteText(results_ / "summary.json", "[1, 2]");
  ExpectRefused("--knee", {"summary.json: expected an object, got a list"});
}

TEST_F(PickValidation, FrontCellsAreReadWithBoundsAndQuotedAsBoundedExcerpts) {
  // A rank beyond int, a 100 kB cell and a control character: exit 2 with a short message.
  SetCell(1, "rank", "99999999999999999999999");
  ExpectRefused("--knee", {"front_SMC_Clegg.csv:2: rank: expected a whole number >= 1"});
  SetCell(1, "rank", "1");
  SetCell(2, "kD", std::string(100000, '7'));
  {
    const Output o = Pick("--knee");
    EXPECT_EQ(o.code, 2);
    EXPECT_CONTAINS(o.err, "front_SMC_Clegg.csv:3: kD: cell 3 ('kD') is 100000 bytes, longer than the 64 KiB");
    EXPECT_LT(o.err.size(), 600u) << o.err;
  }
  SetCell(2, "kD", "1\x1b[2J");
  ExpectRefused("--knee", {"front_SMC_Clegg.csv:3: kD: expected a number, got '1\\x1b[2J'"});
}

TEST_F(PickValidation, AnOversizedFrontIsRefusedBeforeItIsRead) {
  // A sparse 80 MiB file: above the 64 MiB cap of a results CSV.
  const fs::path front = results_ / "front_SMC_Clegg.csv";
  fs::resize_file(front, 80u << 20);
  ExpectRefused("--knee", {"front_SMC_Clegg.csv", "it is 80.0 MiB, larger than the 64.0 MiB allowed"});
  // A 40 MiB line (one cell of NUL bytes): refused at the 1 MiB line cap.
  fs::resize_file(front, 40u << 20);
  const Output o = Pick("--knee");
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "is longer than the 1 MiB a line may have; stopped reading there");
  EXPECT_LT(o.err.size(), 600u) << o.err;
}

TEST_F(PickValidation, AMissingOutputDirectoryIsAnInputError) {
  const Output o = RunCli("pick '" + results_.string() + "' --controller SMC+Clegg --knee --out '" +
                              (root_ / "no" / "such" / "x.yaml").string() + "'",
                          root_);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "--out: cannot write it: the directory " + (root_ / "no" / "such").string() + " does not exist");
  EXPECT_FALSE(fs::exists(root_ / "no"));
}

}  // namespace
}  // namespace cleggtune::tuning
