// The excite and identify study files' one declaration: what `cleggtune
// keys` lists, and that the written studies read back to the same study.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "cleggtune/ident/ident_study.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

std::map<std::string, KeyDoc> ByPath(const std::vector<KeyDoc>& rows) {
  std::map<std::string, KeyDoc> out;
  for (const KeyDoc& r : rows) {
    EXPECT_FALSE(out.count(r.path)) << "listed twice: " << r.path;
    out[r.path] = r;
  }
  return out;
}

std::vector<std::string> Paths(const std::vector<KeyDoc>& rows) {
  std::vector<std::string> out;
  for (const KeyDoc& r : rows) out.push_back(r.path);
  return out;
}

TEST(IdentifyKeysDoc, ListsEveryKeyOnceWithTypeAndDoc) {
  const std::vector<KeyDoc> rows = IdentifyKeysDoc();
  const std::vector<std::string> expected = {
      "name", "logs", "logs[].path", "logs[].columns", "logs[].columns.t", "logs[].columns.u_ref",
      "logs[].columns.omega_ref", "logs[].columns.u", "logs[].columns.omega", "logs[].columns.t_command",
      "logs[].time_unit", "logs[].topics", "logs[].topics.command", "logs[].topics.odometry", "logs[].fields",
      "logs[].fields.u_ref", "logs[].fields.omega_ref", "logs[].fields.u", "logs[].fields.omega", "logs[].stamps",
      "logs[].window", "identification", "identification.initial", "identification.loss",
      "identification.loss_scale", "identification.weights", "identification.validation_fraction",
      "identification.input_hold", "identification.initial_state", "identification.bounds",
      "identification.bounds.B1", "identification.bounds.B1.min", "identification.bounds.B1.max",
      "identification.bounds.B2", "identification.bounds.B2.min", "identification.bounds.B2.max",
      "identification.bounds.B3", "identification.bounds.B3.min", "identification.bounds.B3.max",
      "identification.bounds.B4", "identification.bounds.B4.min", "identification.bounds.B4.max",
      "identification.bounds.B5", "identification.bounds.B5.min", "identification.bounds.B5.max",
      "identification.bounds.B6", "identification.bounds.B6.min", "identification.bounds.B6.max",
      "identification.fixed", "identification.fixed.B1", "identification.fixed.B2", "identification.fixed.B3",
      "identification.fixed.B4", "identification.fixed.B5", "identification.fixed.B6",
      "identification.derivative", "identification.derivative.window", "identification.derivative.order",
      "identification.max_step", "identification.max_iterations", "identification.function_tolerance",
      "identification.gradient_tolerance", "identification.parameter_tolerance", "identification.max_condition",
      "identification.reference_B", "identification.fail_if_unidentifiable", "identification.min_fit_percent",
      "identification.residual_max_lag", "identification.accept_correlated_residuals",
      "identification.input_delay", "identification.input_delay_bounds", "identification.input_delay_step", "plots"};
  EXPECT_EQ(Paths(rows), expected);
  for (const KeyDoc& r : rows) {
    EXPECT_FALSE(r.type.empty()) << r.path;
    EXPECT_FALSE(r.doc.empty()) << r.path;
  }
  const auto k = ByPath(rows);
  EXPECT_EQ(k.at("identification.initial").default_value, "equation_error");
  EXPECT_EQ(k.at("identification.loss").allowed, "none | huber | cauchy");
  EXPECT_EQ(k.at("identification.loss_scale").default_value, "auto");
  EXPECT_EQ(k.at("identification.loss_scale").allowed, "> 0");
  EXPECT_EQ(k.at("identification.weights").default_value, "auto");
  EXPECT_EQ(k.at("identification.validation_fraction").default_value, "0.3");
  EXPECT_EQ(k.at("identification.validation_fraction").allowed, "in [0, 0.9]");
  EXPECT_EQ(k.at("identification.input_hold").allowed, "zoh | linear");
  EXPECT_EQ(k.at("identification.initial_state").allowed, "estimate | measured");
  EXPECT_EQ(k.at("identification.bounds.B1.min").default_value, "1.0e-06");
  EXPECT_EQ(k.at("identification.bounds.B3.min").default_value, "none");
  EXPECT_EQ(k.at("identification.bounds.B4.max").default_value, "none");
  EXPECT_EQ(k.at("identification.derivative.order").allowed, "in [1, 6]");
  EXPECT_EQ(k.at("identification.max_step").unit, "s");
  EXPECT_EQ(k.at("identification.max_step").default_value, "0.0025");
  EXPECT_EQ(k.at("identification.max_iterations").type, "integer");
  EXPECT_EQ(k.at("identification.max_condition").allowed, "> 1");
  EXPECT_EQ(k.at("identification.min_fit_percent").allowed, "<= 100");
  EXPECT_EQ(k.at("identification.reference_B").type, "list of 6 numbers or null");
  EXPECT_EQ(k.at("logs[].time_unit").allowed, "auto | s | ms | us | ns");
  EXPECT_EQ(k.at("logs[].stamps").allowed, "auto | header | receive");
  EXPECT_EQ(k.at("logs[].topics.command").default_value, "\"/cmd_vel\"");
  EXPECT_EQ(k.at("logs[].columns.u_ref").default_value, "u_ref");
  EXPECT_EQ(k.at("logs[].window").unit, "s");
  EXPECT_EQ(k.at("plots").default_value, "true");
}

TEST(ExciteKeysDoc, ListsEveryKeyOnceWithTypeAndDoc) {
  const std::vector<KeyDoc> rows = ExciteKeysDoc();
  std::vector<std::string> expected = {"name", "output", "columns", "columns.t", "columns.u_ref",
                                       "columns.omega_ref", "columns.u", "columns.omega", "precision", "plant",
                                       "plant.B", "excitation", "excitation.duration", "excitation.sample_time",
                                       "excitation.jitter", "excitation.seed", "excitation.initial_state",
                                       "excitation.initial_state.u", "excitation.initial_state.omega"};
  for (const char* signal : {"u_ref", "omega_ref"}) {
    const std::string p = std::string("excitation.") + signal;
    expected.push_back(p);
    for (const char* key : {"type", "amplitude", "offset", "period", "prbs_order", "frequencies", "f_min", "f_max",
                            "components"})
      expected.push_back(p + "." + key);
  }
  for (const char* key : {"excitation.substeps", "noise", "noise.u_std", "noise.omega_std", "noise.relative",
                          "noise.outlier_fraction", "noise.outlier_amplitude", "noise.seed"})
    expected.push_back(key);
  EXPECT_EQ(Paths(rows), expected);
  for (const KeyDoc& r : rows) {
    EXPECT_FALSE(r.type.empty()) << r.path;
    EXPECT_FALSE(r.doc.empty()) << r.path;
  }
  const auto k = ByPath(rows);
  EXPECT_EQ(k.at("output").default_value, "results/<name>/excitation.csv");
  EXPECT_EQ(k.at("plant.B").default_value, "[0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768]");
  EXPECT_EQ(k.at("excitation.duration").default_value, "60");
  EXPECT_EQ(k.at("excitation.duration").unit, "s");
  EXPECT_EQ(k.at("excitation.u_ref.type").default_value, "multisine");
  EXPECT_EQ(k.at("excitation.omega_ref.type").default_value, "prbs");  // DefaultOmegaExcitation
  EXPECT_EQ(k.at("excitation.omega_ref.amplitude").default_value, "0.8");
  EXPECT_EQ(k.at("excitation.u_ref.type").allowed, "constant | steps | prbs | multisine");
  EXPECT_EQ(k.at("excitation.u_ref.period").allowed, ">= excitation.sample_time (0.01)");
  EXPECT_EQ(k.at("noise.outlier_fraction").allowed, "in [0, 0.5]");
  EXPECT_EQ(k.at("precision").allowed, "in [3, 17]");
}

class StudyRoundTrip : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-ident-keys");
    fs::create_directories(dir_ / "out");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void ExpectSameLogs(const IdentifyStudy& a, const IdentifyStudy& b) {
  ASSERT_EQ(a.logs.size(), b.logs.size());
  for (std::size_t l = 0; l < a.logs.size(); ++l) {
    const LogSource &x = a.logs[l], &y = b.logs[l];
    EXPECT_EQ(x.path, y.path);
    EXPECT_EQ(x.key, y.key);
    EXPECT_EQ(x.type, y.type);
    ASSERT_EQ(x.options.index(), y.options.index());
    if (const LogReadOptions* c = x.Options<LogReadOptions>()) {
      const LogReadOptions* d = y.Options<LogReadOptions>();
      EXPECT_EQ(c->columns.t, d->columns.t);
      EXPECT_EQ(c->columns.u_ref, d->columns.u_ref);
      EXPECT_EQ(c->columns.omega_ref, d->columns.omega_ref);
      EXPECT_EQ(c->columns.u, d->columns.u);
      EXPECT_EQ(c->columns.omega, d->columns.omega);
      EXPECT_EQ(c->columns.t_command, d->columns.t_command);
      EXPECT_EQ(c->time_unit, d->time_unit);
    }
    if (const BagLogOptions* c = x.Options<BagLogOptions>()) {
      const BagLogOptions* d = y.Options<BagLogOptions>();
      EXPECT_EQ(c->command_topic, d->command_topic);
      EXPECT_EQ(c->odometry_topic, d->odometry_topic);
      EXPECT_EQ(c->fields, d->fields);
      EXPECT_EQ(c->stamps, d->stamps);
    }
    EXPECT_EQ(x.window, y.window);
  }
}

TEST_F(StudyRoundTrip, AnIdentifyStudyWritesWhatItReads) {
  const std::string bags = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";
  const std::string text = "name: round trip\nlogs:\n  - a.csv\n"
                           "  - {path: b.csv, columns: {t: time, t_command: tc, u: 'odom u'}, time_unit: ms, "
                           "window: [0.5, 7.25]}\n"
                           "  - path: " + bags + "long_zstd.mcap\n"
                           "    topics: {command: /cmd, odometry: /odometry}\n"
                           "    fields: {omega: twist.angular.z}\n"
                           "    stamps: receive\n"
                           "    window: [0, 12]\n"
                           "identification:\n"
                           "  initial: [0.3, 0.3, -0.001, 1, 0.01, 1]\n"
                           "  loss: cauchy\n"
                           "  loss_scale: 0.02\n"
                           "  weights: [50, 20]\n"
                           "  validation_fraction: 0.25\n"
                           "  input_hold: linear\n"
                           "  initial_state: measured\n"
                           "  bounds: {B3: {min: -0.1, max: 0.1}, B4: {min: none, max: 5}}\n"
                           "  fixed: {B5: 0.0125}\n"
                           "  derivative: {window: 15, order: 3}\n"
                           "  max_step: 0.001\n"
                           "  max_iterations: 70\n"
                           "  max_condition: 1.0e6\n"
                           "  reference_B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]\n"
                           "  fail_if_unidentifiable: true\n"
                           "  min_fit_percent: 80\n"
                           "  residual_max_lag: 30\n"
                           "plots: false\n";
  const IdentifyStudy s = ParseIdentifyStudy(text, (dir_ / "study.yaml").string());
  ASSERT_EQ(s.logs.size(), 3u);
  EXPECT_EQ(s.logs[0].type->name, "csv");  // (a.csv does not exist: read as CSV, which says so)
  EXPECT_EQ(s.logs[2].type->name, "mcap");
  ASSERT_NE(s.logs[2].Options<BagLogOptions>(), nullptr);
  EXPECT_EQ(s.logs[2].Options<BagLogOptions>()->fields[3], "twist.angular.z");
  ASSERT_NE(s.logs[1].Options<LogReadOptions>(), nullptr);
  EXPECT_EQ(s.logs[1].Options<LogReadOptions>()->columns.u, "odom u");

  const std::string written = IdentifyStudyYaml(s, (dir_ / "out").string());
  const IdentifyStudy back = ParseIdentifyStudy(written, (dir_ / "out" / "config.yaml").string());
  EXPECT_EQ(back.name, s.name);
  ExpectSameLogs(back, s);
  const IdentificationOptions &a = back.options, &b = s.options;
  EXPECT_EQ(a.initial_from_equation_error, b.initial_from_equation_error);
  EXPECT_EQ(a.initial, b.initial);
  EXPECT_EQ(a.loss, b.loss);
  EXPECT_EQ(a.loss_scale, b.loss_scale);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.validation_fraction, b.validation_fraction);
  EXPECT_EQ(a.input_hold, b.input_hold);
  EXPECT_EQ(a.estimate_initial_state, b.estimate_initial_state);
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_EQ(a.fixed, b.fixed);
  EXPECT_EQ(a.fixed_value, b.fixed_value);
  EXPECT_EQ(a.derivative.window, b.derivative.window);
  EXPECT_EQ(a.derivative.order, b.derivative.order);
  EXPECT_EQ(a.max_step, b.max_step);
  EXPECT_EQ(a.max_iterations, b.max_iterations);
  EXPECT_EQ(a.function_tolerance, b.function_tolerance);
  EXPECT_EQ(a.gradient_tolerance, b.gradient_tolerance);
  EXPECT_EQ(a.parameter_tolerance, b.parameter_tolerance);
  EXPECT_EQ(a.max_condition, b.max_condition);
  EXPECT_EQ(a.min_fit_percent, b.min_fit_percent);
  EXPECT_EQ(a.residual_max_lag, b.residual_max_lag);
  EXPECT_EQ(back.reference_B, s.reference_B);
  EXPECT_EQ(back.fail_if_unidentifiable, s.fail_if_unidentifiable);
  EXPECT_EQ(back.plots, s.plots);
  // A fixed point: what is read back writes the same text.
  EXPECT_EQ(IdentifyStudyYaml(back, (dir_ / "out").string()), written);
  // The special forms as written.
  EXPECT_NE(written.find("  - path: \"../b.csv\"\n    columns: {t: time, u_ref: u_ref, omega_ref: omega_ref, u: \"odom u\", "
                         "omega: omega, t_command: tc}\n    time_unit: ms\n    window: [0.5, 7.25]  # s\n"),
            std::string::npos)
      << written;
  EXPECT_NE(written.find("    fields: {omega: twist.angular.z}\n    stamps: receive\n"), std::string::npos) << written;
  EXPECT_NE(written.find("    B4: {min: none, max: 5}\n"), std::string::npos) << written;
  EXPECT_NE(written.find("  fixed: {B5: 0.0125}\n"), std::string::npos) << written;
  EXPECT_NE(written.find("  loss_scale: 0.02  # m/s, rad/s\n  weights: [50, 20]\n"), std::string::npos) << written;
}

TEST_F(StudyRoundTrip, DefaultsWriteTheirWords) {
  const IdentifyStudy s = ParseIdentifyStudy("name: d\nlogs: [a.csv]\n", (dir_ / "study.yaml").string());
  const std::string written = IdentifyStudyYaml(s, dir_.string());
  for (const char* line : {"\n  initial: equation_error\n", "\n  loss_scale: auto  # m/s, rad/s\n", "\n  weights: auto\n",
                           "\n    B3: {min: none, max: none}\n", "\n    B1: {min: 1.0e-06, max: none}\n"})
    EXPECT_NE(written.find(line), std::string::npos) << line << " in\n" << written;
  EXPECT_EQ(written.find("fixed"), std::string::npos) << "nothing fixed, nothing written";
  EXPECT_EQ(written.find("reference_B"), std::string::npos);
  const IdentifyStudy back = ParseIdentifyStudy(written, (dir_ / "config.yaml").string());
  EXPECT_TRUE(back.options.initial_from_equation_error);
  EXPECT_FALSE(back.options.loss_scale.has_value());
  EXPECT_FALSE(back.options.weights.has_value());
  EXPECT_EQ(back.options.lower, s.options.lower);
  EXPECT_EQ(back.options.upper, s.options.upper);
}

TEST_F(StudyRoundTrip, AnExciteStudyWritesWhatItReads) {
  const std::string text = R"(
name: e
output: data/log.csv
columns: {t: time, u: odom.u}
precision: 9
plant: {B: [0.3, 0.2, -0.01, 1.1, 0.02, 0.9], l1: 0.4}
excitation:
  duration: 5
  sample_time: 0.02
  jitter: 0.005
  seed: 4
  initial_state: {u: 0.1, omega: 0.2}
  u_ref: {type: steps, amplitude: 0.2, offset: 0.1, period: 1}
  omega_ref: {type: multisine, frequencies: [0.1, 0.7], components: 3}
  substeps: 8
noise: {u_std: 0.001, omega_std: 0.002, relative: true, seed: 9, outlier_fraction: 0.01, outlier_amplitude: 0.1}
)";
  const ExciteStudy s = ParseExciteStudy(text, (dir_ / "excite.yaml").string());
  const std::string written = ExciteStudyYaml(s, (dir_ / "out").string());
  EXPECT_NE(written.find("\noutput: \"../data/log.csv\"\n"), std::string::npos) << written;
  const ExciteStudy back = ParseExciteStudy(written, (dir_ / "out" / "excite.yaml").string());
  EXPECT_EQ(back.name, s.name);
  EXPECT_EQ(back.output, s.output);
  EXPECT_EQ(back.columns.t, "time");
  EXPECT_EQ(back.columns.u, "odom.u");
  EXPECT_EQ(back.precision, 9);
  const ExcitationConfig &a = back.excitation, &b = s.excitation;
  EXPECT_EQ(a.B, b.B);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.sample_time, b.sample_time);
  EXPECT_EQ(a.jitter, b.jitter);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.u0, 0.1);
  EXPECT_EQ(a.omega0, 0.2);
  EXPECT_EQ(a.substeps, 8);
  // The keys each signal's type uses are written; the rest read back as defaults.
  EXPECT_NE(written.find("\n  u_ref: {type: steps, amplitude: 0.2, offset: 0.1, period: 1}\n"), std::string::npos)
      << written;
  EXPECT_NE(written.find("\n  omega_ref: {type: multisine, amplitude: 0.8, offset: 0, frequencies: [0.1, 0.7]}\n"),
            std::string::npos)
      << written;
  for (const auto& [x, y] : {std::pair{&a.u_ref, &b.u_ref}, std::pair{&a.omega_ref, &b.omega_ref}}) {
    EXPECT_EQ(x->type, y->type);
    EXPECT_EQ(x->amplitude, y->amplitude);
    EXPECT_EQ(x->offset, y->offset);
    EXPECT_EQ(x->frequencies, y->frequencies);
  }
  EXPECT_EQ(a.u_ref.period, b.u_ref.period);
  EXPECT_EQ(a.u_noise_std, b.u_noise_std);
  EXPECT_EQ(a.omega_noise_std, b.omega_noise_std);
  EXPECT_EQ(a.relative_noise, b.relative_noise);
  EXPECT_EQ(a.outlier_fraction, b.outlier_fraction);
  EXPECT_EQ(a.outlier_amplitude, b.outlier_amplitude);
  EXPECT_EQ(a.noise_seed, b.noise_seed);
  EXPECT_EQ(ExciteStudyYaml(back, (dir_ / "out").string()), written);
  // The same log from the written study.
  const ExcitationResult from_written = GenerateExcitation(a), from_study = GenerateExcitation(b);
  EXPECT_EQ(from_written.log.t, from_study.log.t);
  EXPECT_EQ(from_written.log.command.u_ref, from_study.log.command.u_ref);
  EXPECT_EQ(from_written.log.command.omega_ref, from_study.log.command.omega_ref);
  EXPECT_EQ(from_written.log.u, from_study.log.u);
  EXPECT_EQ(from_written.log.omega, from_study.log.omega);
}

// A long sample time puts the default f_max (2 Hz) above the Nyquist
// frequency: fine for PRBS signals, which do not use it, also when the
// study is written and read again.
TEST_F(StudyRoundTrip, UnusedSignalKeysAreNotWritten) {
  const ExciteStudy s = ParseExciteStudy(
      "excitation:\n  sample_time: 0.5\n  duration: 100\n  u_ref: {type: prbs, period: 1}\n"
      "  omega_ref: {type: constant, offset: 0.2}\n",
      (dir_ / "excite.yaml").string());
  const std::string written = ExciteStudyYaml(s, dir_.string());
  EXPECT_NE(written.find("\n  u_ref: {type: prbs, amplitude: 0.3, offset: 0, period: 1, prbs_order: 10}\n"),
            std::string::npos)
      << written;
  EXPECT_NE(written.find("\n  omega_ref: {type: constant, offset: 0.2}\n"), std::string::npos) << written;
  const ExciteStudy back = ParseExciteStudy(written, (dir_ / "again.yaml").string());
  EXPECT_EQ(GenerateExcitation(back.excitation).log.command.u_ref, GenerateExcitation(s.excitation).log.command.u_ref);
}

}  // namespace
}  // namespace cleggtune
