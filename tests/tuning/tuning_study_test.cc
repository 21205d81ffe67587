// The CI tuning study (studies/pareto_ci.yaml: the paper's plant on a 10-s
// scenario, 500 evaluations per controller) end to end, on the real closed
// loop: convergence check (SMC is SMC+Clegg with K_Cl = 0), determinism
// across thread counts, --resume, the JSON contract of SPEC §7, and the
// files of results/<study>/.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util/cli_runner.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/report/tuning_report.h"
#include "cleggtune/app/tune_workflow.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;


using testing_util::Output;
using testing_util::RunCli;
using testing_util::ReadText;


// A gain of a front point by name (the study's parameter names are
// lambda1, kD, delta, K_Cl for SMC and SMC+Clegg).
double ClosedLoopProblemGain(const TunedPoint& p, const std::string& name) {
  const std::vector<std::string> names = {"lambda1", "kD", "delta", "K_Cl"};
  return p.gains[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin())];
}

const std::string kStudy = std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/pareto_ci.yaml";

// The study is run on two threads (and, for the determinism test, on one)
// at most once per test program, when a test first needs it: ctest runs each
// test in its own process, so nothing is computed that the test does not use.
class CiStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-tune-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    two_.reset();
    one_.reset();
    delete dir_;
  }
  // The study's result on `threads` threads. Under ctest the study has been
  // computed once by the fixture tests (Fixture.TuneCiStudyOn*Threads, run
  // as `cleggtune tune` on 1 and 2 threads): its results directory is copied
  // and the same search replays every evaluation from it, which gives the
  // same result object and files in milliseconds. Run alone (no fixture),
  // the test computes the study itself.
  static const TuningStudyResult& Run(std::unique_ptr<TuningStudyResult>* slot, int threads, const char* name) {
    if (!*slot) {
      TuneOptions options;
      options.out_dir = (*dir_ / name).string();
      options.threads = threads;
      options.draw_figure = threads == 2;
#ifdef CLEGGTUNE_FIXTURES_DIR
      const fs::path fixture = fs::path(CLEGGTUNE_FIXTURES_DIR) / ("pareto_ci_" + std::to_string(threads));
      if (fs::exists(fixture / "evaluations.csv")) {
        fs::copy(fixture, options.out_dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
        fs::remove(fs::path(options.out_dir) / ".cleggtune.lock");
        options.resume = true;
      }
#endif
      *slot = std::make_unique<TuningStudyResult>(RunTuningStudy(LoadTuningStudy(kStudy), options));
    }
    return **slot;
  }
  static const TuningStudyResult& Two() { return Run(&two_, 2, "two"); }
  static const TuningStudyResult& One() { return Run(&one_, 1, "one"); }
  static fs::path* dir_;
  static std::unique_ptr<TuningStudyResult> two_;
  static std::unique_ptr<TuningStudyResult> one_;
};
fs::path* CiStudy::dir_ = nullptr;
std::unique_ptr<TuningStudyResult> CiStudy::two_;
std::unique_ptr<TuningStudyResult> CiStudy::one_;

TEST_F(CiStudy, SmcCleggFrontIsAtLeastSmcsMinusOnePercent) {
  // SMC+Clegg's search space contains SMC's (K_Cl = 0 reproduces SMC bit for
  // bit), so a converged search cannot give it a worse front.
  ASSERT_EQ(Two().controllers.size(), 2u);
  const ControllerTuning& smc = Two().controllers[0];
  const ControllerTuning& clegg = Two().controllers[1];
  ASSERT_EQ(smc.configured.name, "SMC");
  ASSERT_EQ(clegg.configured.name, "SMC+Clegg");
  EXPECT_GE(clegg.common_hypervolume, 0.99 * smc.common_hypervolume)
      << "SMC " << smc.common_hypervolume << ", SMC+Clegg " << clegg.common_hypervolume;
  for (const ControllerTuning& c : Two().controllers) {
    EXPECT_EQ(c.search.status, SearchStatus::kCompleted) << c.search.message;
    EXPECT_GE(c.front.size(), 20u);
    EXPECT_LE(c.search.queries, 500);
  }
}

TEST_F(CiStudy, OneAndTwoThreadsWriteIdenticalFrontsAndArchives) {
  Two();  // the files compared below
  One();
  for (const std::string f : {"front_SMC.csv", "front_SMC_Clegg.csv", "evaluations.csv"}) {
    const std::string a = ReadText(*dir_ / "one" / f), b = ReadText(*dir_ / "two" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, b) << f << " differs between 1 and 2 threads";
  }
  EXPECT_EQ(One().controllers[0].search.threads, 1);
  EXPECT_EQ(Two().controllers[0].search.threads, 2);
}

TEST_F(CiStudy, EveryEvaluationIsInEvaluationsCsvWithFeasibilityCheckedByTheToolkit) {
  Two();  // the files compared below
  std::ifstream in(*dir_ / "two" / "evaluations.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "controller,subproblem,lambda1,kD,delta,K_Cl,status,feasible,IAE,ISE,TVu,TVu_D,max_error,resets,ITAE,"
            "samples,stop_time,progress,exceeded:max_error<=0.2,message");
  // A metric added to the catalogue is a column after resets (ITAE moved these by one).
  const int progress = 17, exceeded_at = 18;
  long rows = 0, stopped = 0, exceeded = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    ASSERT_GE(f.size(), 19u) << line;
    const bool ok = f[6] == "ok";
    stopped += ok ? 0 : 1;
    // feasible = the run completed and max_error <= 0.2 (the recipe's constraint).
    EXPECT_EQ(f[7] == "1", ok && std::stod(f[12]) <= 0.2) << line;
    // The first sample above the bound, as a share of the run: recorded
    // exactly when max_error exceeds 0.2 (early stop on: the run ends there).
    const bool over = !f[exceeded_at].empty();
    exceeded += over ? 1 : 0;
    EXPECT_EQ(over, std::stod(f[12]) > 0.2) << line;
    if (f[6] == "constraint") {
      EXPECT_EQ(f[exceeded_at], f[progress]) << "stopped at the exceeding sample: " << line;
    }
  }
  long archived = 0, not_completed = 0, stopped_early = 0, exceeded_entries = 0;
  for (const ControllerTuning& c : Two().controllers) {
    archived += static_cast<long>(c.search.archive.size());
    not_completed += c.search.not_completed;
    stopped_early += c.search.stopped_early;
    exceeded_entries += c.search.exceeded;
  }
  EXPECT_EQ(rows, archived);
  EXPECT_EQ(stopped, not_completed + stopped_early);
  EXPECT_EQ(exceeded, exceeded_entries);
  EXPECT_GT(stopped_early, 0);
}

TEST_F(CiStudy, FrontPointsOnASearchBoundAreFlagged) {
  long flagged = 0;
  for (const ControllerTuning& c : Two().controllers) {
    for (const TunedPoint& p : c.front) {
      bool on = false;
      for (std::size_t g = 0; g < c.space.gains.size(); ++g) {
        const GainRange& r = c.space.gains[g];
        const double x = r.ToScaled(ClosedLoopProblemGain(p, r.name));
        on = on || x <= 1e-3 || x >= 1 - 1e-3;
      }
      EXPECT_EQ(on, !p.on_bound.empty());
      flagged += on ? 1 : 0;
    }
  }
  // The default bounds do limit this problem (e.g. kD at 0.1, delta at 2).
  EXPECT_GT(flagged, 0);
}

TEST_F(CiStudy, WritesTheResultFiles) {
  Two();  // the files compared below
  for (const std::string f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv", "summary.json", "report.md",
                              "report.html", "knee.yaml", "study.yaml", "recipe.yaml", "pareto.svg", "pareto.png"}) {
    EXPECT_TRUE(fs::exists(*dir_ / "two" / f)) << f;
  }
  const std::string report = ReadText(*dir_ / "two" / "report.md");
  EXPECT_NE(report.find("## Comparison of the fronts"), std::string::npos);
  EXPECT_NE(report.find("```yaml"), std::string::npos);
  // The configured gains name only what each type has: SMC has no K_Cl
  // (its CSV column holds 0), SMC+Clegg does.
  EXPECT_NE(report.find("| SMC | lambda1 28, kD 11.5, delta 0.8 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| SMC+Clegg | lambda1 28, kD 11.5, delta 0.8, K_Cl 0.5 |"), std::string::npos) << report;
  // report.html: the explorable fronts (report/front_explorer.h), one point
  // of the page's data per front point and per configured controller, its
  // gains as the CSV writes them (tests/report/front_explorer_test.cc clicks them).
  const std::string html = ReadText(*dir_ / "two" / "report.html");
  std::size_t points = 0, rows = 0;
  for (const auto& c : Two().controllers) points += c.front.size() + 1;
  for (std::size_t p = html.find("{\"x\":"); p != std::string::npos; p = html.find("{\"x\":", p + 1)) ++rows;
  EXPECT_EQ(rows, points);
  EXPECT_NE(html.find("<figure id=\"fronts\"><div class=\"cg-explorer\""), std::string::npos);
  const TunedPoint& first = Two().controllers[0].front[0];
  EXPECT_NE(html.find("\"r\":1,\"l\":\"SMC #1" + std::string(Two().controllers[0].knee &&
                                                             Two().controllers[0].knee->archive_index == first.archive_index
                                                         ? " (knee)"
                                                         : "") +
                      "\"" + std::string(Two().controllers[0].knee &&
                                         Two().controllers[0].knee->archive_index == first.archive_index
                                     ? ",\"k\":1"
                                     : "") +
                      ",\"g\":[\"" + ShortestRoundTrip(first.gains[0]) + "\""),
            std::string::npos);
  EXPECT_EQ(html.find("<img "), std::string::npos);  // nothing to load
  // Front CSVs read back to the fronts found.
  const auto front = ReadFrontCsv((*dir_ / "two" / "front_SMC.csv").string(), "IAE", "TVu");
  ASSERT_EQ(front.size(), Two().controllers[0].front.size());
  EXPECT_EQ(front[0][0], Two().controllers[0].front[0].objectives[0]);
}

TEST_F(CiStudy, KneeYamlIsAStudyThatSimulateRuns) {
  Two();  // the files compared below
  const Output o = RunCli("simulate " + (*dir_ / "two" / "knee.yaml").string() + " --json", *dir_);
  ASSERT_EQ(o.code, 0) << o.err;
  const json j = json::parse(o.out);
  ASSERT_EQ(j["runs"].size(), 4u);
  // The knee gains reproduce the front's numbers.
  const ControllerTuning& smc = Two().controllers[0];
  ASSERT_TRUE(smc.knee);
  EXPECT_EQ(j["runs"][2]["controller"], "SMC knee");
  EXPECT_NEAR(j["runs"][2]["IAE"].get<double>(), smc.knee->objectives[0], 1e-9 * smc.knee->objectives[0]);
  EXPECT_NEAR(j["runs"][2]["TVu"].get<double>(), smc.knee->objectives[1], 1e-9 * smc.knee->objectives[1]);
}

TEST_F(CiStudy, ResumeAfterAnInterruptionEndsWithTheSameFrontsWithoutRepeatingEvaluations) {
  Two();  // the files compared below
  const fs::path out = *dir_ / "resume";
  const Output cut = RunCli("tune " + kStudy + " --out " + out.string() + " --stop-after 180 --no-figure --json", *dir_);
  ASSERT_EQ(cut.code, 0) << cut.err;
  const json first = json::parse(cut.out);
  EXPECT_EQ(first["status"], "interrupted");
  long simulated_first = 0;
  for (const auto& c : first["controllers"]) simulated_first += c["simulated"].get<long>();
  EXPECT_EQ(simulated_first, 180);
  // A crash while appending tears the last row: chop its end off. The torn
  // row is not trusted, so one evaluation is made again.
  const fs::path csv = out / "evaluations.csv";
  fs::resize_file(csv, fs::file_size(csv) - 7);

  const Output rest = RunCli("tune " + kStudy + " --out " + out.string() + " --resume --no-figure --json", *dir_);
  ASSERT_EQ(rest.code, 0) << rest.err;
  const json second = json::parse(rest.out);
  EXPECT_EQ(second["status"], "completed");
  EXPECT_EQ(second["preloaded_evaluations"].get<long>(), 179);
  long total = 0, simulated = 0, replayed = 0;
  for (const auto& c : second["controllers"]) {
    total += c["evaluations"].get<long>();
    simulated += c["simulated"].get<long>();
    replayed += c["replayed"].get<long>();
  }
  EXPECT_EQ(replayed, 179);
  EXPECT_EQ(simulated + replayed, total);  // nothing else evaluated twice
  for (const std::string f : {"front_SMC.csv", "front_SMC_Clegg.csv", "evaluations.csv"})
    EXPECT_EQ(ReadText(out / f), ReadText(*dir_ / "two" / f)) << f;

  // Resuming a finished study replays everything and simulates nothing.
  const Output again = RunCli("tune " + kStudy + " --out " + out.string() + " --resume --no-figure --json", *dir_);
  ASSERT_EQ(again.code, 0) << again.err;
  for (const auto& c : json::parse(again.out)["controllers"]) EXPECT_EQ(c["simulated"].get<long>(), 0);
}

TEST_F(CiStudy, ResumeRefusesEvaluationsOfAnotherScenario) {
  Two();  // the files compared below
  const fs::path out = *dir_ / "other";
  fs::create_directories(out);
  fs::copy_file(*dir_ / "two" / "evaluations.csv", out / "evaluations.csv");
  std::string yaml = ReadText(*dir_ / "two" / "study.yaml");
  yaml.replace(yaml.find("duration: 10"), 12, "duration: 9");
  std::ofstream(out / "study.yaml") << yaml;
  TuneOptions options;
  options.out_dir = out.string();
  options.resume = true;
  try {
    RunTuningStudy(LoadTuningStudy(kStudy), options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume needs the same"), std::string::npos) << e.what();
  }
}

TEST_F(CiStudy, JsonHasSpecSevensKeys) {
  const json j = json::parse(TuningJson(Two()));
  EXPECT_EQ(j["study"], "pareto_ci");
  ASSERT_EQ(j["controllers"].size(), 2u);
  for (const auto& c : j["controllers"]) {
    EXPECT_TRUE(c["controller"].is_string());
    EXPECT_TRUE(c["hypervolume"].is_number());
    ASSERT_EQ(c["reference_point"].size(), 2u);
    ASSERT_GT(c["front"].size(), 0u);
    for (const char* k : {"lambda1", "kD", "delta", "K_Cl", "IAE", "TVu", "on_bound"})
      EXPECT_TRUE(c["front"][0].contains(k)) << k;
    EXPECT_TRUE(c["knee"].contains("lambda1"));
    EXPECT_TRUE(c["evaluations"].is_number_integer());
    EXPECT_TRUE(c["diverged"].is_number_integer());
    EXPECT_TRUE(c["normalisation"].contains("ideal"));
    EXPECT_TRUE(c["nlopt"]["results"].is_object());
  }
  EXPECT_TRUE(j["controllers"][0]["front"][0]["K_Cl"].is_null());  // SMC: no reset, no K_Cl
  ASSERT_EQ(j["common"]["reference_point"].size(), 2u);
  EXPECT_TRUE(j["common"]["hypervolume"]["SMC"].is_number());
  EXPECT_TRUE(j["common"]["hypervolume"]["SMC+Clegg"].is_number());
  EXPECT_TRUE(j["wall_ms"].is_number());
  // The same object is summary.json.
  const json summary = json::parse(ReadText(*dir_ / "two" / "summary.json"));
  EXPECT_EQ(summary["controllers"][1]["front"], j["controllers"][1]["front"]);
}

// The surrogate search on the real closed loop (the CI study's 10-s scenario,
// SMC+Clegg, 120 evaluations): 1 and 2 threads write byte-identical files,
// and an interrupted study resumed from its evaluations.csv writes them too.
TEST_F(CiStudy, TheSurrogateSearchIsIdenticalOnOneAndTwoThreadsAndAfterAResume) {
  const std::string src = CLEGGTUNE_SOURCE_DIR;
  const fs::path study = *dir_ / "surrogate.yaml";
  std::ofstream(study) << "name: surrogate_ci\nscenario: " << src << "/studies/paper.yaml\n"
                       << "simulation: {duration: 10}\n"
                       << "disturbances:\n  - {start: 5.0, end: 5.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                       << "tuning: {include: " << src << "/tuning/ci_small.yaml, front: {search: surrogate}, "
                       << "budget: {evaluations: 120}}\ntune: [SMC+Clegg]\n";
  auto run = [&](const std::string& name, int threads, long stop_after, bool resume) {
    TuneOptions options;
    options.out_dir = (*dir_ / name).string();
    options.threads = threads;
    options.draw_figure = false;
    options.stop_after = stop_after;
    options.resume = resume;
    return RunTuningStudy(LoadTuningStudy(study.string()), options);
  };
  const TuningStudyResult one = run("s1", 1, -1, false);
  EXPECT_EQ(one.controllers[0].search.status, SearchStatus::kCompleted);
  EXPECT_GT(one.controllers[0].search.surrogate_ms, 0.0);
  EXPECT_GT(one.controllers[0].front.size(), 10u);
  run("s2", 2, -1, false);
  const TuningStudyResult cut = run("s3", 2, 50, false);
  EXPECT_EQ(cut.status, SearchStatus::kInterrupted);
  const TuningStudyResult rest = run("s3", 2, -1, true);
  EXPECT_EQ(rest.controllers[0].search.simulations + rest.controllers[0].search.replayed,
            static_cast<long>(rest.controllers[0].search.archive.size()));
  EXPECT_EQ(rest.controllers[0].search.replayed, 50);
  for (const std::string f : {"front_SMC_Clegg.csv", "evaluations.csv"}) {
    const std::string a = ReadText(*dir_ / "s1" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, ReadText(*dir_ / "s2" / f)) << f << " differs between 1 and 2 threads";
    EXPECT_EQ(a, ReadText(*dir_ / "s3" / f)) << f << " differs after --resume";
  }
  const json summary = json::parse(ReadText(*dir_ / "s1" / "summary.json"));
  EXPECT_EQ(summary["controllers"][0]["search"], "surrogate");
}

}  // namespace
}  // namespace cleggtune::tuning
