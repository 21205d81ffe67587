// The excite / identify study files and what identify writes: keys, error
// messages, result files, the identified.yaml -> study chain, and the
// committed example (data/platform.csv, results/identify_platform/).
#include "cleggtune/ident/ident_study.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/recipe.h"
#include "test_util/expect_contains.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::array<double, 6> kPaperB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("cleggtune-ident-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

std::string ErrorOfIdentify(const std::string& yaml) {
  try {
    ParseIdentifyStudy(yaml, "study.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IdentifyStudy, ReadsTheKeysOfSpecSection6) {
  const IdentifyStudy s = ParseIdentifyStudy(R"(
name: identify_platform
logs:
  - path: data/platform.csv          # relative to the study file
    columns: {t: time, u_ref: cmd_vel.linear.x, omega_ref: cmd_vel.angular.z,
              u: odom.twist.linear.x, omega: odom.twist.angular.z}
identification:
  initial: equation_error            # or a list of 6 values
  loss: huber                        # none | huber | cauchy
  loss_scale: 0.01
  validation_fraction: 0.3           # the last 30 % of each log
  input_hold: zoh                    # zoh | linear
)", "/some/dir/study.yaml");
  EXPECT_EQ(s.name, "identify_platform");
  ASSERT_EQ(s.logs.size(), 1u);
  EXPECT_EQ(s.logs[0].path, "/some/dir/data/platform.csv");
  ASSERT_NE(s.logs[0].Options<LogReadOptions>(), nullptr);
  EXPECT_EQ(s.logs[0].Options<LogReadOptions>()->columns.omega_ref, "cmd_vel.angular.z");
  EXPECT_EQ(s.logs[0].Options<LogReadOptions>()->columns.u, "odom.twist.linear.x");
  EXPECT_TRUE(s.options.initial_from_equation_error);
  EXPECT_EQ(s.options.loss, LossType::kHuber);
  ASSERT_TRUE(s.options.loss_scale.has_value());
  EXPECT_EQ(*s.options.loss_scale, 0.01);
  EXPECT_EQ(s.options.validation_fraction, 0.3);
  EXPECT_EQ(s.options.input_hold, InputHold::kZeroOrderHold);
}

TEST(IdentifyStudy, ReadsTheExtensionKeys) {
  const IdentifyStudy s = ParseIdentifyStudy(R"(
name: x
logs: [a.csv, {path: b.csv}]
identification:
  initial: [0.3, 0.3, 0, 1, 0, 1]
  loss: cauchy
  loss_scale: auto
  weights: [2, 3]
  input_hold: linear
  initial_state: measured
  bounds: {B3: {min: -0.1, max: 0}, B4: {min: none, max: 5}}
  fixed: [B5]
  derivative: {window: 15, order: 3}
  max_step: 0.001
  max_iterations: 7
  max_condition: 1.0e6
  reference_B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]
  fail_if_unidentifiable: true
plots: false
)", "s.yaml");
  EXPECT_EQ(s.logs.size(), 2u);
  EXPECT_FALSE(s.options.initial_from_equation_error);
  EXPECT_EQ(s.options.initial[0], 0.3);
  EXPECT_EQ(s.options.loss, LossType::kCauchy);
  EXPECT_FALSE(s.options.loss_scale.has_value());
  EXPECT_EQ((*s.options.weights)[1], 3.0);
  EXPECT_EQ(s.options.input_hold, InputHold::kLinear);
  EXPECT_FALSE(s.options.estimate_initial_state);
  EXPECT_EQ(s.options.lower[2], -0.1);
  EXPECT_EQ(s.options.upper[2], 0.0);
  EXPECT_LT(s.options.lower[3], -1e299);
  EXPECT_EQ(s.options.upper[3], 5.0);
  EXPECT_TRUE(s.options.fixed[4]);
  EXPECT_EQ(s.options.fixed_value[4], 0.0);  // from `initial`
  EXPECT_EQ(s.options.derivative.window, 15);
  EXPECT_EQ(s.options.max_iterations, 7);
  EXPECT_TRUE(s.reference_B.has_value());
  EXPECT_TRUE(s.fail_if_unidentifiable);
  EXPECT_FALSE(s.plots);
}

TEST(IdentifyStudy, BadKeysAndValuesNameFileLineAndKey) {
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  validation_fractoin: 0.2\n"),
                  "study.yaml:4: identification.validation_fractoin: unknown key (did you mean 'validation_fraction'?)");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification: {loss: hubber}\n"),
                  "did you mean 'huber'?");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  validation_fraction: 1.5\n"),
                  "study.yaml:4: identification.validation_fraction:");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  initial: [1, 2, 3]\n"),
                  "identification.initial");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  fixed: [B3]\n"),
                  "give values instead");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  bounds: {B1: {min: -1}}\n"),
                  "B1 divides eq. 9");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  fixed: {B7: 1}\n"),
                  "identification.fixed.B7: unknown key");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nidentification: {}\n"), "missing key 'logs'");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs:\n  - {path: a.csv, columns: {t: a, u: a}}\n"),
                  "two quantities map to the same column 'a'");
  EXPECT_CONTAINS(ErrorOfIdentify("name: x\nlogs: [a.csv]\nidentification:\n  initial: [0.3, 0.3, 0, -1, 0, 1]\n"),
                  "study.yaml:4: identification.initial[3]: B4 = -1 is outside its bounds");
}

TEST(ExciteStudy, ReadsKeysAndIncludesAnIdentifiedPlant) {
  TempDir dir;
  Write(dir.path() / "identified.yaml", "plant:\n  B: [0.3, 0.2, -0.01, 1.1, 0.02, 0.9]\nidentification: {}\n");
  Write(dir.path() / "excite.yaml", R"(
name: e
output: out/log.csv
columns: {t: time}
precision: 9
plant: identified.yaml
excitation:
  duration: 5
  sample_time: 0.02
  jitter: 0.005
  seed: 4
  initial_state: {u: 0.1, omega: 0.2}
  u_ref: {type: steps, amplitude: 0.2, period: 1}
  omega_ref: {type: multisine, frequencies: [0.1, 0.7]}
  substeps: 8
noise: {u_std: 0.001, omega_std: 0.002, seed: 9, outlier_fraction: 0.01, outlier_amplitude: 0.1}
)");
  const ExciteStudy s = LoadExciteStudy((dir.path() / "excite.yaml").string());
  EXPECT_EQ(s.excitation.B[3], 1.1);
  EXPECT_EQ(s.output, (dir.path() / "out/log.csv").lexically_normal().string());
  EXPECT_EQ(s.columns.t, "time");
  EXPECT_EQ(s.precision, 9);
  EXPECT_EQ(s.excitation.u_ref.type, SignalType::kSteps);
  EXPECT_EQ(s.excitation.omega_ref.frequencies.size(), 2u);
  EXPECT_EQ(s.excitation.jitter, 0.005);
  EXPECT_EQ(s.excitation.noise_seed, 9u);
  EXPECT_EQ(s.excitation.u0, 0.1);
  const ExcitationResult r = GenerateExcitation(s.excitation);
  const std::string csv = ExciteLogCsv(s, r);
  EXPECT_CONTAINS(csv, "# cleggtune");
  EXPECT_CONTAINS(csv, "B = [0.3, 0.2, -0.01, 1.1, 0.02, 0.9]");
  LogColumns c;
  c.t = "time";
  EXPECT_EQ(ParsePlatformLog(csv, "x", c).size(), 250u);
}

TEST(ExciteStudy, BadValuesNameTheirLine) {
  auto error = [](const std::string& yaml) {
    try {
      ParseExciteStudy(yaml, "e.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_CONTAINS(error("excitation:\n  sample_time: 0.01\n  jitter: 0.006\n"),
                  "e.yaml:3: excitation.jitter: must be < sample_time / 2");
  EXPECT_CONTAINS(error("excitation:\n  u_ref: {type: chirp}\n"), "excitation.u_ref.type");
  EXPECT_CONTAINS(error("excitation:\n  sample_time: 0.1\n  u_ref: {f_max: 6}\n"), "Nyquist");
  EXPECT_CONTAINS(error("noise: {omega_sdt: 1}\n"), "did you mean 'omega_std'?");
  EXPECT_CONTAINS(error("plant: {B: [0, 1, 1, 1, 1, 1]}\n"), "plant.B[0]");
}

TEST(IdentifyStudy, TheCommittedExampleLoadsAndItsLogIsSmall) {
  const std::string root = CLEGGTUNE_SOURCE_DIR;
  const ExciteStudy e = LoadExciteStudy(root + "/studies/excite_platform.yaml");
  const IdentifyStudy s = LoadIdentifyStudy(root + "/studies/identify_platform.yaml");
  EXPECT_EQ(fs::weakly_canonical(e.output), fs::weakly_canonical(root + "/data/platform.csv"));
  ASSERT_EQ(s.logs.size(), 1u);
  EXPECT_EQ(fs::weakly_canonical(s.logs[0].path), fs::weakly_canonical(root + "/data/platform.csv"));
  EXPECT_LT(fs::file_size(root + "/data/platform.csv"), 300u * 1024u);
  const std::vector<PlatformLog> logs = ReadStudyLogs(s);
  EXPECT_EQ(logs[0].size(), 3000u);
}

// The committed results are what the committed study gives (a golden file,
// compared with a tolerance far below the intervals).
TEST(IdentifyStudy, CommittedResultsMatchARerun) {
  const std::string root = CLEGGTUNE_SOURCE_DIR;
  const IdentifyStudy s = LoadIdentifyStudy(root + "/studies/identify_platform.yaml");
  const IdentificationResult r = RunIdentify(s, ReadStudyLogs(s)).identification;
  const json golden = json::parse(Slurp(root + "/results/identify_platform/summary.json"));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.B[i], golden["B"][i].get<double>(), 1e-6 * std::abs(r.B[i]) + 1e-9) << "B" << i + 1;
    EXPECT_NEAR(r.std_error[i], golden["std"][i].get<double>(), 1e-3 * r.std_error[i]) << "B" << i + 1;
    // The truth of the synthetic log lies inside the committed intervals.
    EXPECT_LE(golden["ci95"][i][0].get<double>(), kPaperB[i]);
    EXPECT_GE(golden["ci95"][i][1].get<double>(), kPaperB[i]);
  }
  EXPECT_NEAR(r.fit_u, golden["fit_percent"]["u"].get<double>(), 1e-6);
  const YAML::Node identified = YAML::LoadFile(root + "/results/identify_platform/identified.yaml");
  EXPECT_EQ(identified["plant"]["B"].size(), 6u);
  EXPECT_TRUE(fs::exists(root + "/results/identify_platform/fit.svg"));
  EXPECT_TRUE(fs::exists(root + "/results/identify_platform/fit.png"));
  EXPECT_TRUE(fs::exists(root + "/results/identify_platform/report.md"));
}

IdentifyStudy SmallStudy(const fs::path& dir, const ExcitationConfig& c) {
  ExciteStudy e;
  e.excitation = c;
  e.precision = 17;
  Write(dir / "log.csv", ExciteLogCsv(e, GenerateExcitation(c)));
  Write(dir / "study.yaml", "name: small\nlogs: [log.csv]\nidentification: {reference_B: [0.2604, 0.2509, "
                            "-4.99e-4, 0.9965, 0.00263, 1.0768]}\nplots: false\n");
  return LoadIdentifyStudy((dir / "study.yaml").string());
}

TEST(IdentifyResults, WritesEveryFileAndIdentifiedYamlFeedsAStudy) {
  TempDir dir;
  ExcitationConfig c;
  c.duration = 20;
  c.u_noise_std = c.omega_noise_std = 0.01;
  c.relative_noise = true;
  const IdentifyStudy s = SmallStudy(dir.path(), c);
  const std::vector<PlatformLog> logs = ReadStudyLogs(s);
  const IdentifyResult identify = RunIdentify(s, logs);
  const IdentificationResult& r = identify.identification;
  const fs::path out = dir.path() / "results";
  OutputDirectory results = OutputDirectory::Open(out.string(), "identify");
  const std::vector<std::string> notes = WriteIdentify(results, identify);
  for (const char* f : {"identified.yaml", "summary.json", "report.md", "config.yaml"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_FALSE(fs::exists(out / "fit.svg")) << "plots: false";

  const json j = json::parse(Slurp(out / "summary.json"));
  for (const char* key : {"study", "B", "std", "ci95", "identifiable", "fit_percent", "equation_error_B",
                          "termination", "wall_ms", "correlation", "iterations", "cost", "parameters"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["study"], "small");
  EXPECT_EQ(j["B"].size(), 6u);
  EXPECT_EQ(j["ci95"][0].size(), 2u);
  EXPECT_EQ(j["correlation"][0][0].get<double>(), 1.0);
  EXPECT_TRUE(j["fit_percent"]["u"].is_number());
  EXPECT_EQ(j["termination"], "CONVERGENCE");
  EXPECT_EQ(j["parameters"][3]["reference"].get<double>(), 0.9965);

  // A study that takes its plant from identified.yaml simulates the identified platform.
  Write(dir.path() / "tune.yaml", "name: on_identified\nplant: results/identified.yaml\n");
  const StudyConfig study = LoadStudyConfig((dir.path() / "tune.yaml").string());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(study.scenario.plant.B[i], r.B[i]) << "B" << i + 1;

  // config.yaml reads back (log paths relative to it) to the same study.
  const IdentifyStudy again = LoadIdentifyStudy((out / "config.yaml").string());
  EXPECT_EQ(fs::weakly_canonical(again.logs[0].path), fs::weakly_canonical(s.logs[0].path));
  EXPECT_EQ(again.options.max_step, s.options.max_step);
  EXPECT_EQ(again.options.lower, s.options.lower);
  EXPECT_EQ(again.reference_B, s.reference_B);

  const std::string report = Slurp(out / "report.md");
  EXPECT_CONTAINS(report, "| B1 |");
  EXPECT_CONTAINS(report, "95 % interval");
}

TEST(IdentifyResults, UnidentifiableParametersGetNullIntervalsOrFailTheStudy) {
  TempDir dir;
  ExcitationConfig c;
  c.duration = 10;
  c.omega_ref.type = SignalType::kConstant;  // never turns
  IdentifyStudy s = SmallStudy(dir.path(), c);
  const std::vector<PlatformLog> logs = ReadStudyLogs(s);
  const IdentificationResult r = RunIdentify(s, logs).identification;
  const json j = json::parse(IdentifySummaryJson(s, r));
  for (int i : {1, 2, 4, 5}) {
    EXPECT_FALSE(j["identifiable"][i].get<bool>()) << i;
    EXPECT_TRUE(j["ci95"][i].is_null()) << i;
    EXPECT_TRUE(j["std"][i].is_null()) << i;
  }
  EXPECT_TRUE(j["identifiable"][0].get<bool>());
  EXPECT_EQ(j["not_identifiable"], json({"B2", "B3", "B5", "B6"}));
  EXPECT_CONTAINS(IdentifyReport(s, r, ""), "**Not identifiable from these logs:** B2, B3, B5, B6");
  EXPECT_CONTAINS(IdentifiedYaml(s, r), "# WARNING: not identifiable from the logs: B2, B3, B5, B6");

  s.fail_if_unidentifiable = true;
  try {
    RunIdentify(s, logs);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "identification.fail_if_unidentifiable: not identifiable from these logs: B2, B3, B5, B6");
  }
}

// The covariance of B that identified.yaml now carries (a robust recipe's
// plant_uncertainty.from reads it): its diagonal is the squared standard
// errors, it is symmetric, its correlations are the summary's, and a
// recipe reads the mean and covariance back to the same bits.
TEST(IdentifyResults, IdentifiedYamlHoldsTheFullCovarianceThatARobustRecipeReads) {
  TempDir dir;
  ExcitationConfig c;
  c.duration = 20;
  c.u_noise_std = c.omega_noise_std = 0.01;
  c.relative_noise = true;
  const IdentifyStudy s = SmallStudy(dir.path(), c);
  const IdentificationResult r = RunIdentify(s, ReadStudyLogs(s)).identification;
  ASSERT_TRUE(r.covariance_ok);
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(r.identifiable[i]) << i;
    EXPECT_NEAR(r.covariance[i][i], r.std_error[i] * r.std_error[i], 1e-12 * r.covariance[i][i]) << i;
    for (int j = 0; j < 6; ++j) {
      EXPECT_EQ(r.covariance[i][j], r.covariance[j][i]) << i << "," << j;
      EXPECT_NEAR(r.covariance[i][j] / (r.std_error[i] * r.std_error[j]), r.correlation[i][j], 1e-9) << i << "," << j;
    }
  }
  Write(dir.path() / "identified.yaml", IdentifiedYaml(s, r));
  const YAML::Node y = YAML::LoadFile((dir.path() / "identified.yaml").string());
  // The input delay is estimated by default: the covariance is 7 x 7.
  ASSERT_TRUE(r.input_delay.estimated && r.input_delay.covariance_ok);
  ASSERT_EQ(y["identification"]["covariance"].size(), 7u);
  EXPECT_EQ(y["plant"]["input_delay"].as<double>(), r.input_delay.value);
  const json j = json::parse(IdentifySummaryJson(s, r));
  EXPECT_EQ(j["covariance"]["matrix"][2][3].get<double>(), r.covariance[2][3]);
  EXPECT_EQ(j["covariance"]["matrix"][6][6].get<double>(), r.input_delay.variance);

  Write(dir.path() / "recipe.yaml", "robust: {plant_uncertainty: {from: identified.yaml}}\n");
  const tuning::TuningRecipe recipe = tuning::LoadTuningRecipe((dir.path() / "recipe.yaml").string());
  ASSERT_TRUE(recipe.robust);
  const tuning::PlantUncertainty& u = recipe.robust->plant_uncertainty;
  ASSERT_TRUE(u.mean && u.covariance);
  EXPECT_FALSE(u.from) << "the recipe holds the mean and covariance themselves";
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ((*u.mean)[i], r.B[i]);
    for (int k = 0; k < 6; ++k) EXPECT_EQ((*u.covariance)[6 * i + k], r.covariance[i][k]);
  }
  ASSERT_TRUE(u.input_delay_mean && u.input_delay_covariance);
  EXPECT_EQ(*u.input_delay_mean, r.input_delay.value);
  for (int i = 0; i < 6; ++i) EXPECT_EQ((*u.input_delay_covariance)[i], r.input_delay.covariance_B[i]);
  EXPECT_EQ((*u.input_delay_covariance)[6], r.input_delay.variance);
  EXPECT_NE(u.source.find("identified.yaml"), std::string::npos);
}

TEST(IdentifyResults, ParametersThatAreNotIdentifiableGetZeroCovarianceRowsAndANote) {
  TempDir dir;
  ExcitationConfig c;
  c.duration = 10;
  c.omega_ref.type = SignalType::kConstant;  // never turns: B2, B3, B5, B6 not identifiable
  const IdentifyStudy s = SmallStudy(dir.path(), c);
  const IdentificationResult r = RunIdentify(s, ReadStudyLogs(s)).identification;
  for (int i : {1, 2, 4, 5})
    for (int k = 0; k < 6; ++k) EXPECT_EQ(r.covariance[i][k], 0.0) << i << "," << k;
  EXPECT_GT(r.covariance[0][0], 0.0);
  const std::string yaml = IdentifiedYaml(s, r);
  // A fit that marks itself unusable (half the parameters unidentifiable)
  // writes no covariance at all (its intervals mean nothing).
  if (r.usable) EXPECT_CONTAINS(yaml, "parameters that are not identifiable (the data say nothing about them) are zero");
  else EXPECT_CONTAINS(yaml, "covariance: null  # not determined: the fit is not usable");
  // A robust recipe says that they keep their identified values.
  Write(dir.path() / "identified.yaml", yaml);
  Write(dir.path() / "recipe.yaml", "robust: {plant_uncertainty: {from: identified.yaml}}\n");
  try {
    const tuning::TuningRecipe recipe = tuning::LoadTuningRecipe((dir.path() / "recipe.yaml").string());
    ASSERT_TRUE(recipe.robust);
    ASSERT_EQ(recipe.robust->plant_uncertainty.notes.size(), 1u);
    EXPECT_CONTAINS(recipe.robust->plant_uncertainty.notes[0], "B2, B3, B5, B6 not identifiable");
  } catch (const ConfigError& e) {
    // The fit may mark itself unusable (half the parameters unidentifiable):
    // then the recipe refuses the file, with the reason.
    EXPECT_CONTAINS(e.what(), "usable: false");
  }
}

TEST(IdentifyResults, TooFewSamplesIsAConfigErrorOfTheStudy) {
  TempDir dir;
  Write(dir.path() / "tiny.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,1,1,0,0\n0.02,1,1,0.1,0.1\n");
  Write(dir.path() / "s.yaml", "name: s\nlogs: [tiny.csv]\n");
  IdentifyStudy s = LoadIdentifyStudy((dir.path() / "s.yaml").string());
  try {
    RunIdentify(s, ReadStudyLogs(s));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "s.yaml: logs: fewer samples than parameters: the estimation data have 2 samples");
    EXPECT_CONTAINS(e.what(), "for 8 free parameters");
  }
  s.options.validation_fraction = 0.0;
  try {
    RunIdentify(s, ReadStudyLogs(s));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "fewer samples than parameters: the estimation data have 3 samples");
  }
}

}  // namespace
}  // namespace cleggtune
