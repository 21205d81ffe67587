// ITAE, added through the metric catalogue alone, is a tuning objective and
// constraint like the older metrics: a study minimising it tunes, and its
// value reaches summary.json, evaluations.csv, the front file and the report.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/app/tune_workflow.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/tuning/pick.h"
#include "cleggtune/app/tune_workflow.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> HeaderOf(const fs::path& p) {
  std::istringstream in(Read(p));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cells;
  std::stringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
  return cells;
}

const char* kStudy = R"(name: itae_tuned
simulation: {integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}}
controllers:
  - {name: SMC, type: smc, lambda1: 2, kD: 0.2, delta: 0.2}
tuning:
  objectives: [ITAE, TVu]
  constraints: [{metric: max_error, max: 0.2}, {metric: ITAE, max: 50}]
  front: {search: classic, points: 3}
  budget: {evaluations: 16, seconds: 120, starts: 1}
)";

TEST(ItaeObjective, AStudyMinimisingItaeTunesAndReportsIt) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-itae-objective-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  TuneOptions options;
  options.out_dir = dir.string();
  options.draw_figure = false;
  options.threads = 2;
  const TuningStudyResult r = RunTuningStudy(ParseTuningStudy(kStudy, "itae.yaml"), options);
  ASSERT_EQ(r.controllers.size(), 1u);
  const ControllerTuning& c = r.controllers[0];
  ASSERT_FALSE(c.front.empty());

  // The front's first objective is the points' ITAE, within the constraint.
  const auto itae = std::find(r.metric_names.begin(), r.metric_names.end(), "ITAE") - r.metric_names.begin();
  ASSERT_LT(static_cast<std::size_t>(itae), r.metric_names.size());
  for (const TunedPoint& p : c.front) {
    EXPECT_EQ(p.objectives[0], p.metrics[static_cast<std::size_t>(itae)]);
    EXPECT_GT(p.objectives[0], 0.0);
    EXPECT_LE(p.objectives[0], 50.0);
  }

  const nlohmann::json summary = nlohmann::json::parse(Read(dir / "summary.json"));
  EXPECT_EQ(summary["objectives"], nlohmann::json({"ITAE", "TVu"}));
  ASSERT_FALSE(summary["controllers"][0]["front"].empty());
  EXPECT_EQ(summary["controllers"][0]["front"][0]["ITAE"].get<double>(), c.front[0].objectives[0]);
  EXPECT_TRUE(summary["controllers"][0]["configured"].contains("ITAE"));

  // A new column after the older metric columns, in both CSV files.
  const std::vector<std::string> front = HeaderOf(dir / "front_SMC.csv");
  const auto at = [](const std::vector<std::string>& h, const std::string& n) {
    return std::find(h.begin(), h.end(), n) - h.begin();
  };
  ASSERT_LT(static_cast<std::size_t>(at(front, "ITAE")), front.size());
  EXPECT_EQ(at(front, "ITAE"), at(front, "resets") + 1);
  const std::vector<std::string> evaluations = HeaderOf(dir / "evaluations.csv");
  EXPECT_EQ(at(evaluations, "ITAE"), at(evaluations, "resets") + 1);
  EXPECT_EQ(at(evaluations, "IAE") + 5, at(evaluations, "resets"));

  // pick reads it back and selects on it.
  const FrontTable table = ReadFrontTable((dir / "front_SMC.csv").string());
  ASSERT_EQ(table.rows.size(), c.front.size());
  EXPECT_EQ(table.Metric(table.rows[0], "ITAE"), c.front[0].objectives[0]);
  PickRule rule;
  rule.kind = PickRule::Kind::kWhere;
  rule.minimise = "ITAE";
  const FrontRow& best = PickRow(table, rule);
  for (const FrontRow& row : table.rows) EXPECT_LE(table.Metric(best, "ITAE"), table.Metric(row, "ITAE"));

  // The report's tables carry it as an objective column.
  const std::string report = Read(dir / "report.md");
  EXPECT_NE(report.find("Objectives (minimised): ITAE, TVu"), std::string::npos);
  EXPECT_NE(report.find("| ITAE | TVu | max_error |"), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
