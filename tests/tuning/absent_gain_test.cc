// One convention for a gain a controller type lacks: an empty cell in
// evaluations.csv and the front files (null in JSON). Files written before
// it hold 0 for K_Cl of a type without a reset (and no ITAE column): resume,
// pick and compare still read them, and read the 0 as absent.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/app/tune_workflow.h"
#include "cleggtune/tuning/compare_results.h"
#include "cleggtune/tuning/front_file.h"
#include "cleggtune/tuning/pick.h"
#include "cleggtune/app/tune_workflow.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') quoted = !quoted;
    if (ch == ',' && !quoted) {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += ch;
    }
  }
  cells.push_back(cell);
  return cells;
}

std::string Join(const std::vector<std::string>& cells) {
  std::string s;
  for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s;
}

// The file as the older convention wrote it: `value` in column `gain` of the
// rows whose first cell is `first` (or every row when empty), and without
// the columns named in `drop`.
std::string Legacy(const std::string& text, const std::string& gain, const std::string& value,
                   const std::string& first, const std::vector<std::string>& drop) {
  std::istringstream in(text);
  std::string line, out;
  std::vector<std::string> header;
  std::size_t g = 0;
  std::vector<bool> dropped;
  while (std::getline(in, line)) {
    std::vector<std::string> cells = Split(line);
    if (header.empty()) {
      header = cells;
      g = static_cast<std::size_t>(std::find(header.begin(), header.end(), gain) - header.begin());
      for (const std::string& h : header) dropped.push_back(std::find(drop.begin(), drop.end(), h) != drop.end());
    } else if (cells.size() == header.size() && (first.empty() || cells[0] == first) && g < cells.size()) {
      EXPECT_EQ(cells[g], "") << "the new convention leaves " << gain << " empty: " << line;
      cells[g] = value;
    }
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= dropped.size() || !dropped[i]) kept.push_back(cells[i]);
    out += Join(kept) + "\n";
  }
  return out;
}

const char* kStudy = R"(name: absent_gains
simulation: {integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}}
controllers:
  - {name: SMC, type: smc, lambda1: 2, kD: 0.2, delta: 0.2}
  - {name: Clegg, type: smc_clegg, lambda1: 2, kD: 0.2, delta: 0.2, K_Cl: 0.5}
tuning: {front: {search: classic, points: 3}, budget: {evaluations: 14, seconds: 120, starts: 1}}
)";

class AbsentGain : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-absent-gain-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    Tune(*dir_ / "fresh", false);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static TuningStudyResult Tune(const fs::path& out, bool resume) {
    TuneOptions options;
    options.out_dir = out.string();
    options.draw_figure = false;
    options.threads = 2;
    options.resume = resume;
    return RunTuningStudy(ParseTuningStudy(kStudy, "absent_gains.yaml"), options);
  }
  static fs::path Fresh() { return *dir_ / "fresh"; }
  static fs::path* dir_;
};
fs::path* AbsentGain::dir_ = nullptr;

TEST_F(AbsentGain, EveryFileLeavesTheCellEmptyAndJsonSaysNull) {
  const FrontTable smc = ReadFrontTable((Fresh() / "front_SMC.csv").string());
  const auto k = std::find(smc.gain_names.begin(), smc.gain_names.end(), "K_Cl") - smc.gain_names.begin();
  ASSERT_LT(static_cast<std::size_t>(k), smc.gain_names.size());
  ASSERT_FALSE(smc.rows.empty());
  for (const FrontRow& r : smc.rows) EXPECT_TRUE(std::isnan(r.gains[static_cast<std::size_t>(k)]));
  const FrontTable clegg = ReadFrontTable((Fresh() / "front_Clegg.csv").string());
  for (const FrontRow& r : clegg.rows) EXPECT_GE(r.gains[static_cast<std::size_t>(k)], 0.0);
  // evaluations.csv: the SMC rows' K_Cl cell is empty, not 0 or nan.
  const std::string csv = Read(Fresh() / "evaluations.csv");
  const std::vector<std::string> header = Split(csv.substr(0, csv.find('\n')));
  const auto kc = std::find(header.begin(), header.end(), "K_Cl") - header.begin();
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  int smc_rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = Split(line);
    if (cells[0] != "SMC") continue;
    ++smc_rows;
    EXPECT_EQ(cells[static_cast<std::size_t>(kc)], "") << line;
  }
  EXPECT_GT(smc_rows, 0);
  const json summary = json::parse(Read(Fresh() / "summary.json"));
  EXPECT_TRUE(summary["controllers"][0]["front"][0]["K_Cl"].is_null());
  EXPECT_TRUE(summary["controllers"][1]["front"][0]["K_Cl"].is_number());
}

TEST_F(AbsentGain, ResumeReplaysAnOldFileThatHoldsZeroThere) {
  const fs::path old = *dir_ / "old_evaluations";
  fs::remove_all(old);
  fs::copy(Fresh(), old, fs::copy_options::recursive);
  Write(old / "evaluations.csv", Legacy(Read(Fresh() / "evaluations.csv"), "K_Cl", "0", "SMC", {}));
  ASSERT_NE(Read(old / "evaluations.csv"), Read(Fresh() / "evaluations.csv"));
  const TuningStudyResult r = Tune(old, true);
  const json summary = json::parse(Read(old / "summary.json"));
  EXPECT_EQ(summary["resume_rejected"], 0);
  for (const json& c : summary["controllers"]) EXPECT_EQ(c["simulated"], 0) << c["controller"];
  // The canonical form is written back: empty cells again, the same fronts.
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_Clegg.csv"})
    EXPECT_EQ(Read(old / f), Read(Fresh() / f)) << f;
}

TEST_F(AbsentGain, ResumeReevaluatesRowsOfAFileWithoutANewerMetric) {
  const fs::path old = *dir_ / "no_itae";
  fs::remove_all(old);
  fs::copy(Fresh(), old, fs::copy_options::recursive);
  const std::string legacy = Legacy(Read(Fresh() / "evaluations.csv"), "K_Cl", "0", "SMC", {"ITAE"});
  Write(old / "evaluations.csv", legacy);
  const long rows = static_cast<long>(std::count(legacy.begin(), legacy.end(), '\n')) - 1;
  Tune(old, true);
  const json summary = json::parse(Read(old / "summary.json"));
  // Nothing in the file says what ITAE the rows had: none is trusted, each is run again.
  EXPECT_EQ(summary["resume_rejected"].get<long>(), rows);
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_Clegg.csv"})
    EXPECT_EQ(Read(old / f), Read(Fresh() / f)) << f;
}

TEST_F(AbsentGain, PickAndCompareReadOldFrontFiles) {
  const fs::path old = *dir_ / "old_fronts";
  fs::remove_all(old);
  fs::copy(Fresh(), old, fs::copy_options::recursive);
  Write(old / "front_SMC.csv", Legacy(Read(Fresh() / "front_SMC.csv"), "K_Cl", "0", "", {"ITAE"}));
  PickRule knee;
  const Pick fresh = PickFromResults(Fresh().string(), "SMC", knee);
  const Pick legacy = PickFromResults(old.string(), "SMC", knee);
  EXPECT_EQ(legacy.row.rank, fresh.row.rank);
  EXPECT_FALSE(legacy.controller.HasKey("K_Cl"));
  for (const char* g : {"lambda1", "kD", "delta"}) EXPECT_EQ(legacy.controller.Get(g), fresh.controller.Get(g)) << g;
  EXPECT_TRUE(std::isnan(legacy.front.Metric(legacy.row, "ITAE")));  // the old file has no such column
  EXPECT_EQ(legacy.front.Metric(legacy.row, "IAE"), fresh.front.Metric(fresh.row, "IAE"));
  // The old 0 reads as absent, like the new empty cell.
  const auto k = std::find(legacy.front.gain_names.begin(), legacy.front.gain_names.end(), "K_Cl") -
                 legacy.front.gain_names.begin();
  EXPECT_TRUE(std::isnan(legacy.row.gains[static_cast<std::size_t>(k)]));

  const TunedResults a = LoadTunedResults(Fresh().string());
  const TunedResults b = LoadTunedResults(old.string());
  ASSERT_EQ(a.fronts.size(), b.fronts.size());
  for (std::size_t i = 0; i < a.fronts.size(); ++i) {
    EXPECT_EQ(a.fronts[i].points, b.fronts[i].points) << a.fronts[i].name;
    ASSERT_EQ(a.fronts[i].gains.size(), b.fronts[i].gains.size());
    for (std::size_t p = 0; p < a.fronts[i].gains.size(); ++p)
      for (std::size_t g = 0; g < a.fronts[i].gains[p].size(); ++g) {
        const double x = a.fronts[i].gains[p][g], y = b.fronts[i].gains[p][g];
        EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << a.fronts[i].name << " " << a.fronts[i].gain_names[g];
      }
  }
}

}  // namespace
}  // namespace cleggtune::tuning
