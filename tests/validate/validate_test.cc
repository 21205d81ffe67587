// cleggtune validate (validate/validate.h) on recordings made here from
// `simulate`'s own logs (RunLogCsv: a `simulate --out` CSV is a validate
// CSV recording as it is, its columns are validate's defaults): the achieved
// metrics equal simulate's, a recording of exactly the model is inside its
// band, one of another plant is outside, and the CLI's exit codes, messages
// and outputs.
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/report/run_output.h"
#include "cleggtune/study/simulation_study.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/validate/validate.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadText;
using testing_util::RunCli;

constexpr const char* kModelB = "[0.2603100647459039, 0.2507550010375415, -0.0005110327386593449, 0.9965472456756024, "
                                "0.0006719776477073509, 1.0778201434291335]";
// B1, B2 x 1.2 (the outside truth).
constexpr const char* kOtherB = "[0.3123720776950847, 0.3009060012450498, -0.0005110327386593449, 0.9965472456756024, "
                                "0.0006719776477073509, 1.0778201434291335]";

// The task: the paper's square, SMC+Clegg, 4 s, no disturbance.
std::string Task() {
  return "simulation: {sample_time: 0.01, duration: 4, integrator: {method: erk}}\n"
         "disturbances: []\n"
         "controllers:\n"
         "  - {name: SMC+Clegg, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2, K_Cl: 3.5e-19, "
         "reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}\n";
}

void Write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

class ValidateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_util::FreshTestDirectory("cleggtune-validate");
    // An identified.yaml with a (small, diagonal) covariance of B.
    std::string cov = "  covariance:\n";
    const double var[6] = {1e-7, 1e-8, 6e-8, 1.6e-7, 5e-6, 5e-7};
    for (int i = 0; i < 6; ++i) {
      cov += "    - [";
      for (int j = 0; j < 6; ++j) cov += (j ? ", " : "") + std::string(i == j ? std::to_string(var[i]) : "0");
      cov += "]\n";
    }
    Write(dir_ / "identified.yaml", std::string("usable: true\nplant:\n  B: ") + kModelB +
                                        "\n  input_delay: 0\nidentification:\n  std: [0, 0, 0, 0, 0, 0]\n" + cov +
                                        "  measurement_noise: {u_std: 0.03, omega_std: 0.05}\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `simulate`'s log of the task on a plant (B, delay) as a CSV recording.
  SimulationResult Record(const std::string& B, double delay, const std::string& file) {
    const StudyConfig truth = ParseStudyConfig(
        "name: truth\nplant: {B: " + B + ", input_delay: " + std::to_string(delay) + "}\n" + Task(), "truth.yaml");
    SimulateOptions o;
    o.record_log = true;
    const SimulationResult r = RunSimulation(truth, o);
    Write(dir_ / file, RunLogCsv(r.runs[0]));
    return r;
  }

  fs::path Study(const std::string& name, const std::string& log, const std::string& extra = "") {
    const fs::path p = dir_ / (name + ".yaml");
    Write(p, "name: " + name + "\nplant: identified.yaml\n" + Task() + "band: {samples: 6}\nplots: false\n" + extra +
                 "logs:\n  - path: " + log + "\n");
    return p;
  }

  fs::path dir_;
};

TEST_F(ValidateTest, AchievedMetricsOfASimulateLogAreSimulates) {
  const SimulationResult sim = Record(kModelB, 0.0, "inside.csv");
  const ValidateResult r = RunValidate(LoadValidateStudy(Study("v", "inside.csv").string()));
  ASSERT_EQ(r.logs.size(), 1u);
  const LogValidation& l = r.logs[0];
  EXPECT_EQ(l.samples, sim.runs[0].samples);
  EXPECT_TRUE(l.recorded_reference);
  // The recording's stamps are the controller instants and its numbers read
  // back to the same doubles: no interpolation error at all, every metric
  // (TVu_D and resets from the UD_* and resets columns) equals simulate's.
  for (const MetricInfo& m : MetricCatalogue()) {
    EXPECT_EQ(l.achieved[m.id], sim.runs[0].metrics[m.id]) << m.name;
  }
}

TEST_F(ValidateTest, WithoutUDAndResetsTheLawReplayedOnTheRecordingRevealsThem) {
  const SimulationResult sim = Record(kModelB, 0.0, "inside.csv");
  // The U_D and resets columns renamed away: the recording does not carry them.
  const ValidateResult r = RunValidate(LoadValidateStudy(
      Study("v", "inside.csv\n    fields: {UD_u: a, UD_omega: b, UD_dth1: c, UD_dth2: d, UD_dth3: e, resets: f}")
          .string()));
  const LogValidation& l = r.logs[0];
  // The runtime's step on the recorded pose and joints is the simulation's
  // step: the same commands, hence the same U_D and resets.
  EXPECT_LE(l.replay_max_difference, 1e-12);
  EXPECT_EQ(l.achieved[Metric::kTVuD], sim.runs[0].metrics[Metric::kTVuD]);
  EXPECT_EQ(l.achieved[Metric::kResets], sim.runs[0].metrics[Metric::kResets]);
  EXPECT_TRUE(l.metrics[static_cast<std::size_t>(Metric::kTVuD)].replayed);
  EXPECT_TRUE(l.metrics[static_cast<std::size_t>(Metric::kResets)].replayed);
  EXPECT_FALSE(l.metrics[static_cast<std::size_t>(Metric::kIAE)].replayed);
}

TEST_F(ValidateTest, ARecordingOfExactlyTheModelIsInside) {
  Record(kModelB, 0.0, "inside.csv");
  const ValidateResult r = RunValidate(LoadValidateStudy(Study("v", "inside.csv").string()));
  EXPECT_TRUE(r.inside);
  for (const MetricVerdict& m : r.logs[0].metrics) {
    EXPECT_TRUE(m.recorded) << m.name;
    // The same run from the same initial state: achieved = predicted to the
    // solver's tolerance (here the same integration: equal).
    EXPECT_NEAR(m.achieved, m.predicted, 1e-9 * std::max(1.0, std::abs(m.predicted))) << m.name;
    EXPECT_EQ(m.verdict, Verdict::kInside) << m.name;
    EXPECT_LE(m.band[0], m.predicted) << m.name;
    EXPECT_GE(m.band[1], m.predicted) << m.name;
  }
  EXPECT_EQ(r.logs[0].band_members, 6);
  EXPECT_NE(r.band_source.find("covariance"), std::string::npos) << r.band_source;
}

TEST_F(ValidateTest, ARecordingOfAnotherPlantIsOutside) {
  Record(kOtherB, 0.06, "outside.csv");
  const ValidateResult r = RunValidate(LoadValidateStudy(Study("v", "outside.csv").string()));
  EXPECT_FALSE(r.inside);
  int worse = 0;
  for (const MetricVerdict& m : r.logs[0].metrics) worse += m.verdict == Verdict::kWorse;
  EXPECT_GE(worse, 3);
}

TEST_F(ValidateTest, AModelWithoutCovarianceGivesANoiseOnlyBand) {
  Record(kModelB, 0.0, "inside.csv");
  Write(dir_ / "plain.yaml", std::string("plant: {B: ") + kModelB + "}\n");
  const fs::path p = dir_ / "v.yaml";
  Write(p, "name: v\nplant: plain.yaml\n" + Task() + "band: {samples: 6, noise_seeds: 2}\nnoise: {position_std: 0}\n"
           "plots: false\nlogs: [inside.csv]\n");
  // (a logs[] item must be a map)
  EXPECT_THROW(LoadValidateStudy(p.string()), ConfigError);
  Write(p, "name: v\nplant: plain.yaml\n" + Task() + "band: {samples: 6, noise_seeds: 2}\nplots: false\n"
           "logs:\n  - path: inside.csv\n");
  const ValidateResult r = RunValidate(LoadValidateStudy(p.string()));
  EXPECT_FALSE(r.study.model.has_covariance);
  EXPECT_NE(r.band_source.find("noise only"), std::string::npos) << r.band_source;
  EXPECT_EQ(r.logs[0].band_members, 2);  // one plant (the model) under each noise seed
  EXPECT_TRUE(r.inside);
}

TEST_F(ValidateTest, RequireWithinBandExitCodesAndTheOutputs) {
  Record(kModelB, 0.0, "inside.csv");
  Record(kOtherB, 0.06, "outside.csv");
  const fs::path in = Study("vin", "inside.csv");
  const fs::path out = Study("vout", "outside.csv");
  auto files = [&] {
    std::set<std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) s.insert(fs::relative(e.path(), dir_).string());
    return s;
  };
  const std::set<std::string> before = files();
  const std::string cd = "cd '" + dir_.string() + "' && ";
  auto run = [&](const std::string& args) {
    return testing_util::RunCommand(cd + "'" + CLEGGTUNE_CLI + "' " + args, dir_);
  };
  auto a = run("validate vin.yaml --require-within-band");
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("inside the band"), std::string::npos) << a.out;
  auto b = run("validate vout.yaml");
  EXPECT_EQ(b.code, 0) << b.err;  // the verdict, not a failure
  EXPECT_NE(b.out.find("outside the band"), std::string::npos) << b.out;
  auto c = run("validate vout.yaml --require-within-band --json");
  EXPECT_EQ(c.code, 1) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["verdict"], "outside");
  EXPECT_EQ(j["logs"][0]["metrics"][0]["name"], "IAE");
  EXPECT_EQ(j["logs"][0]["metrics"][0]["verdict"], "worse");
  EXPECT_EQ(j["band"]["quantiles"][0], 0.05);
  // Nothing outside results/<name>/ was written (the stderr capture aside).
  std::set<std::string> after = files();
  for (const std::string& f : after) {
    if (before.count(f) || f == "stderr.txt") continue;
    EXPECT_TRUE(f.rfind("results", 0) == 0) << f;
  }
  for (const char* name : {"vin", "vout"}) {
    const fs::path res = dir_ / "results" / name;
    for (const char* f : {"report.md", "report.html", "summary.json", "config.yaml"})
      EXPECT_TRUE(fs::is_regular_file(res / f)) << res / f;
  }
  // config.yaml reads back as the same study.
  const ValidateStudy back = LoadValidateStudy((dir_ / "results/vin/config.yaml").string());
  EXPECT_EQ(back.controller.name, "SMC+Clegg");
  EXPECT_EQ(back.band.samples, 6);
  EXPECT_TRUE(back.model.has_covariance);
  EXPECT_EQ(fs::weakly_canonical(back.logs[0].path), fs::weakly_canonical(dir_ / "inside.csv"));
}

TEST_F(ValidateTest, BadInputNamesTheFileLineAndKeyAndExits2) {
  Record(kModelB, 0.0, "inside.csv");
  const fs::path p = Study("v", "inside.csv", "band: {sampels: 3}\n");
  // (the second `band:` is a duplicate key: write the typo alone)
  Write(p, "name: v\nplant: identified.yaml\n" + Task() + "band: {sampels: 3}\nlogs:\n  - path: inside.csv\n");
  auto o = RunCli("validate '" + p.string() + "' --out '" + (dir_ / "o").string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("v.yaml:7: band.sampels"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("did you mean 'samples'"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  // A column the recording does not have: named, with the file's columns.
  Write(p, "name: v\nplant: identified.yaml\n" + Task() + "logs:\n  - path: inside.csv\n    fields: {theta1: th1}\n");
  o = RunCli("validate '" + p.string() + "' --out '" + (dir_ / "o").string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("logs[0].fields.theta1: the recording has no column 'th1'; its columns: t, hd_x"),
            std::string::npos)
      << o.err;
  // An unknown controller name.
  Write(p, "name: v\nplant: identified.yaml\n" + Task() + "controller: SMC\nlogs:\n  - path: inside.csv\n");
  o = RunCli("validate '" + p.string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("v.yaml:7: controller"), std::string::npos) << o.err;
  // A top-level typo gets the study's "did you mean".
  Write(p, "name: v\nplant: identified.yaml\n" + Task() + "log:\n  - path: inside.csv\n");
  o = RunCli("validate '" + p.string() + "'", dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("did you mean 'logs'"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace cleggtune
