// The ROS 2 parameter file of `pick --ros2-params` carries everything the
// law and its task need, and reads back (ReadRos2ParameterFile) to the same
// controller, geometry, sample time, reference, initial state and limits,
// bit for bit. The picks run the built CLI on a results directory written
// here (a study with every controller type and values off the defaults, one
// front row per controller with gains of 17 significant digits). Malformed
// files name the file, line and parameter.
#include "cleggtune/study/ros2_parameters.h"

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/front_file.h"
#include "schema/json_archive.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

// A value off the default in its last bits: x (1 + k eps).
double Odd(double x, int k) { return x * (1.0 + k * 2.220446049250313e-16) + 1e-17 * k; }

// A study with one controller of every registered type, and the task off
// every default the file must carry.
StudyConfig OddStudy() {
  StudyConfig s;
  s.scenario.name = "ros2_fixture";
  ManipulatorParameters& p = s.scenario.plant;
  p.l1 = Odd(0.41, 1);
  p.l2 = Odd(0.26, 2);
  p.l3 = Odd(0.24, 3);
  p.lm = Odd(0.19, 4);
  p.a = Odd(0.12, 5);
  p.b = Odd(0.14, 6);
  s.scenario.initial_state << Odd(0.1, 1), Odd(-0.2, 2), Odd(0.3, 3), 0, 0, Odd(0.1, 4), Odd(0.7, 5), Odd(-1.4, 6);
  s.scenario.simulation.sample_time = 0.005;
  s.scenario.simulation.duration = 20.0;
  s.scenario.reference.side = Odd(0.7, 7);
  s.scenario.reference.tilt_deg = Odd(15.3, 8);
  s.scenario.reference.edge_time = 5.0;
  s.scenario.limits = (Input() << 1.5, 2.25, Odd(3.0, 9), 3.0, 3.0).finished();
  s.controllers.clear();
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    ControllerConfig c;
    c.name = "C " + t.name;  // a space: the name is quoted in YAML
    c.type = t.name;
    c.reset_filter_window = 7;
    c.sigma_min = Odd(0.0012, 10);
    c.damping = Odd(0.011, 11);
    s.controllers.push_back(c);
  }
  return s;
}

// Front rows' gains: every tunable gain of each type drawn inside its
// default range, in full precision.
tuning::FrontTable OneRowFront(const ControllerTypeInfo& type, std::mt19937_64* rng) {
  tuning::FrontTable t;
  t.gain_names = {"lambda1", "kD", "delta", "K_Cl", "pole", "gamma", "k1", "k2"};
  for (const std::string& m : MetricNames()) t.metric_names.push_back(m);
  tuning::FrontRow row;
  row.rank = 1;
  row.gains.assign(t.gain_names.size(), std::numeric_limits<double>::quiet_NaN());
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  for (std::size_t g = 0; g < t.gain_names.size(); ++g) {
    for (const TunableGain& tg : type.tunable) {
      if (tg.name == t.gain_names[g]) row.gains[g] = tg.min + (tg.max - tg.min) * unit(*rng);
    }
  }
  row.metrics.assign(t.metric_names.size(), 0.5);
  row.subproblem = "fixture";
  t.rows.push_back(row);
  return t;
}

class Ros2Parameters : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing_util::FreshTestDirectory("cleggtune-ros2-parameters");
    results_ = root_ / "results";
    fs::create_directories(results_);
    fs::create_directories(root_ / "out");
    study_ = OddStudy();
    WriteText(results_ / "study.yaml", ToYaml(study_));
    std::mt19937_64 rng(22);
    for (const ControllerConfig& c : study_.controllers)
      WriteText(results_ / ("front_" + SafeFileName(c.name) + ".csv"),
                tuning::FrontTableCsv(OneRowFront(*FindControllerType(c.type), &rng)));
  }
  void TearDown() override { fs::remove_all(root_); }

  // `pick --rank 1 --ros2-params NODE` of controller `c`: the ROS 2 file.
  fs::path Pick(const ControllerConfig& c, const std::string& node) {
    const fs::path out = root_ / "out" / (c.type + ".yaml");
    const Output o = RunCli("pick '" + results_.string() + "' --controller '" + c.name + "' --rank 1 --out '" +
                                out.string() + "' --ros2-params " + node,
                            root_);
    EXPECT_EQ(o.code, 0) << o.err;
    return root_ / "out" / (c.type + "_ros2_params.yaml");
  }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = root_ / name;
    WriteText(p, text);
    return p;
  }

  fs::path root_, results_;
  StudyConfig study_;
};

void ExpectSameController(const ControllerConfig& a, const ControllerConfig& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.type, b.type);
  for (const ControllerKey& key : FindControllerType(a.type)->keys) {
    if (std::holds_alternative<int ControllerConfig::*>(key.member)) {
      const auto m = std::get<int ControllerConfig::*>(key.member);
      EXPECT_EQ(a.*m, b.*m) << a.type << " " << key.name;
    } else {
      const auto m = std::get<double ControllerConfig::*>(key.member);
      EXPECT_EQ(Bits(a.*m), Bits(b.*m)) << a.type << " " << key.name << ": " << a.*m << " vs " << b.*m;
    }
  }
}

TEST_F(Ros2Parameters, PicksFileReadsBackToTheSameLawAndTaskBitForBit) {
  for (const ControllerConfig& c : study_.controllers) {
    SCOPED_TRACE(c.type);
    const fs::path ros = Pick(c, "robot_" + c.type);
    const fs::path picked = root_ / "out" / (c.type + ".yaml");
    ASSERT_TRUE(fs::exists(ros));
    EXPECT_TRUE(LooksLikeRos2ParameterFile(ros.string()));
    EXPECT_FALSE(LooksLikeRos2ParameterFile(picked.string()));

    const StudyConfig expected = LoadStudyConfig(picked.string());  // pick's study: the picked gains
    const StudyConfig got = ReadRos2ParameterFile(ros.string());
    EXPECT_EQ(got.path, ros.string());
    ASSERT_EQ(got.controllers.size(), 1u);
    ExpectSameController(got.controllers[0], expected.controllers.at(0));
    // The front row's gains, not the study's.
    EXPECT_NE(Bits(got.controllers[0].lambda1), Bits(c.lambda1));

    const Scenario& e = expected.scenario;
    const Scenario& g = got.scenario;
    EXPECT_EQ(Bits(g.simulation.sample_time), Bits(e.simulation.sample_time));
    for (auto m : {&ManipulatorParameters::l1, &ManipulatorParameters::l2, &ManipulatorParameters::l3,
                   &ManipulatorParameters::lm, &ManipulatorParameters::a, &ManipulatorParameters::b})
      EXPECT_EQ(Bits(g.plant.*m), Bits(e.plant.*m));
    for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(Bits(g.initial_state[i]), Bits(e.initial_state[i])) << i;
    ASSERT_TRUE(g.limits.has_value());
    for (int i = 0; i < kInputSize; ++i) EXPECT_EQ(Bits((*g.limits)[i]), Bits((*e.limits)[i])) << i;
    // Every reference key, whatever keys ReferenceOptions declares (the JSON
    // of a double is its shortest round-trip text: equal text, equal bits).
    EXPECT_EQ(config::ToJson(g.reference).dump(), config::ToJson(e.reference).dump());

    // Every other key at its default: the default scenario with the carried
    // keys set is the scenario read (the run's duration aside).
    Scenario d;
    d.name = "robot_" + c.type;
    d.plant.l1 = e.plant.l1, d.plant.l2 = e.plant.l2, d.plant.l3 = e.plant.l3;
    d.plant.lm = e.plant.lm, d.plant.a = e.plant.a, d.plant.b = e.plant.b;
    d.initial_state = e.initial_state;
    d.simulation.sample_time = e.simulation.sample_time;
    d.simulation.duration = g.simulation.duration;
    d.reference = e.reference;
    d.limits = e.limits;
    EXPECT_EQ(config::ToJson(g).dump(), config::ToJson(d).dump());
    EXPECT_EQ(g.name, "robot_" + c.type);
    EXPECT_DOUBLE_EQ(g.simulation.duration, 40.0);
  }
}

TEST_F(Ros2Parameters, TheFileIsTypedForRos2AndNamesTheNode) {
  const ControllerConfig& c = study_.controllers.at(0);
  const fs::path ros = Pick(c, "/arm/clegg_controller");
  const std::string text = ReadText(ros);
  const YAML::Node y = YAML::Load(text);
  ASSERT_TRUE(y["/arm/clegg_controller"]["ros__parameters"].IsMap()) << text;
  const YAML::Node p = y["/arm/clegg_controller"]["ros__parameters"];
  EXPECT_EQ(p["controller_name"].as<std::string>(), c.name);
  EXPECT_EQ(p["controller_type"].as<std::string>(), c.type);
  // Doubles carry a '.' or an exponent (ROS 2 types a parameter from its
  // literal), integers none; list items too.
  for (const char* key : {"lambda1", "sigma_min", "damping", "sample_time"})
    EXPECT_NE(p[key].Scalar().find_first_of(".e"), std::string::npos) << key << ": " << p[key].Scalar();
  EXPECT_EQ(p["reset_filter_window"].Scalar(), "7");
  for (const char* key : {"l1", "l2", "l3", "lm", "a", "b"})
    EXPECT_NE(p["plant"][key].Scalar().find('.'), std::string::npos) << key;
  for (const YAML::Node& item : p["plant"]["initial_state"]["theta"])
    EXPECT_NE(item.Scalar().find_first_of(".e"), std::string::npos) << item.Scalar();
  ASSERT_EQ(p["limits"].size(), 5u);
  EXPECT_EQ(p["limits"][0].Scalar(), "1.5");
  EXPECT_EQ(p["limits"][3].Scalar(), "3.0");
  EXPECT_EQ(p["reference"]["edge_time"].Scalar(), "5.0");
  EXPECT_EQ(p["reference"]["type"].as<std::string>(), "inclined_square");
  // A study without limits: the key is left out (ROS 2 has no null), and
  // the file reads back without limits.
  study_.scenario.limits.reset();
  WriteText(results_ / "study.yaml", ToYaml(study_));
  const fs::path unlimited = Pick(c, "clegg");
  EXPECT_FALSE(YAML::LoadFile(unlimited.string())["clegg"]["ros__parameters"]["limits"]) << ReadText(unlimited);
  EXPECT_FALSE(ReadRos2ParameterFile(unlimited.string()).scenario.limits.has_value());
}

// ROS 2 names nested maps with dots: `plant.l1: x` under ros__parameters is
// the parameter of `plant: {l1: x}`. The same file written flat reads the same.
TEST_F(Ros2Parameters, DottedNamesReadLikeNestedMaps) {
  const ControllerConfig& c = study_.controllers.at(1);
  const fs::path nested = Pick(c, "n");
  std::string flat = "n:\n  ros__parameters:\n";
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& m,
                                                                        const std::string& prefix) {
    for (const auto& kv : m) {
      const std::string name = prefix + kv.first.Scalar();
      if (kv.second.IsMap()) {
        walk(kv.second, name + ".");
      } else {
        YAML::Emitter e;
        e << YAML::Flow << kv.second;
        flat += "    " + name + ": " + e.c_str() + "\n";
      }
    }
  };
  walk(YAML::LoadFile(nested.string())["n"]["ros__parameters"], "");
  const fs::path flat_file = Write("flat.yaml", flat);
  const StudyConfig a = ReadRos2ParameterFile(nested.string());
  const StudyConfig b = ReadRos2ParameterFile(flat_file.string());
  EXPECT_EQ(config::ToJson(b).dump(), config::ToJson(a).dump()) << flat;
  EXPECT_NE(flat.find("    plant.initial_state.theta: ["), std::string::npos) << flat;
}

TEST_F(Ros2Parameters, DetectionIsTrueOnlyForAParameterFile) {
  const fs::path ros = Pick(study_.controllers.at(0), "n");
  EXPECT_TRUE(LooksLikeRos2ParameterFile(ros.string()));
  EXPECT_FALSE(LooksLikeRos2ParameterFile((results_ / "study.yaml").string()));
  EXPECT_FALSE(LooksLikeRos2ParameterFile((fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/paper.yaml").string()));
  EXPECT_FALSE(LooksLikeRos2ParameterFile((root_ / "absent.yaml").string()));
  EXPECT_FALSE(LooksLikeRos2ParameterFile(Write("broken.yaml", "n: {ros__parameters: [\n").string()));
  EXPECT_FALSE(LooksLikeRos2ParameterFile(Write("list.yaml", "- ros__parameters: {}\n").string()));
  EXPECT_TRUE(LooksLikeRos2ParameterFile(Write("wild.yaml", "/**:\n  ros__parameters: {}\n").string()));
}

// The committed picks: the ROS 2 file beside each picked study gives its
// controller and task (the file is what pick writes today).
TEST(Ros2ParametersCommitted, CommittedPicksReadBackToTheirStudies) {
  const fs::path dir = fs::path(CLEGGTUNE_SOURCE_DIR) / "results/robust_paper_pick";
  for (const char* stem : {"smc_knee", "smc_clegg_knee"}) {
    SCOPED_TRACE(stem);
    const fs::path ros = dir / (std::string(stem) + "_ros2_params.yaml");
    ASSERT_TRUE(LooksLikeRos2ParameterFile(ros.string()));
    const StudyConfig got = ReadRos2ParameterFile(ros.string());
    const StudyConfig expected = LoadStudyConfig((dir / (std::string(stem) + ".yaml")).string());
    ASSERT_EQ(got.controllers.size(), 1u);
    ExpectSameController(got.controllers[0], expected.controllers.at(0));
    EXPECT_EQ(Bits(got.scenario.simulation.sample_time), Bits(expected.scenario.simulation.sample_time));
    EXPECT_EQ(Bits(got.scenario.plant.a), Bits(expected.scenario.plant.a));
    EXPECT_EQ(config::ToJson(got.scenario.reference).dump(), config::ToJson(expected.scenario.reference).dump());
  }
}

// ---- malformed files: the file, the line and the parameter -----------------

// A hand-written file, nested and dotted names mixed; line numbers as shown.
const std::vector<std::string> kBase = {
    "n:",                          // 1
    "  ros__parameters:",          // 2
    "    controller_type: smc",    // 3
    "    lambda1: 2.0",            // 4
    "    kD: 0.5",                 // 5
    "    delta: 0.1",              // 6
    "    reset_filter_window: 5",  // 7
    "    sigma_min: 0.001",        // 8
    "    damping: 0.01",           // 9
    "    sample_time: 0.01",       // 10
    "    plant.l1: 0.4",           // 11
    "    plant.l2: 0.25",          // 12
    "    plant:",                  // 13
    "      l3: 0.25",              // 14
    "      lm: 0.2",               // 15
    "      a: 0.13",               // 16
    "      b: 0.13",               // 17
};

std::string Text(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// kBase with line `line` (1-based) replaced (or removed when `with` is empty,
// or appended at the end when `line` is 0).
std::string Edited(int line, const std::string& with) {
  std::vector<std::string> lines = kBase;
  if (line == 0) {
    lines.push_back(with);
  } else if (with.empty()) {
    lines.erase(lines.begin() + (line - 1));
  } else {
    lines[static_cast<std::size_t>(line - 1)] = with;
  }
  return Text(lines);
}

TEST_F(Ros2Parameters, AHandWrittenFileWithTheRequiredKeysReads) {
  const StudyConfig s = ReadRos2ParameterFile(Write("base.yaml", Text(kBase)).string());
  ASSERT_EQ(s.controllers.size(), 1u);
  EXPECT_EQ(s.controllers[0].name, "smc");  // no controller_name: its type
  EXPECT_EQ(s.controllers[0].lambda1, 2.0);
  EXPECT_EQ(s.scenario.plant.l2, 0.25);
  EXPECT_EQ(s.scenario.plant.b, 0.13);
  EXPECT_EQ(config::ToJson(s.scenario.reference).dump(), config::ToJson(ReferenceOptions{}).dump());
  // A sample time that does not divide the default 40 s is fine: the run's
  // length is not the law's business.
  EXPECT_EQ(ReadRos2ParameterFile(Write("odd_ts.yaml", Edited(10, "    sample_time: 0.003")).string())
                .scenario.simulation.sample_time,
            0.003);
}

TEST_F(Ros2Parameters, MalformedFilesNameTheFileLineAndParameter) {
  struct Case {
    std::string text;
    std::string where;  // "FILE:LINE: KEY:" after the file
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {Edited(4, "    lambda1: -1.0"), ":4: n.ros__parameters.lambda1: ", {"must be > 0", "-1"}},
      {Edited(4, "    lamda1: 2.0"), ":4: n.ros__parameters.lamda1: ", {"unknown key (did you mean 'lambda1'?)"}},
      {Edited(4, "    lambda1: \"2.0\""), ":4: n.ros__parameters.lambda1: ", {"quoted string"}},
      {Edited(12, "    plant.l2: -0.25"), ":12: n.ros__parameters.plant.l2: ", {"must be > 0"}},
      {Edited(14, "      l3: [0.25]"), ":14: n.ros__parameters.plant.l3: ", {"expected a number"}},
      {Edited(11, "    l1: 0.4"), ":11: n.ros__parameters.l1: ", {"did you mean 'plant.l1'?"}},
      {Edited(0, "    K_Cl: 0.5"), ":18: n.ros__parameters.K_Cl: ", {"K_Cl applies only to", "not to type smc"}},
      {Edited(5, ""), ":2: n.ros__parameters: ", {"missing key 'kD'"}},
      {Edited(10, ""), ":2: n.ros__parameters: ", {"missing key 'sample_time'"}},
      {Edited(3, ""), ":2: n.ros__parameters: ", {"missing key 'controller_type'"}},
      {Edited(3, "    controller_type: smc_cleg"), ":3: n.ros__parameters.controller_type: ", {"smc_clegg"}},
      {Edited(0, "      l1: 0.5"), ":18: n.ros__parameters.plant.l1: ", {"given twice (first on line 11)"}},
      {Edited(0, "    reference.type: square"), ":18: n.ros__parameters.reference.type: ", {"inclined_square"}},
      {Edited(0, "    plant.initial_state.theta: [0.0, 1.0]"), ":18: n.ros__parameters.plant.initial_state.theta: ",
       {"3 numbers"}},
      {Edited(0, "    reference.side:"), ":18: n.ros__parameters.reference.side: ", {"has no value"}},
      {Edited(0, "    limits: [1.0, 1.0, 1.0, 1.0, -1.0]"), ":18: n.ros__parameters.limits", {"must be > 0"}},
      {Edited(0, "m:\n  ros__parameters: {controller_type: smc}"), ":18: m: ", {"a second node's parameters"}},
      {Edited(2, "  parameters:"), ":1: n: ", {"ros__parameters"}},
      {Edited(10, "    sample_time: 0"), ":10: n.ros__parameters.sample_time: ", {"must be > 0"}},
  };
  for (const Case& c : cases) {
    const fs::path p = Write("bad.yaml", c.text);
    try {
      ReadRos2ParameterFile(p.string());
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_CONTAINS(what, p.string() + c.where) << c.text;
      for (const std::string& s : c.says) EXPECT_CONTAINS(what, s) << c.text;
    }
  }
}

}  // namespace
}  // namespace cleggtune
