// A recipe's delay_margin constraint (docs/tuning.md, "A delay-margin
// constraint"): the problem adds the simulated margin to every otherwise
// feasible evaluation and only then; a tune keeps only gains whose margin
// meets the bound (checked against `simulate --delay-margin` of the knee),
// writes the column only where the recipe constrains it and replays it on
// --resume; bad bounds are refused with the file and line (exit 2).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/csv.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/simulated_delay_margin.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "test_util/cli_runner.h"
#include "test_util/short_scenario.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

SearchSpace Lambda1Space() {
  SearchSpace space;
  space.gains = {GainRange{"lambda1", 1, 40, GainScale::kLog}};
  return space;
}

TEST(DelayMarginConstraint, CheckUsesTheRecipesMaxErrorBound) {
  EXPECT_FALSE(DelayMarginCheckOf({MetricConstraint{"max_error", 0.2, std::nullopt}}).has_value());
  const auto check = DelayMarginCheckOf({MetricConstraint{"max_error", 0.1, std::nullopt},
                                         MetricConstraint{"delay_margin", std::nullopt, 0.05},
                                         MetricConstraint{"max_error", 0.15, std::nullopt}});
  ASSERT_TRUE(check.has_value());
  EXPECT_EQ(check->options.max_error_bound, 0.1);  // the tightest
  EXPECT_FALSE(check->options.cancellable);
  ASSERT_EQ(check->others.size(), 2u);
  EXPECT_EQ(check->others[0].metric, "max_error");
  // Without a max_error bound: the recipes' default criterion.
  EXPECT_EQ(DelayMarginCheckOf({MetricConstraint{"delay_margin", std::nullopt, 0.05}})->options.max_error_bound, 0.2);
}

TEST(DelayMarginConstraint, ProblemAddsTheMarginOnlyToOtherwiseFeasibleRuns) {
  const Scenario sc = testing_util::ShortScenario(PlatformMode::kDynamic, 3.0);
  const ControllerConfig c = testing_util::ShortController("smc");
  const ClosedLoop loop(sc);
  ClosedLoopProblem p(loop, c, Lambda1Space());
  EXPECT_EQ(p.MetricNames(), ClosedLoopProblem::RunMetricNames());  // no column unless constrained
  const std::vector<MetricConstraint> constraints = {MetricConstraint{"max_error", 0.2, std::nullopt},
                                                     MetricConstraint{"delay_margin", std::nullopt, 0.01}};
  p.ConstrainDelayMargin(*DelayMarginCheckOf(constraints));
  const std::vector<std::string> names = p.MetricNames();
  ASSERT_EQ(names.size(), ClosedLoopProblem::RunMetricNames().size() + 1);
  EXPECT_EQ(names[ClosedLoopProblem::kDelayMarginIndex], "delay_margin");

  // A feasible run: its margin is the bisection's, bit for bit.
  const Evaluation e = p.Evaluate(p.ScaledOf(c));
  ASSERT_TRUE(e.completed);
  SimulatedDelayMarginOptions o;
  o.max_error_bound = 0.2;
  const SimulatedDelayMargin m = ComputeSimulatedDelayMargin(sc, c, o);
  EXPECT_EQ(e.metrics[ClosedLoopProblem::kDelayMarginIndex], m.margin);
  EXPECT_GT(m.margin, 0.0);
  EXPECT_GE(m.runs, 2);

  // A run that exceeds another constraint's max: no margin computed (NaN).
  ClosedLoopProblem tight(loop, c, Lambda1Space());
  const std::vector<MetricConstraint> strict = {MetricConstraint{"max_error", 1e-6, std::nullopt},
                                                MetricConstraint{"delay_margin", std::nullopt, 0.01}};
  tight.ConstrainDelayMargin(*DelayMarginCheckOf(strict));
  EvaluationLimits limits;
  limits.max_bounds = {MaxBound{static_cast<int>(Metric::kMaxError), 1e-6}};
  limits.early_stop = true;
  const Evaluation f = tight.EvaluateWithin(tight.ScaledOf(c), limits);
  EXPECT_FALSE(f.completed);
  ASSERT_EQ(f.metrics.size(), names.size());
  EXPECT_TRUE(std::isnan(f.metrics[ClosedLoopProblem::kDelayMarginIndex]));
}

// ---- through the CLI ----

// The CI study (studies/pareto_ci.yaml) cut to SMC, with `constraints` as given.
fs::path WriteStudy(const fs::path& dir, const std::string& constraints, long evaluations = 40,
                    const std::string& extra = "") {
  const fs::path study = dir / "study.yaml";
  std::ofstream(study) << "name: dm_ci\n"
                          "scenario: "
                       << (fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/paper.yaml").string()
                       << "\n"
                          "simulation: {duration: 10}\n"
                          "disturbances:\n"
                          "  - {start: 5.0, end: 5.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                       << extra
                       << "tuning:\n"
                          "  name: dm\n"
                          "  gains:\n"
                          "    lambda1: {min: 1, max: 40, scale: log}\n"
                          "    kD:      {min: 0.1, max: 20, scale: log}\n"
                          "    delta:   {min: 0.05, max: 2, scale: log}\n"
                          "  objectives: [IAE, TVu]\n"
                          "  constraints: "
                       << constraints
                       << "\n"
                          "  front: {search: classic, method: epsilon_constraint, points: 4}\n"
                          "  budget: {evaluations: "
                       << evaluations
                       << ", seconds: 600, starts: 1}\n"
                          "  seed: 1\n"
                          "  threads: 2\n"
                          "tune: [SMC]\n";
  return study;
}

// The rows of a CSV file by column name.
std::vector<std::map<std::string, std::string>> Rows(const fs::path& file) {
  std::istringstream in(ReadText(file));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string Header(const fs::path& file) {
  const std::string text = ReadText(file);
  return text.substr(0, text.find('\n'));
}

TEST(DelayMarginConstraint, TuneKeepsOnlyGainsWithTheMarginAndResumes) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-dm-tune");
  const double bound = 0.05;
  const fs::path study = WriteStudy(dir, "[{metric: max_error, max: 0.2}, {metric: delay_margin, min: 0.05}]");
  const fs::path out = dir / "results";
  const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(Header(out / "evaluations.csv").find(",stop_time,delay_margin,progress,"), std::string::npos)
      << Header(out / "evaluations.csv");
  EXPECT_NE(Header(out / "front_SMC.csv").find(",ITAE,delay_margin,on_bound,"), std::string::npos)
      << Header(out / "front_SMC.csv");

  // Every evaluation that completed within max_error has a margin; the
  // feasible ones meet the bound and some tracking ones do not (the bound
  // excludes them: the high-gain corner of the box).
  long excluded = 0, feasible = 0;
  for (const auto& row : Rows(out / "evaluations.csv")) {
    const bool tracks = row.at("status") == "ok" && std::stod(row.at("max_error")) <= 0.2;
    const std::string& cell = row.at("delay_margin");
    if (!tracks) {
      EXPECT_EQ(cell, "nan") << "a margin computed for a run that fails another constraint";
      continue;
    }
    const double margin = std::stod(cell);
    if (row.at("feasible") == "1") {
      ++feasible;
      EXPECT_GE(margin, bound);
    } else {
      ++excluded;
      EXPECT_LT(margin, bound);
    }
  }
  EXPECT_GT(feasible, 0);
  EXPECT_GT(excluded, 0) << "the bound excludes no tracking candidate: the test shows nothing";

  // The knee's margin is what `simulate --delay-margin` says of knee.yaml.
  const auto front = Rows(out / "front_SMC.csv");
  ASSERT_FALSE(front.empty());
  double knee_margin = std::nan("");
  for (const auto& row : front) {
    EXPECT_GE(std::stod(row.at("delay_margin")), bound);
    if (row.at("knee") == "1") knee_margin = std::stod(row.at("delay_margin"));
  }
  ASSERT_FALSE(std::isnan(knee_margin));
  const Output s = RunCli("simulate '" + (out / "knee.yaml").string() + "' --json --delay-margin", dir);
  ASSERT_EQ(s.code, 0) << s.err;
  const nlohmann::json j = nlohmann::json::parse(s.out);
  bool found = false;
  for (const auto& run : j.at("runs")) {
    if (run.at("controller").get<std::string>().find("knee") == std::string::npos) continue;
    EXPECT_EQ(run.at("delay_margin").at("simulated").at("margin").get<double>(), knee_margin);
    found = true;
  }
  EXPECT_TRUE(found) << s.out;

  // --resume replays every evaluation, margins included: nothing is
  // simulated again and the files are the same.
  const std::string evaluations = ReadText(out / "evaluations.csv"), front_csv = ReadText(out / "front_SMC.csv");
  const Output r = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure --resume --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json rj = nlohmann::json::parse(r.out);
  EXPECT_EQ(rj.at("resume_rejected").get<long>(), 0);
  EXPECT_GT(rj.at("preloaded_evaluations").get<long>(), 0);
  EXPECT_EQ(rj.at("controllers")[0].at("simulated").get<long>(), 0);
  EXPECT_EQ(ReadText(out / "evaluations.csv"), evaluations);
  EXPECT_EQ(ReadText(out / "front_SMC.csv"), front_csv);
  fs::remove_all(dir);
}

// Every row of an evaluations.csv that completed within the max_error bound
// has a margin; the rest have "nan".
void ExpectMarginsWhereNeeded(const fs::path& csv, double max_error) {
  for (const auto& row : Rows(csv)) {
    const bool tracks = row.at("status") == "ok" && std::stod(row.at("max_error")) <= max_error;
    if (tracks) EXPECT_NE(row.at("delay_margin"), "nan");
    else EXPECT_EQ(row.at("delay_margin"), "nan");
  }
}

TEST(DelayMarginConstraint, ResumeAfterTheRecipeChangesEvaluatesTheUnknownMarginsAgain) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-dm-change");
  const fs::path out = dir / "results";
  // A study without the constraint, then resumed with it: the rows that
  // tracked have no margin on record, so they are evaluated again (not
  // replayed as infeasible); those that failed are replayed.
  const fs::path plain = WriteStudy(dir, "[{metric: max_error, max: 0.2}]", 20);
  ASSERT_EQ(RunCli("tune '" + plain.string() + "' --out '" + out.string() + "' --no-figure", dir).code, 0);
  long tracked = 0, failed = 0;
  for (const auto& row : Rows(out / "evaluations.csv"))
    (row.at("status") == "ok" && std::stod(row.at("max_error")) <= 0.2 ? tracked : failed) += 1;
  ASSERT_GT(tracked, 0);
  ASSERT_GT(failed, 0);
  const fs::path constrained =
      WriteStudy(dir, "[{metric: max_error, max: 0.2}, {metric: delay_margin, min: 0.05}]", 20);
  const Output r = RunCli("tune '" + constrained.string() + "' --out '" + out.string() + "' --no-figure --resume --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("resume_rejected").get<long>(), tracked);
  EXPECT_EQ(j.at("preloaded_evaluations").get<long>(), failed);
  ExpectMarginsWhereNeeded(out / "evaluations.csv", 0.2);

  // The tracking criterion changes with the max_error bound: margins
  // recorded under 0.2 m are computed again under 0.15 m.
  const fs::path tighter =
      WriteStudy(dir, "[{metric: max_error, max: 0.15}, {metric: delay_margin, min: 0.05}]", 20);
  const Output t = RunCli("tune '" + tighter.string() + "' --out '" + out.string() + "' --no-figure --resume --json", dir);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_GT(nlohmann::json::parse(t.out).at("resume_rejected").get<long>(), 0);
  ExpectMarginsWhereNeeded(out / "evaluations.csv", 0.15);
  fs::remove_all(dir);
}

TEST(DelayMarginConstraint, StudyWithoutItHasNoColumn) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-dm-none");
  const fs::path study = WriteStudy(dir, "[{metric: max_error, max: 0.2}]", 12);
  const fs::path out = dir / "results";
  const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure", dir);
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(Header(out / "evaluations.csv").find("delay_margin"), std::string::npos);
  EXPECT_EQ(Header(out / "front_SMC.csv").find("delay_margin"), std::string::npos);
  EXPECT_EQ(ReadText(out / "summary.json").find("\"delay_margin\""), std::string::npos);
  fs::remove_all(dir);
}

struct BadBound {
  const char* constraints;
  const char* message;
};

TEST(DelayMarginConstraint, BadBoundsAreRefusedWithFileAndLine) {
  const fs::path dir = testing_util::FreshTestDirectory("cleggtune-dm-bad");
  const BadBound cases[] = {
      {"[{metric: delay_margin, min: -0.01}]", "a delay_margin min must be in (0, 0.25) s"},
      {"[{metric: delay_margin, min: 0.3}]", "a delay_margin min must be in (0, 0.25) s"},
      {"[{metric: delay_margin, max: 0.1}]", "a delay_margin constraint takes only a min"},
      {"[{metric: delay_margin, min: 0.01, max: 0.1}]", "a delay_margin constraint takes only a min"},
  };
  for (const BadBound& c : cases) {
    const fs::path study = WriteStudy(dir, c.constraints);
    const fs::path out = dir / "results";
    const Output o = RunCli("tune '" + study.string() + "' --out '" + out.string() + "' --no-figure", dir);
    EXPECT_EQ(o.code, 2) << c.constraints << ": " << o.err;
    // The recipe is inline: its constraints are on line 13 of the study.
    EXPECT_NE(o.err.find(study.string() + ":13: tuning.constraints[0]."), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(out)) << c.constraints;
  }
  // A robust recipe may not name it.
  const fs::path study = WriteStudy(dir,
                                    "[{metric: delay_margin, min: 0.05}]\n"
                                    "  robust: {samples: 2, plant_uncertainty: {B_std: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]}}");
  const Output o = RunCli("tune '" + study.string() + "' --out '" + (dir / "results").string() + "' --no-figure", dir);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find(study.string() + ":13: tuning.constraints: a delay_margin constraint is for nominal studies"),
            std::string::npos)
      << o.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
