// The YAML study config (SPEC §5, §7), the strict reader under it and atomic
// writes. Error tests check the exact file, line and dotted key of the
// ConfigError, since pointing the user at the right place is the point.
#include "cleggtune/study/study_config.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

const std::string kSourceDir = CLEGGTUNE_SOURCE_DIR;

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

::testing::AssertionResult LacksText(const std::string& text, const std::string& part) {
  if (text.find(part) == std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' contains '" << part << "'";
}

// The ConfigError thrown by `load` (a failed expectation when none is).
ConfigError CatchConfigError(const std::function<void()>& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a ConfigError, got another exception: " << e.what();
    return ConfigError("", 0, "", "");
  }
  ADD_FAILURE() << "expected a ConfigError, nothing was thrown";
  return ConfigError("", 0, "", "");
}

// A fresh directory per test, removed afterwards.
class StudyFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "cleggtune_io_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  // Writes `text` to dir/name (creating subdirectories) and returns the path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = fs::path(dir_) / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }
  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  // Loads dir/name and returns the error; expects it at file:line for `key`.
  ConfigError ErrorAt(const std::string& name, const std::string& text, int line,
                      const std::string& key) {
    const std::string path = Write(name, text);
    const ConfigError e = CatchConfigError([&] { LoadStudyConfig(path); });
    ExpectAt(e, path, line, key);
    return e;
  }
  static void ExpectAt(const ConfigError& e, const std::string& file, int line,
                       const std::string& key) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line);
    EXPECT_EQ(e.key(), key);
    EXPECT_TRUE(Contains(
        e.what(), file + ":" + std::to_string(line) + ": " + (key.empty() ? "" : key + ": ")));
  }
  std::vector<std::string> DirectoryListing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string dir_;
};

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void ExpectSameStudy(const StudyConfig& a, const StudyConfig& b) {
  const Scenario& x = a.scenario;
  const Scenario& y = b.scenario;
  EXPECT_EQ(x.name, y.name);
  EXPECT_EQ(x.plant.l1, y.plant.l1);
  EXPECT_EQ(x.plant.l2, y.plant.l2);
  EXPECT_EQ(x.plant.l3, y.plant.l3);
  EXPECT_EQ(x.plant.lm, y.plant.lm);
  EXPECT_EQ(x.plant.a, y.plant.a);
  EXPECT_EQ(x.plant.b, y.plant.b);
  EXPECT_EQ(x.plant.B, y.plant.B);
  EXPECT_EQ(x.plant.platform, y.plant.platform);
  EXPECT_EQ(x.plant.velocity_loop_gain, y.plant.velocity_loop_gain);
  EXPECT_EQ(x.initial_state, y.initial_state);
  EXPECT_EQ(x.simulation.sample_time, y.simulation.sample_time);
  EXPECT_EQ(x.simulation.duration, y.simulation.duration);
  EXPECT_EQ(x.simulation.divergence_error, y.simulation.divergence_error);
  EXPECT_EQ(x.simulation.integrator.method, y.simulation.integrator.method);
  EXPECT_EQ(x.simulation.integrator.rtol, y.simulation.integrator.rtol);
  EXPECT_EQ(x.simulation.integrator.atol, y.simulation.integrator.atol);
  EXPECT_EQ(x.simulation.integrator.max_steps, y.simulation.integrator.max_steps);
  EXPECT_EQ(x.reference.type, y.reference.type);
  EXPECT_EQ(x.reference.side, y.reference.side);
  EXPECT_EQ(x.reference.tilt_deg, y.reference.tilt_deg);
  EXPECT_EQ(x.reference.edge_time, y.reference.edge_time);
  ASSERT_EQ(x.disturbances.size(), y.disturbances.size());
  for (std::size_t i = 0; i < x.disturbances.size(); ++i) {
    EXPECT_EQ(x.disturbances[i].start, y.disturbances[i].start);
    EXPECT_EQ(x.disturbances[i].end, y.disturbances[i].end);
    EXPECT_EQ(x.disturbances[i].input, y.disturbances[i].input);
  }
  EXPECT_EQ(x.noise.position_std, y.noise.position_std);
  EXPECT_EQ(x.noise.seed, y.noise.seed);
  ASSERT_EQ(x.limits.has_value(), y.limits.has_value());
  if (x.limits) {
    EXPECT_EQ(*x.limits, *y.limits);
  }
  ASSERT_EQ(a.controllers.size(), b.controllers.size());
  for (std::size_t i = 0; i < a.controllers.size(); ++i) {
    const ControllerConfig& c = a.controllers[i];
    const ControllerConfig& d = b.controllers[i];
    EXPECT_EQ(c.name, d.name);
    EXPECT_EQ(c.type, d.type);
    EXPECT_EQ(c.lambda1, d.lambda1);
    EXPECT_EQ(c.k_d, d.k_d);
    EXPECT_EQ(c.delta, d.delta);
    EXPECT_EQ(c.EffectiveKcl(), d.EffectiveKcl());
    EXPECT_EQ(c.reset_filter_window, d.reset_filter_window);
    EXPECT_EQ(c.sigma_min, d.sigma_min);
    EXPECT_EQ(c.damping, d.damping);
  }
}

// ---------------------------------------------------------------------------
// Defaults and the shipped studies

TEST_F(StudyFiles, MinimalStudyHasTheSpecDefaults) {
  const StudyConfig study = LoadStudyConfig(Write("s.yaml", "name: minimal\n"));
  const Scenario& s = study.scenario;
  EXPECT_EQ(study.path, Path("s.yaml"));
  EXPECT_EQ(s.name, "minimal");
  // SPEC §1 parameters.
  EXPECT_EQ(s.plant.l1, 0.4);
  EXPECT_EQ(s.plant.l2, 0.25);
  EXPECT_EQ(s.plant.l3, 0.25);
  EXPECT_EQ(s.plant.lm, 0.2);
  EXPECT_EQ(s.plant.a, 0.13);
  EXPECT_EQ(s.plant.b, 0.13);
  const std::array<double, 6> B{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  EXPECT_EQ(s.plant.B, B);
  EXPECT_EQ(s.plant.platform, PlatformMode::kDynamic);
  EXPECT_EQ(s.plant.velocity_loop_gain, 20.0);
  // SPEC §3 scenario.
  State q0;
  q0 << 0, 0, 0, 0, 0, 0, M_PI / 4, -M_PI / 2;
  EXPECT_TRUE(s.initial_state.isApprox(q0, 1e-15));
  EXPECT_EQ(s.simulation.sample_time, 0.01);
  EXPECT_EQ(s.simulation.duration, 40.0);
  EXPECT_EQ(s.simulation.divergence_error, 2.0);
  EXPECT_EQ(s.simulation.integrator.method, IntegratorMethod::kAdams);
  EXPECT_EQ(s.simulation.integrator.rtol, 1e-8);
  EXPECT_EQ(s.simulation.integrator.atol, 1e-10);
  EXPECT_EQ(s.reference.type, "inclined_square");
  EXPECT_EQ(s.reference.side, 1.0);
  EXPECT_EQ(s.reference.tilt_deg, 20.0);
  EXPECT_EQ(s.reference.edge_time, 10.0);
  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_EQ(s.disturbances[0].start, 15.0);
  EXPECT_EQ(s.disturbances[0].end, 15.5);
  EXPECT_EQ(s.disturbances[0].input, (Input() << 0.3, 0.5, 0.3, -0.3, 0.3).finished());
  EXPECT_EQ(s.noise.position_std, 0.0);
  EXPECT_EQ(s.noise.seed, 1u);
  EXPECT_FALSE(s.limits.has_value());
}

TEST_F(StudyFiles, AbsentControllersAreThePaperControllers) {
  const StudyConfig study = LoadStudyConfig(Write("s.yaml", "name: x\n"));
  ASSERT_EQ(study.controllers.size(), 2u);
  const ControllerConfig& smc = study.controllers[0];
  const ControllerConfig& clegg = study.controllers[1];
  EXPECT_EQ(smc.name, "SMC");
  EXPECT_EQ(smc.type, "smc");
  EXPECT_EQ(clegg.name, "SMC+Clegg");
  EXPECT_EQ(clegg.type, "smc_clegg");
  for (const ControllerConfig* c : {&smc, &clegg}) {
    EXPECT_EQ(c->lambda1, 28.0);
    EXPECT_EQ(c->k_d, 11.5);
    EXPECT_EQ(c->delta, 0.8);
    EXPECT_EQ(c->reset_filter_window, 5);
    EXPECT_EQ(c->sigma_min, 1e-3);
  }
  EXPECT_EQ(smc.EffectiveKcl(), 0.0);
  EXPECT_EQ(clegg.EffectiveKcl(), 0.5);
}

TEST(StudyConfig, PaperStudyLoadsThePapersNumbers) {
  const std::string path = kSourceDir + "/studies/paper.yaml";
  const StudyConfig study = LoadStudyConfig(path);
  EXPECT_EQ(study.path, path);
  EXPECT_EQ(study.scenario.name, "paper");
  EXPECT_EQ(study.scenario.plant.B[3], 0.9965);
  EXPECT_EQ(study.scenario.plant.B[2], -4.99e-4);
  EXPECT_EQ(study.scenario.simulation.integrator.rtol, 1e-8);
  EXPECT_EQ(study.scenario.simulation.duration, 40.0);
  EXPECT_EQ(study.scenario.reference.tilt_deg, 20.0);
  ASSERT_EQ(study.scenario.disturbances.size(), 1u);
  EXPECT_EQ(study.scenario.disturbances[0].input[3], -0.3);
  ASSERT_EQ(study.controllers.size(), 2u);
  EXPECT_EQ(study.controllers[0].name, "SMC");
  EXPECT_EQ(study.controllers[0].type, "smc");
  EXPECT_EQ(study.controllers[1].name, "SMC+Clegg");
  EXPECT_EQ(study.controllers[1].type, "smc_clegg");
  for (const ControllerConfig& c : study.controllers) {
    EXPECT_EQ(c.lambda1, 28.0);
    EXPECT_EQ(c.k_d, 11.5);
    EXPECT_EQ(c.delta, 0.8);
  }
  EXPECT_EQ(study.controllers[1].k_cl, 0.5);
  EXPECT_EQ(study.controllers[1].reset_filter_window, 5);
  // The shipped study chooses Dormand-Prince (erk) explicitly (README: faster
  // and more accurate than the adams default on this plant) ...
  EXPECT_EQ(study.scenario.simulation.integrator.method, IntegratorMethod::kErk);
  // ... and is otherwise the default study written out in full.
  StudyConfig defaults = ParseStudyConfig("name: paper\n", "");
  defaults.scenario.simulation.integrator.method = IntegratorMethod::kErk;
  ExpectSameStudy(study, defaults);
}

TEST(StudyConfig, CheckValueStudyHasTheCheckGainsOnThePaperScenario) {
  const StudyConfig check = LoadStudyConfig(kSourceDir + "/studies/check_value.yaml");
  const StudyConfig paper = LoadStudyConfig(kSourceDir + "/studies/paper.yaml");
  EXPECT_EQ(check.scenario.name, "check_value");
  StudyConfig renamed = check;
  renamed.scenario.name = "paper";
  renamed.controllers = paper.controllers;
  ExpectSameStudy(renamed, paper);  // same scenario
  ASSERT_EQ(check.controllers.size(), 2u);
  for (const ControllerConfig& c : check.controllers) {
    EXPECT_EQ(c.lambda1, 10.0);
    EXPECT_EQ(c.k_d, 1.0);
    EXPECT_EQ(c.delta, 0.2);
  }
  EXPECT_EQ(check.controllers[0].type, "smc");
  EXPECT_EQ(check.controllers[1].type, "smc_clegg");
  EXPECT_EQ(check.controllers[1].k_cl, 0.5);
  EXPECT_EQ(check.scenario.plant.platform, PlatformMode::kDynamic);
}

TEST_F(StudyFiles, EveryKeyOfTheSchemaIsRead) {
  const StudyConfig study = LoadStudyConfig(Write("s.yaml", R"(name: all_keys
plant:
  l1: 0.5
  l2: 0.3
  l3: 0.35
  lm: 0.1
  a: 0.2
  b: 0.05
  B: [1, 2, 3, 4, 5, 6]
  platform: compensated
  velocity_loop_gain: 15
  initial_state: {x: 1, y: 2, psi: 0.1, u: 0.2, omega: 0.3, theta: [0.4, 0.5, -0.6]}
simulation:
  sample_time: 0.005
  duration: 12.5
  divergence_error: 3
  integrator: {method: erk, rtol: 1.0e-6, atol: 1e-9, max_steps: 500}
reference: {type: inclined_square, side: 0.5, tilt_deg: -10, edge_time: 4}
disturbances:
  - {start: 1, end: 2, input: [1, 2, 3, 4, 5]}
  - {start: 3, end: 3, input: [0, 0, 0, 0, -1]}
noise: {position_std: 0.001, seed: 18446744073709551615}
limits: [1, 2, 3, 4, 5]
controllers:
  - {name: A, type: smc, lambda1: 1, kD: 0, delta: 0.1, reset_filter_window: 3, sigma_min: 0, damping: 0.5}
  - {name: B, type: smc_clegg, lambda1: 2, kD: 3, delta: 4, K_Cl: 1}
)"));
  const Scenario& s = study.scenario;
  EXPECT_EQ(s.plant.l1, 0.5);
  EXPECT_EQ(s.plant.l2, 0.3);
  EXPECT_EQ(s.plant.l3, 0.35);
  EXPECT_EQ(s.plant.lm, 0.1);
  EXPECT_EQ(s.plant.a, 0.2);
  EXPECT_EQ(s.plant.b, 0.05);
  EXPECT_EQ(s.plant.B, (std::array<double, 6>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(s.plant.platform, PlatformMode::kCompensated);
  EXPECT_EQ(s.plant.velocity_loop_gain, 15.0);
  EXPECT_EQ(s.initial_state, (State() << 1, 2, 0.1, 0.2, 0.3, 0.4, 0.5, -0.6).finished());
  EXPECT_EQ(s.simulation.sample_time, 0.005);
  EXPECT_EQ(s.simulation.duration, 12.5);
  EXPECT_EQ(s.simulation.divergence_error, 3.0);
  EXPECT_EQ(s.simulation.integrator.method, IntegratorMethod::kErk);
  EXPECT_EQ(s.simulation.integrator.rtol, 1e-6);
  EXPECT_EQ(s.simulation.integrator.atol, 1e-9);
  EXPECT_EQ(s.simulation.integrator.max_steps, 500);
  EXPECT_EQ(s.reference.side, 0.5);
  EXPECT_EQ(s.reference.tilt_deg, -10.0);
  EXPECT_EQ(s.reference.edge_time, 4.0);
  ASSERT_EQ(s.disturbances.size(), 2u);
  EXPECT_EQ(s.disturbances[1].start, 3.0);
  EXPECT_EQ(s.disturbances[1].end, 3.0);
  EXPECT_EQ(s.disturbances[1].input[4], -1.0);
  EXPECT_EQ(s.noise.position_std, 0.001);
  EXPECT_EQ(s.noise.seed, std::numeric_limits<std::uint64_t>::max());
  ASSERT_TRUE(s.limits.has_value());
  EXPECT_EQ(*s.limits, (Input() << 1, 2, 3, 4, 5).finished());
  ASSERT_EQ(study.controllers.size(), 2u);
  EXPECT_EQ(study.controllers[0].k_d, 0.0);
  EXPECT_EQ(study.controllers[0].reset_filter_window, 3);
  EXPECT_EQ(study.controllers[0].sigma_min, 0.0);
  EXPECT_EQ(study.controllers[0].damping, 0.5);
  EXPECT_EQ(study.controllers[1].k_cl, 1.0);
  EXPECT_EQ(study.controllers[1].lambda1, 2.0);
}

TEST_F(StudyFiles, EmptyDisturbanceListMeansNoDisturbance) {
  EXPECT_TRUE(LoadStudyConfig(Write("a.yaml", "disturbances: []\n")).scenario.disturbances.empty());
  EXPECT_TRUE(LoadStudyConfig(Write("b.yaml", "disturbances:\n")).scenario.disturbances.empty());
  EXPECT_EQ(LoadStudyConfig(Write("c.yaml", "name: c\n")).scenario.disturbances.size(), 1u);
}

TEST_F(StudyFiles, NullLimitsMeanNoSaturation) {
  EXPECT_FALSE(LoadStudyConfig(Write("a.yaml", "limits: null\n")).scenario.limits.has_value());
  EXPECT_FALSE(LoadStudyConfig(Write("b.yaml", "limits:\n")).scenario.limits.has_value());
}

TEST_F(StudyFiles, PartialSectionsKeepTheOtherDefaults) {
  const StudyConfig study = LoadStudyConfig(Write("s.yaml", R"(simulation:
  integrator: {rtol: 1.0e-6}
plant:
  initial_state: {x: 0.5}
controllers:
  - {name: only, type: smc_clegg}
)"));
  EXPECT_EQ(study.scenario.simulation.integrator.rtol, 1e-6);
  EXPECT_EQ(study.scenario.simulation.integrator.atol, 1e-10);
  EXPECT_EQ(study.scenario.simulation.sample_time, 0.01);
  EXPECT_EQ(study.scenario.initial_state[kX], 0.5);
  EXPECT_EQ(study.scenario.initial_state[kTheta3], -M_PI / 2);
  ASSERT_EQ(study.controllers.size(), 1u);
  EXPECT_EQ(study.controllers[0].lambda1, 28.0);
  EXPECT_EQ(study.controllers[0].k_cl, 0.5);
}

// ---------------------------------------------------------------------------
// Errors: key path, file and line, value and allowed range

TEST_F(StudyFiles, MisspeltTopLevelKeySuggestsTheKey) {
  const ConfigError e =
      ErrorAt("s.yaml", "name: x\nsimulaton:\n  sample_time: 0.01\n", 2, "simulaton");
  EXPECT_TRUE(Contains(e.what(), "unknown key"));
  EXPECT_TRUE(Contains(e.what(), "did you mean 'simulation'?"));
}

TEST_F(StudyFiles, MisspeltNestedKeyNamesTheDottedPath) {
  const ConfigError e = ErrorAt("s.yaml", R"(name: x
simulation:
  sample_time: 0.01
  integrator:
    method: bdf
    rtl: 1.0e-6
)",
                                6, "simulation.integrator.rtl");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'rtol'?"));
  EXPECT_TRUE(Contains(e.what(), "method, rtol, atol, max_steps"));
}

TEST_F(StudyFiles, MisspeltControllerKeyNamesTheListItem) {
  const ConfigError e = ErrorAt("s.yaml", R"(controllers:
  - {name: SMC, type: smc, lambda1: 28}
  - name: SMC+Clegg
    type: smc_clegg
    lamda1: 28
)",
                                5, "controllers[1].lamda1");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'lambda1'?"));
}

TEST_F(StudyFiles, WrongCaseKeySuggestsThePaperSpelling) {
  const ConfigError e = ErrorAt("s.yaml", "controllers:\n  - {type: smc_clegg, k_cl: 0.5}\n", 2,
                                "controllers[0].k_cl");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'K_Cl'?"));
}

TEST_F(StudyFiles, UnrelatedUnknownKeyHasNoSuggestion) {
  const ConfigError e =
      ErrorAt("s.yaml", "name: x\nplant:\n  wheelbase: 0.3\n", 3, "plant.wheelbase");
  EXPECT_TRUE(Contains(e.what(), "unknown key"));
  EXPECT_TRUE(LacksText(e.what(), "did you mean"));
}

TEST_F(StudyFiles, WrongTypeNamesTheValueFoundAndWhatIsExpected) {
  const ConfigError e =
      ErrorAt("s.yaml", "simulation:\n  sample_time: fast\n", 2, "simulation.sample_time");
  EXPECT_TRUE(Contains(e.what(), "expected a number, got 'fast'"));
  const ConfigError quoted = ErrorAt("q.yaml", "noise:\n  seed: \"3\"\n", 2, "noise.seed");
  EXPECT_TRUE(Contains(quoted.what(), "the quoted string '3'"));
  const ConfigError map = ErrorAt("m.yaml", "name: x\nsimulation: 5\n", 2, "simulation");
  EXPECT_TRUE(Contains(map.what(), "expected a map, got '5'"));
  const ConfigError integer = ErrorAt("i.yaml", "controllers:\n  - {reset_filter_window: 2.5}\n", 2,
                                      "controllers[0].reset_filter_window");
  EXPECT_TRUE(Contains(integer.what(), "expected an integer, got '2.5'"));
}

TEST_F(StudyFiles, NonPositiveSampleTimeIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", "name: x\nsimulation:\n  sample_time: -0.01\n", 3,
                                "simulation.sample_time");
  EXPECT_TRUE(Contains(e.what(), "must be > 0, got -0.01"));
  ErrorAt("z.yaml", "simulation: {sample_time: 0}\n", 1, "simulation.sample_time");
}

TEST_F(StudyFiles, DurationShorterThanSampleTimeIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", "simulation:\n  sample_time: 0.1\n  duration: 0.05\n", 3,
                                "simulation.duration");
  EXPECT_TRUE(Contains(e.what(), "must be >= simulation.sample_time (0.1), got 0.05"));
  // With the default duration of 40 s, the offending key is the sample time.
  const ConfigError ts =
      ErrorAt("t.yaml", "simulation:\n  sample_time: 50\n", 2, "simulation.sample_time");
  EXPECT_TRUE(Contains(ts.what(), "must be <= simulation.duration (40), got 50"));
}

TEST_F(StudyFiles, ResetProportionOutsideUnitIntervalIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", R"(controllers:
  - name: C
    type: smc_clegg
    K_Cl: 1.5
)",
                                4, "controllers[0].K_Cl");
  EXPECT_TRUE(Contains(e.what(), "must be in [0, 1], got 1.5"));
  ErrorAt("n.yaml", "controllers: [{type: smc_clegg, K_Cl: -0.1}]\n", 1, "controllers[0].K_Cl");
}

TEST_F(StudyFiles, GainsOutOfRangeAreRejected) {
  const ConfigError delta =
      ErrorAt("d.yaml", "controllers:\n  - {delta: 0}\n", 2, "controllers[0].delta");
  EXPECT_TRUE(Contains(delta.what(), "must be > 0, got 0"));
  const ConfigError lambda =
      ErrorAt("l.yaml", "controllers:\n  - {lambda1: -3}\n", 2, "controllers[0].lambda1");
  EXPECT_TRUE(Contains(lambda.what(), "must be > 0, got -3"));
  const ConfigError kd = ErrorAt("k.yaml", "controllers:\n  - {kD: -1}\n", 2, "controllers[0].kD");
  EXPECT_TRUE(Contains(kd.what(), "must be >= 0, got -1"));
}

TEST_F(StudyFiles, NonPositiveTolerancesAreRejected) {
  const ConfigError rtol = ErrorAt("r.yaml", "simulation:\n  integrator:\n    rtol: 0\n", 3,
                                   "simulation.integrator.rtol");
  EXPECT_TRUE(Contains(rtol.what(), "must be > 0, got 0"));
  const ConfigError atol = ErrorAt("a.yaml", "simulation:\n  integrator: {atol: -1.0e-10}\n", 2,
                                   "simulation.integrator.atol");
  EXPECT_TRUE(Contains(atol.what(), "must be > 0, got -1.0e-10"));
}

TEST_F(StudyFiles, DisturbanceEndingBeforeItStartsIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", R"(disturbances:
  - {start: 1, end: 2, input: [0, 0, 0, 0, 0]}
  - start: 15
    end: 14
    input: [0, 0, 0, 0, 0]
)",
                                4, "disturbances[1].end");
  EXPECT_TRUE(Contains(e.what(), "must be >= start (15), got 14"));
}

TEST_F(StudyFiles, ListsOfTheWrongLengthAreRejected) {
  const ConfigError b = ErrorAt("b.yaml", "plant:\n  B: [1, 2, 3, 4, 5]\n", 2, "plant.B");
  EXPECT_TRUE(Contains(b.what(), "expected a list of 6 numbers, got a list of 5 items"));
  const ConfigError input =
      ErrorAt("i.yaml", "disturbances:\n  - {start: 1, end: 2, input: [1, 2, 3, 4]}\n", 2,
              "disturbances[0].input");
  EXPECT_TRUE(Contains(input.what(), "expected a list of 5 numbers, got a list of 4 items"));
  const ConfigError theta = ErrorAt("t.yaml", "plant:\n  initial_state:\n    theta: 0.5\n", 3,
                                    "plant.initial_state.theta");
  EXPECT_TRUE(Contains(theta.what(), "expected a list of 3 numbers, got '0.5'"));
  ErrorAt("l.yaml", "limits: [1, 2, 3]\n", 1, "limits");
}

TEST_F(StudyFiles, BadListItemIsReportedAtItsOwnLine) {
  const ConfigError e =
      ErrorAt("s.yaml", "limits:\n  - 1\n  - 2\n  - -3\n  - 4\n  - 5\n", 4, "limits[2]");
  EXPECT_TRUE(Contains(e.what(), "must be > 0, got -3"));
  const ConfigError b1 = ErrorAt("b.yaml", "plant:\n  B: [0, 1, 1, 1, 1, 1]\n", 2, "plant.B[0]");
  EXPECT_TRUE(Contains(b1.what(), "must be > 0, got 0"));
}

TEST_F(StudyFiles, UnknownNamesOfChoicesListTheChoices) {
  const ConfigError platform =
      ErrorAt("p.yaml", "plant:\n  platform: dynamc\n", 2, "plant.platform");
  EXPECT_TRUE(Contains(platform.what(),
                       "unknown value 'dynamc'; expected one of dynamic | kinematic | compensated "
                       "(did you mean 'dynamic'?)"));
  const ConfigError method = ErrorAt("m.yaml", "simulation:\n  integrator:\n    method: rk45\n", 3,
                                     "simulation.integrator.method");
  EXPECT_TRUE(Contains(method.what(), "adams | bdf | erk"));
  const ConfigError type =
      ErrorAt("t.yaml", "controllers:\n  - {name: X, type: clegg}\n", 2, "controllers[0].type");
  EXPECT_TRUE(Contains(type.what(), "smc | smc_clegg"));
  const ConfigError reference =
      ErrorAt("r.yaml", "reference: {type: spline_path}\n", 1, "reference.type");
  EXPECT_TRUE(Contains(reference.what(), "expected one of inclined_square | waypoints | from_log"));
}

TEST_F(StudyFiles, ResetProportionOnPlainSmcIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", R"(controllers:
  - name: SMC
    type: smc
    lambda1: 28
    K_Cl: 0.5
)",
                                5, "controllers[0].K_Cl");
  EXPECT_TRUE(Contains(e.what(), "K_Cl applies only to smc_clegg"));
}

TEST_F(StudyFiles, DuplicateControllerNamesAreRejected) {
  const ConfigError e = ErrorAt("s.yaml", R"(controllers:
  - {name: A, type: smc}
  - {name: A, type: smc_clegg}
)",
                                3, "controllers[1].name");
  EXPECT_TRUE(Contains(e.what(), "duplicate controller name 'A' (first used on line 2)"));
  ErrorAt("e.yaml", "controllers: []\n", 1, "controllers");
}

TEST_F(StudyFiles, DuplicateKeysAreRejected) {
  const ConfigError e =
      ErrorAt("s.yaml", "simulation:\n  duration: 10\n  duration: 20\n", 3, "simulation.duration");
  EXPECT_TRUE(Contains(e.what(), "duplicate key (first given on line 2)"));
}

TEST_F(StudyFiles, StudyNameMustNameOneDirectory) {
  const ConfigError e = ErrorAt("s.yaml", "name: ../elsewhere\n", 1, "name");
  EXPECT_TRUE(Contains(e.what(), "without '/'"));
}

TEST_F(StudyFiles, MissingFileIsReported) {
  const std::string path = Path("nowhere.yaml");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(path); });
  EXPECT_EQ(e.file(), path);
  EXPECT_TRUE(Contains(e.what(), "cannot open study file '" + path + "'"));
}

TEST_F(StudyFiles, EmptyFileIsReported) {
  for (const std::string& text : {std::string(""), std::string("# only a comment\n")}) {
    const std::string path = Write("empty.yaml", text);
    const ConfigError e = CatchConfigError([&] { LoadStudyConfig(path); });
    EXPECT_EQ(e.file(), path);
    EXPECT_TRUE(Contains(e.what(), "empty"));
  }
}

TEST_F(StudyFiles, YamlSyntaxErrorNamesTheLine) {
  const std::string path = Write("s.yaml", "name: x\nplant:\n  B: [1, 2\nsimulation: {}\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(path); });
  EXPECT_EQ(e.file(), path);
  EXPECT_GE(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "invalid YAML"));
}

TEST_F(StudyFiles, RootThatIsNotAMapIsRejected) {
  const ConfigError e = ErrorAt("s.yaml", "- name: x\n", 1, "");
  EXPECT_TRUE(Contains(e.what(), "expected a map of study keys"));
}

TEST(StudyConfig, TextIsLabelledInMessages) {
  const ConfigError e =
      CatchConfigError([] { ParseStudyConfig("name: x\nnoise: {seed: -1}\n", "inline"); });
  EXPECT_EQ(e.file(), "inline");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "noise.seed");
  EXPECT_TRUE(
      Contains(e.what(), "inline:2: noise.seed: expected a non-negative integer, got '-1'"));
  EXPECT_EQ(ParseStudyConfig("name: x\n", "inline").path, "");
}

// ---------------------------------------------------------------------------
// plant: includes

const char kIdentified[] = R"(identification_summary:
  fit_percent: {u: 97.1, omega: 95.3}
  anything: [goes, here]
plant:
  B: [0.3, 0.26, -1.0e-3, 1.01, 0.003, 1.1]
  platform: compensated
)";

TEST_F(StudyFiles, PlantPathUsesTheIncludedPlantBlockAndIgnoresItsOtherKeys) {
  Write("ident/identified.yaml", kIdentified);
  const StudyConfig study =
      LoadStudyConfig(Write("s.yaml", "name: x\nplant: ident/identified.yaml\n"));
  EXPECT_EQ(study.scenario.plant.B, (std::array<double, 6>{0.3, 0.26, -1e-3, 1.01, 0.003, 1.1}));
  EXPECT_EQ(study.scenario.plant.platform, PlatformMode::kCompensated);
  EXPECT_EQ(study.scenario.plant.l1, 0.4);  // not in the included block: default
}

TEST_F(StudyFiles, PlantIncludeWithOverridesReplacesKeyByKey) {
  Write("ident/identified.yaml", kIdentified);
  const StudyConfig study = LoadStudyConfig(Write("s.yaml", R"(plant:
  include: ident/identified.yaml
  platform: dynamic
  l1: 0.5
  initial_state: {x: 1}
)"));
  EXPECT_EQ(study.scenario.plant.B[0], 0.3);                         // from the included file
  EXPECT_EQ(study.scenario.plant.platform, PlatformMode::kDynamic);  // overridden
  EXPECT_EQ(study.scenario.plant.l1, 0.5);
  EXPECT_EQ(study.scenario.initial_state[kX], 1.0);
}

TEST_F(StudyFiles, ErrorInIncludedPlantNamesTheIncludedFile) {
  const std::string included =
      Write("ident/identified.yaml", "summary: 1\nplant:\n  B: [1, 2, 3]\n");
  const std::string study =
      Write("s.yaml", "name: x\nplant: {include: ident/identified.yaml, l1: 0.5}\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(study); });
  ExpectAt(e, fs::path(included).lexically_normal().string(), 3, "plant.B");
  // An override's error names the including file.
  const std::string bad =
      Write("t.yaml", "name: x\nplant:\n  include: ident/identified.yaml\n  l2: -1\n");
  Write("ident/identified.yaml", "plant:\n  l1: 0.3\n");
  const ConfigError o = CatchConfigError([&] { LoadStudyConfig(bad); });
  ExpectAt(o, bad, 4, "plant.l2");
}

TEST_F(StudyFiles, MisspeltKeyInIncludedPlantNamesTheIncludedFile) {
  const std::string included = Write("id.yaml", "plant:\n  l1: 0.3\n  velocity_loop_gian: 3\n");
  const ConfigError e =
      CatchConfigError([&] { LoadStudyConfig(Write("s.yaml", "plant: id.yaml\n")); });
  ExpectAt(e, included, 3, "plant.velocity_loop_gian");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'velocity_loop_gain'?"));
}

TEST_F(StudyFiles, MissingIncludedFileIsReportedWhereItIsNamed) {
  const std::string study = Write("s.yaml", "name: x\nplant: missing.yaml\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(study); });
  ExpectAt(e, study, 2, "plant");
  EXPECT_TRUE(Contains(e.what(), "cannot open plant file '" + Path("missing.yaml") + "'"));
}

TEST_F(StudyFiles, IncludedFileWithoutPlantBlockIsReported) {
  Write("other.yaml", "identification_summary: {}\n");
  const std::string study = Write("s.yaml", "name: x\nplant: other.yaml\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(study); });
  ExpectAt(e, study, 2, "plant");
  EXPECT_TRUE(Contains(e.what(), "has no top-level 'plant' block"));
}

TEST_F(StudyFiles, IncludeCycleIsReported) {
  Write("a.yaml", "plant: b.yaml\n");
  Write("b.yaml", "plant: a.yaml\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(Path("a.yaml")); });
  EXPECT_TRUE(Contains(e.what(), "include cycle"));
  EXPECT_EQ(e.key(), "plant");
}

// ---------------------------------------------------------------------------
// scenario: composition (SPEC §7)

const char kBase[] = R"(name: base
plant:
  l1: 0.45
  platform: kinematic
simulation:
  sample_time: 0.02
  duration: 30
  integrator: {method: bdf, rtol: 1.0e-7}
disturbances:
  - {start: 1, end: 2, input: [1, 1, 1, 1, 1]}
  - {start: 5, end: 6, input: [2, 2, 2, 2, 2]}
controllers:
  - {name: SMC, type: smc, lambda1: 20}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 21, K_Cl: 0.7}
)";

TEST_F(StudyFiles, ScenarioIsTheBaseAndKeysOverrideItKeyByKey) {
  Write("scenarios/base.yaml", kBase);
  const StudyConfig study = LoadStudyConfig(Write("study.yaml", R"(name: derived
scenario: scenarios/base.yaml
simulation:
  duration: 10
  integrator: {rtol: 1.0e-9}
disturbances:
  - {start: 3, end: 4, input: [0, 0, 0, 0, 0]}
)"));
  EXPECT_EQ(study.scenario.name, "derived");
  // Maps merge recursively...
  EXPECT_EQ(study.scenario.simulation.duration, 10.0);
  EXPECT_EQ(study.scenario.simulation.sample_time, 0.02);
  EXPECT_EQ(study.scenario.simulation.integrator.rtol, 1e-9);
  EXPECT_EQ(study.scenario.simulation.integrator.method, IntegratorMethod::kBdf);
  EXPECT_EQ(study.scenario.plant.l1, 0.45);
  EXPECT_EQ(study.scenario.plant.platform, PlatformMode::kKinematic);
  // ...lists replace.
  ASSERT_EQ(study.scenario.disturbances.size(), 1u);
  EXPECT_EQ(study.scenario.disturbances[0].start, 3.0);
  // Keys not given here come from the base.
  ASSERT_EQ(study.controllers.size(), 2u);
  EXPECT_EQ(study.controllers[1].lambda1, 21.0);
  EXPECT_EQ(study.controllers[1].k_cl, 0.7);
}

TEST_F(StudyFiles, ScenarioErrorsNameTheFileTheKeyIsWrittenIn) {
  const std::string base =
      Write("base.yaml", "name: b\nsimulation:\n  sample_time: 0.01\n  duraton: 5\n");
  const std::string study =
      Write("study.yaml", "scenario: base.yaml\nsimulation: {sample_time: 0.02}\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(study); });
  ExpectAt(e, base, 4, "simulation.duraton");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'duration'?"));
  // The overriding file's own mistakes name it.
  Write("base.yaml", kBase);
  const std::string bad =
      Write("bad.yaml", "name: x\nscenario: base.yaml\nsimulation:\n  duration: 0.001\n");
  const ConfigError o = CatchConfigError([&] { LoadStudyConfig(bad); });
  ExpectAt(o, bad, 4, "simulation.duration");
  EXPECT_TRUE(Contains(o.what(), "must be >= simulation.sample_time (0.02), got 0.001"));
}

TEST_F(StudyFiles, ScenarioChainsAndPlantIncludesResolveRelativeToTheirFile) {
  Write("lib/ident/identified.yaml", kIdentified);
  Write("lib/base.yaml", "name: base\nplant: ident/identified.yaml\nnoise: {seed: 7}\n");
  Write("lib/mid.yaml", "scenario: base.yaml\nnoise: {position_std: 0.001}\nplant: {l3: 0.3}\n");
  const StudyConfig study =
      LoadStudyConfig(Write("top.yaml", "scenario: lib/mid.yaml\nname: top\n"));
  EXPECT_EQ(study.scenario.name, "top");
  EXPECT_EQ(study.scenario.noise.seed, 7u);
  EXPECT_EQ(study.scenario.noise.position_std, 0.001);
  EXPECT_EQ(study.scenario.plant.B[0], 0.3);  // included by base.yaml, relative to lib/
  EXPECT_EQ(study.scenario.plant.l3, 0.3);    // overridden by mid.yaml
  EXPECT_EQ(study.scenario.plant.platform, PlatformMode::kCompensated);
}

TEST_F(StudyFiles, ScenarioCycleIsReported) {
  Write("a.yaml", "scenario: b.yaml\n");
  const std::string b = Write("b.yaml", "name: b\nscenario: a.yaml\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(Path("a.yaml")); });
  ExpectAt(e, b, 2, "scenario");
  EXPECT_TRUE(Contains(e.what(), "include cycle"));
}

TEST_F(StudyFiles, MissingScenarioFileIsReportedWhereItIsNamed) {
  const std::string study = Write("s.yaml", "name: x\nscenario: nothere.yaml\n");
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(study); });
  ExpectAt(e, study, 2, "scenario");
  EXPECT_TRUE(Contains(e.what(), "cannot open scenario file"));
}

const char kTuningStudy[] = R"(name: pareto_paper
scenario: paper.yaml
simulation: {duration: 20}
tuning: ../tuning/iae_tvu.yaml
tune: [SMC, SMC+Clegg]
)";

TEST_F(StudyFiles, ExtraTopLevelKeysBelongToTheCallingLoader) {
  Write("studies/paper.yaml", ReadText(kSourceDir + "/studies/paper.yaml"));
  const std::string path = Write("studies/pareto_paper.yaml", kTuningStudy);
  const yaml::ConfigNode root = LoadStudyDocument(path);
  const StudyConfig study = ReadStudyConfig(root, {"tuning", "tune"});
  EXPECT_EQ(study.scenario.name, "pareto_paper");
  EXPECT_EQ(study.scenario.simulation.duration, 20.0);
  EXPECT_EQ(study.controllers.size(), 2u);
  EXPECT_EQ(root["tune"].AsStrings(), (std::vector<std::string>{"SMC", "SMC+Clegg"}));
  EXPECT_EQ(root["tuning"].ResolvePath(root["tuning"].AsString()), Path("tuning/iae_tvu.yaml"));
  EXPECT_EQ(root["tune"].file(), path);
  EXPECT_EQ(root["tune"].line(), 5);
  // The public YAML-free entry point accepts the same file.
  EXPECT_EQ(LoadStudyConfig(path, {"tuning", "tune"}).scenario.simulation.duration, 20.0);
  // Without the caller's keys they are unknown; a misspelling of them is
  // suggested when they are declared.
  const ConfigError e = CatchConfigError([&] { LoadStudyConfig(path); });
  ExpectAt(e, path, 4, "tuning");
  const std::string typo = Write("studies/typo.yaml", "scenario: paper.yaml\ntunning: x.yaml\n");
  const ConfigError t = CatchConfigError([&] { LoadStudyConfig(typo, {"tuning", "tune"}); });
  ExpectAt(t, typo, 2, "tunning");
  EXPECT_TRUE(Contains(t.what(), "did you mean 'tuning'?"));
}

// ---------------------------------------------------------------------------
// ToYaml round trip

TEST(StudyConfig, ToYamlOfThePaperStudyReadsBackEqual) {
  const StudyConfig paper = LoadStudyConfig(kSourceDir + "/studies/paper.yaml");
  const std::string text = ToYaml(paper);
  ExpectSameStudy(ParseStudyConfig(text, "resolved.yaml"), paper);
  EXPECT_TRUE(Contains(text, "name: paper\n"));
  EXPECT_TRUE(Contains(text, "K_Cl: 0.5"));
}

TEST(StudyConfig, ToYamlRoundTripsEveryValueExactly) {
  StudyConfig study;
  Scenario& s = study.scenario;
  s.name = "odd: \"name\" #1";
  s.plant.l1 = 0.1 + 0.2;  // 0.30000000000000004
  s.plant.B = {1.0 / 3.0, 2e-300, -4.99e-4, 1e22, 0.00263, 1.0768};
  s.plant.platform = PlatformMode::kKinematic;
  s.initial_state << 1e-17, -2, 0.5, 0, 0, 0.1, M_PI / 3, -M_PI / 7;
  s.simulation.sample_time = 0.001;
  s.simulation.duration = 7.3;
  s.simulation.integrator = {IntegratorMethod::kBdf, 3.3e-9, 1e-12, 123456};
  s.reference.tilt_deg = -33.3;
  s.disturbances = {};
  s.noise = {0.0025, 18446744073709551615ull};
  s.limits = (Input() << 0.5, 1, 2, 3, 1e-3).finished();
  ControllerConfig a;
  a.name = "true";  // a name that YAML would read as a bool unless quoted
  a.type = "smc";
  a.lambda1 = 12.345678901234567;
  ControllerConfig b;
  b.name = "SMC+Clegg (W=7)";
  b.type = "smc_clegg";
  b.k_cl = 0.0;
  b.reset_filter_window = 7;
  b.sigma_min = 0.0;
  b.damping = 0.123;
  study.controllers = {a, b};
  const std::string text = ToYaml(study);
  const StudyConfig back = ParseStudyConfig(text, "resolved.yaml");
  ExpectSameStudy(back, study);
  EXPECT_EQ(ToYaml(back), text);
}

// ---------------------------------------------------------------------------
// The reader utility

TEST(YamlReader, ClosestMatchOnlyOffersNearKeys) {
  const std::vector<std::string> keys = {"rtol", "atol", "method", "max_steps"};
  EXPECT_EQ(yaml::ClosestMatch("rtl", keys), "rtol");
  EXPECT_EQ(yaml::ClosestMatch("metod", keys), "method");
  EXPECT_EQ(yaml::ClosestMatch("max_step", keys), "max_steps");
  EXPECT_EQ(yaml::ClosestMatch("tolerance", keys), std::nullopt);
  EXPECT_EQ(yaml::EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(yaml::EditDistance("kD", "kd"), 0u);
}

TEST(YamlReader, FormatNumberIsShortestExactAndReadsAsAFloat) {
  EXPECT_EQ(yaml::FormatNumber(0.01), "0.01");
  EXPECT_EQ(yaml::FormatNumber(28), "28");
  EXPECT_EQ(yaml::FormatNumber(1e-8), "1.0e-08");
  EXPECT_EQ(yaml::FormatNumber(0.1 + 0.2), "0.30000000000000004");
  for (double v : {M_PI, -4.99e-4, 1e300, 5e-324}) {
    EXPECT_EQ(yaml::LoadString("v: " + yaml::FormatNumber(v), "")["v"].AsDouble(), v);
  }
}

TEST(YamlReader, TypedGettersAndRanges) {
  const yaml::ConfigNode root = yaml::LoadString(
      "i: 12\nh: 010\nb: true\nl: [1, 2.5]\ns: [a, b]\nn: ~\nx: +3.5\n", "doc.yaml");
  EXPECT_EQ(root["i"].AsInt(), 12);
  EXPECT_EQ(root["h"].AsInt(), 10);  // decimal, not octal as yaml-cpp's as<int> would read it
  EXPECT_TRUE(root["b"].AsBool());
  EXPECT_EQ(root["l"].AsDoubles(2), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(root["s"].AsStrings(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(root["x"].AsDouble(), 3.5);
  EXPECT_TRUE(root["n"].IsNull());
  EXPECT_FALSE(root["missing"].IsPresent());
  EXPECT_EQ(root["missing"].path(), "missing");
  double kept = 4.0;
  EXPECT_FALSE(root.Read("missing", &kept));
  EXPECT_EQ(kept, 4.0);
  EXPECT_EQ(root.OptionalDouble("i", yaml::Range::Closed(0, 20)), 12.0);
  const ConfigError range =
      CatchConfigError([&] { root["i"].AsDouble(yaml::Range::Closed(0, 1)); });
  EXPECT_STREQ(range.what(), "doc.yaml:1: i: must be in [0, 1], got 12");
  const ConfigError missing = CatchConfigError([&] { root["missing"].AsDouble(); });
  EXPECT_TRUE(Contains(missing.what(), "missing: missing; expected a number"));
  const ConfigError null = CatchConfigError([&] { root["n"].AsString(); });
  EXPECT_STREQ(null.what(), "doc.yaml:6: n: expected a string, got null");
  EXPECT_EQ(yaml::Range::AtLeast(0.5, "start").Describe(), ">= start (0.5)");
  EXPECT_EQ(yaml::Range::Positive().Describe(), "> 0");
}

TEST(YamlReader, MergeKeepsEachKeysFile) {
  const yaml::ConfigNode base = yaml::LoadString("a:\n  x: 1\n  y: 2\nlist: [1, 2]\n", "base.yaml");
  const yaml::ConfigNode over = yaml::LoadString("b: 3\na:\n  y: 5\nlist: [9]\n", "over.yaml");
  const yaml::ConfigNode merged = yaml::Merge(base, over);
  EXPECT_EQ(merged["a"]["x"].AsInt(), 1);
  EXPECT_EQ(merged["a"]["x"].file(), "base.yaml");
  EXPECT_EQ(merged["a"]["x"].line(), 2);
  EXPECT_EQ(merged["a"]["y"].AsInt(), 5);
  EXPECT_EQ(merged["a"]["y"].file(), "over.yaml");
  EXPECT_EQ(merged["a"]["y"].line(), 3);
  EXPECT_EQ(merged["list"].AsDoubles(), std::vector<double>{9});
  EXPECT_EQ(merged["list"][0].file(), "over.yaml");
  EXPECT_EQ(merged["b"].file(), "over.yaml");
  EXPECT_EQ(merged.Keys(), (std::vector<std::string>{"a", "list", "b"}));
  // The inputs are untouched.
  EXPECT_EQ(base["a"]["y"].AsInt(), 2);
  EXPECT_EQ(yaml::WithoutKey(merged, "a").Keys(), (std::vector<std::string>{"list", "b"}));
}

TEST(YamlReader, MoreThanOneDocumentIsRejected) {
  const ConfigError e = CatchConfigError([] { yaml::LoadString("a: 1\n---\nb: 2\n", "two.yaml"); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "expected one"));
}

// ---------------------------------------------------------------------------
// Atomic writes

TEST_F(StudyFiles, WriteFileAtomicReplacesTheContent) {
  const std::string path = Path("out.txt");
  WriteFileAtomic(path, "first\n");
  EXPECT_EQ(ReadText(path), "first\n");
  WriteFileAtomic(path, "second\n");
  EXPECT_EQ(ReadText(path), "second\n");
  EXPECT_EQ(DirectoryListing(), std::vector<std::string>{"out.txt"});
}

TEST_F(StudyFiles, FailedWriteLeavesTheOldContentAndNoTemporaryFile) {
  const std::string path = Path("out.txt");
  WriteFileAtomic(path, "old\n");
  // A write that fails half way: the file-size limit stops write() with
  // EFBIG (SIGXFSZ ignored, so the process survives). Works as root too,
  // where permission bits would not stop anything.
  struct rlimit saved;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = saved;
  small.rlim_cur = 16;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  std::string message;
  try {
    WriteFileAtomic(path, std::string(4096, 'x'));
  } catch (const std::runtime_error& e) {
    threw = true;
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw);
  EXPECT_TRUE(Contains(message, "cannot write"));
  EXPECT_EQ(ReadText(path), "old\n");
  EXPECT_EQ(DirectoryListing(), std::vector<std::string>{"out.txt"});
}

TEST_F(StudyFiles, WriteOntoADirectoryFailsAndLeavesNoTemporaryFile) {
  fs::create_directory(Path("results"));
  WriteFileAtomic(Path("results/keep.txt"), "keep\n");
  EXPECT_THROW(WriteFileAtomic(Path("results"), "content"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(Path("results")));
  EXPECT_EQ(ReadText(Path("results/keep.txt")), "keep\n");
  EXPECT_EQ(DirectoryListing(), std::vector<std::string>{"results"});
  EXPECT_THROW(WriteFileAtomic(Path("no/such/dir/x.txt"), "content"), std::runtime_error);
}

TEST_F(StudyFiles, WriteIntoAnUnwritableDirectoryKeepsTheOldContent) {
  const std::string path = Path("ro/out.txt");
  fs::create_directory(Path("ro"));
  WriteFileAtomic(path, "old\n");
  // r-x for everyone: nobody but root may create the temporary file there.
  fs::permissions(Path("ro"), fs::perms::owner_read | fs::perms::owner_exec |
                                  fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  // Root ignores directory permissions (CI runs as root), so the write is
  // attempted by a child process that has dropped to the unprivileged uid 65534.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    try {
      WriteFileAtomic(path, "new\n");
    } catch (const std::runtime_error&) {
      ::_exit(0);  // the expected failure
    }
    ::_exit(1);  // the write went through
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  fs::permissions(Path("ro"), fs::perms::owner_all);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the write succeeded, 3: could not drop privileges";
  EXPECT_EQ(ReadText(path), "old\n");
  EXPECT_EQ(fs::directory_iterator(Path("ro"))->path().filename(), "out.txt");
}

TEST_F(StudyFiles, EnsureDirectoryCreatesParentsAndRejectsAFileInTheWay) {
  EnsureDirectory(Path("a/b/c"));
  EXPECT_TRUE(fs::is_directory(Path("a/b/c")));
  EnsureDirectory(Path("a/b/c"));  // exists: fine
  Write("file", "x");
  EXPECT_THROW(EnsureDirectory(Path("file")), std::runtime_error);
  EXPECT_THROW(EnsureDirectory(Path("file/sub")), std::runtime_error);
}

}  // namespace
}  // namespace cleggtune
