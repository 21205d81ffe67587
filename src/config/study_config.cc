// The study config of SPEC §5, read strictly through io/yaml_reader.h.
//
// Every key is optional: a value absent from the file keeps the default that
// the struct (Scenario, ControllerConfig, ...) has in code, so the defaults
// live in one place. Range checks are done here, where the file and line are
// known; the structs' IsValid() is called afterwards as a backstop.
#include "cleggtune/config/study_config.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/file_name.h"
#include "config/yaml_reader.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;
using yaml::Range;

// Allowed names, taken from the ToString functions of the enums so that
// the list in messages cannot drift from what the parsers accept.
std::vector<std::string> PlatformNames() {
  return {ToString(PlatformMode::kDynamic), ToString(PlatformMode::kKinematic),
          ToString(PlatformMode::kCompensated)};
}
std::vector<std::string> IntegratorNames() {
  return {ToString(IntegratorMethod::kAdams), ToString(IntegratorMethod::kBdf),
          ToString(IntegratorMethod::kErk)};
}
std::vector<std::string> ControllerTypeNames() {
  return {ToString(ControllerType::kSmc), ToString(ControllerType::kSmcClegg)};
}
// Only the paper's square exists so far (SPEC §5: "later: waypoints").
const std::vector<std::string> kReferenceTypes = {"inclined_square"};

const std::vector<std::string> kTopLevelKeys = {"name", "plant", "simulation", "reference",
                                                "disturbances", "noise", "limits", "controllers",
                                                // Consumed by composition before reading; listed so
                                                // that a misspelling of it gets a "did you mean".
                                                "scenario"};

// A section given as `key:` with nothing after it means "all defaults".
bool IsAbsentOrNull(const ConfigNode& node) { return !node.IsPresent() || node.IsNull(); }

// A NUL, newline or other control character in a name reaches file names,
// CSV cells and terminal output; refuse it where the name is read.
void CheckPrintable(const ConfigNode& node, const std::string& name) {
  for (unsigned char c : name) {
    if (c < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", c);
      node.Fail(std::string("must not contain control characters (found ") + code + ")");
    }
  }
}

// Results go to results/<name>/, so a name must be one path component.
void CheckName(const ConfigNode& node, const std::string& name) {
  CheckPrintable(node, name);
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\\') != std::string::npos)
    node.Fail("must be a non-empty name without '/' (it names the results directory), got '" +
              name + "'");
}

template <int N>
Eigen::Matrix<double, N, 1> ReadVector(const ConfigNode& node, const Range& range = Range::Any()) {
  const std::vector<double> values = node.AsDoubles(N, range);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = values[i];
  return v;
}

void ReadInitialState(const ConfigNode& node, State* q0) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"x", "y", "psi", "u", "omega", "theta"});
  State& q = *q0;
  node.Read("x", &q[kX]);          // m
  node.Read("y", &q[kY]);          // m
  node.Read("psi", &q[kPsi]);      // rad
  node.Read("u", &q[kU]);          // m/s
  node.Read("omega", &q[kOmega]);  // rad/s
  if (const ConfigNode theta = node["theta"]; theta.IsPresent()) {
    q.segment<3>(kTheta1) = ReadVector<3>(theta);  // rad
  }
}

void ReadPlant(const ConfigNode& node, ManipulatorParameters* p, State* q0) {
  if (IsAbsentOrNull(node)) return;
  // `include` is consumed by composition; listed for its "did you mean".
  node.CheckKeys({"l1", "l2", "l3", "lm", "a", "b", "B", "platform", "velocity_loop_gain",
                  "initial_state", "include"});
  // Lengths (m). l2 and l3 are the arm links the Jacobian divides by in the
  // pseudoinverse; the offsets may be zero.
  node.Read("l1", &p->l1, Range::NonNegative());
  node.Read("l2", &p->l2, Range::Positive());
  node.Read("l3", &p->l3, Range::Positive());
  node.Read("lm", &p->lm, Range::NonNegative());
  node.Read("a", &p->a, Range::NonNegative());
  node.Read("b", &p->b, Range::NonNegative());
  if (const ConfigNode b = node["B"]; b.IsPresent()) {
    p->B = b.AsDoubleArray<6>();
    // B1 and B2 divide eq. 9.
    b[0].AsDouble(Range::Positive());
    b[1].AsDouble(Range::Positive());
  }
  if (const ConfigNode platform = node["platform"]; platform.IsPresent()) {
    const std::string name = platform.AsChoice(PlatformNames());
    if (!ParsePlatformMode(name, &p->platform)) platform.Fail("unknown platform '" + name + "'");
  }
  node.Read("velocity_loop_gain", &p->velocity_loop_gain, Range::Positive());  // 1/s
  ReadInitialState(node["initial_state"], q0);
}

void ReadIntegrator(const ConfigNode& node, IntegratorOptions* o) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"method", "rtol", "atol", "max_steps"});
  if (const ConfigNode method = node["method"]; method.IsPresent()) {
    const std::string name = method.AsChoice(IntegratorNames());
    if (!ParseIntegratorMethod(name, &o->method)) method.Fail("unknown method '" + name + "'");
  }
  node.Read("rtol", &o->rtol, Range::Positive());
  node.Read("atol", &o->atol, Range::Positive());
  node.Read("max_steps", &o->max_steps, Range::AtLeast(1));
}

void ReadSimulation(const ConfigNode& node, SimulationOptions* s) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"sample_time", "duration", "divergence_error", "max_samples", "integrator"});
  node.Read("sample_time", &s->sample_time, Range::Positive());  // s
  const ConfigNode duration = node["duration"];
  if (duration.IsPresent()) {
    // At least one sample: N = duration / Ts >= 1.
    s->duration = duration.AsDouble(Range::AtLeast(s->sample_time, "simulation.sample_time"));
  } else if (!(s->duration >= s->sample_time)) {
    node["sample_time"].Fail("must be <= simulation.duration (" + yaml::FormatNumber(s->duration) +
                             "), got " + yaml::FormatNumber(s->sample_time));
  }
  node.Read("divergence_error", &s->divergence_error, Range::Positive());  // m
  node.Read("max_samples", &s->max_samples, Range::AtLeast(1));
  ReadIntegrator(node["integrator"], &s->integrator);
  // N = duration / Ts must be a whole number the run can honour (a duration
  // of 1e17 s once ran one sample and reported all metrics 0 as "ok").
  if (const std::string why = s->SampleCountError(); !why.empty()) {
    // Point at the key written in the file being read (a study that
    // overrides its scenario's sample_time is told about its own line).
    // (ConfigNode is never reassigned: yaml-cpp's Node::operator= writes
    // through to the node it refers to.)
    const std::vector<std::string> keys = {"duration", "sample_time", "max_samples"};
    std::string chosen;
    for (const std::string& key : keys) {
      if (node.Has(key) && chosen.empty()) chosen = key;
    }
    for (const std::string& key : keys) {
      if (node.Has(key) && node[key].file() == node.file()) {
        chosen = key;
        break;
      }
    }
    if (chosen.empty()) node.Fail(why);
    node[chosen].Fail(why);
  }
}

void ReadReference(const ConfigNode& node, ReferenceOptions* r) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"type", "side", "tilt_deg", "edge_time"});
  if (const ConfigNode type = node["type"]; type.IsPresent())
    r->type = type.AsChoice(kReferenceTypes);
  node.Read("side", &r->side, Range::Positive());            // m
  node.Read("tilt_deg", &r->tilt_deg);                       // deg
  node.Read("edge_time", &r->edge_time, Range::Positive());  // s
}

std::vector<Disturbance> ReadDisturbances(const ConfigNode& node) {
  std::vector<Disturbance> out;
  if (node.IsNull()) return out;  // `disturbances:` with nothing: none
  for (const ConfigNode& item : node.Items()) {
    item.CheckKeys({"start", "end", "input"});
    Disturbance d;
    item.Read("start", &d.start);  // s
    if (const ConfigNode end = item["end"]; end.IsPresent()) {
      // [start, end): end == start is an empty window, not an error.
      d.end = end.AsDouble(Range::AtLeast(d.start, "start"));
    } else if (!(d.end >= d.start)) {
      item["start"].Fail("must be <= end (" + yaml::FormatNumber(d.end) + "), got " +
                         yaml::FormatNumber(d.start));
    }
    if (const ConfigNode input = item["input"]; input.IsPresent())
      d.input = ReadVector<kInputSize>(input);
    out.push_back(d);
  }
  return out;
}

void ReadNoise(const ConfigNode& node, NoiseOptions* n) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"position_std", "seed"});
  node.Read("position_std", &n->position_std, Range::NonNegative());  // m
  node.Read("seed", &n->seed);
}

ControllerConfig ReadController(const ConfigNode& node) {
  node.CheckKeys({"name", "type", "lambda1", "kD", "delta", "K_Cl", "reset_filter_window",
                  "sigma_min", "damping"});
  ControllerConfig c;
  if (const ConfigNode name = node["name"]; name.IsPresent()) {
    c.name = name.AsString();
    if (c.name.empty()) name.Fail("must be a non-empty name");
    CheckPrintable(name, c.name);
  }
  if (const ConfigNode type = node["type"]; type.IsPresent()) {
    const std::string name = type.AsChoice(ControllerTypeNames());
    if (!ParseControllerType(name, &c.type)) type.Fail("unknown type '" + name + "'");
  }
  node.Read("lambda1", &c.lambda1, Range::Positive());  // 1/s
  node.Read("kD", &c.k_d, Range::NonNegative());        // m/s
  node.Read("delta", &c.delta, Range::Positive());      // m
  if (const ConfigNode k_cl = node["K_Cl"]; k_cl.IsPresent()) {
    // Silently ignoring it would let a user believe an SMC run used a reset.
    if (c.type != ControllerType::kSmcClegg)
      k_cl.Fail(std::string("K_Cl applies only to smc_clegg; controller '") + c.name +
                "' has type " + ToString(c.type));
    c.k_cl = k_cl.AsDouble(Range::UnitInterval());
  }
  node.Read("reset_filter_window", &c.reset_filter_window, Range::AtLeast(1));  // samples
  node.Read("sigma_min", &c.sigma_min, Range::NonNegative());
  node.Read("damping", &c.damping, Range::Positive());  // m
  return c;
}

// SPEC §5's two paper controllers (their gains are the struct defaults).
std::vector<ControllerConfig> DefaultControllers() {
  ControllerConfig smc;
  smc.name = "SMC";
  smc.type = ControllerType::kSmc;
  ControllerConfig clegg;
  clegg.name = "SMC+Clegg";
  clegg.type = ControllerType::kSmcClegg;
  return {smc, clegg};
}

std::vector<ControllerConfig> ReadControllers(const ConfigNode& node) {
  const std::vector<ConfigNode> items = node.Items();
  if (items.empty()) node.Fail("expected at least one controller, got an empty list");
  std::vector<ControllerConfig> out;
  std::map<std::string, int> first_line;
  // Per-controller files are named SafeFileName(name): two names that map to
  // the same file (A/B and A_B) would overwrite each other's results.
  std::map<std::string, std::string> by_file_name;
  for (const ConfigNode& item : items) {
    out.push_back(ReadController(item));
    const std::string& name = out.back().name;
    const ConfigNode at = item.Has("name") ? item["name"] : item;
    const auto [where, inserted] = first_line.emplace(name, item.line());
    if (!inserted) {
      // Results and `tune:` refer to controllers by name.
      at.Fail("duplicate controller name '" + name + "' (first used on line " +
              std::to_string(where->second) + "); names must be unique");
    }
    const auto [same, fresh] = by_file_name.emplace(SafeFileName(name), name);
    if (!fresh) {
      at.Fail("controller names '" + same->second + "' and '" + name +
              "' both give the file name '" + same->first +
              "' (characters other than letters, digits, '-', '_' and '.' become '_'); rename one");
    }
  }
  return out;
}

// ---- ToYaml helpers ----

std::string Num(double v) { return yaml::FormatNumber(v); }

template <typename Vector>
std::string List(const Vector& v) {
  std::string out = "[";
  for (int i = 0; i < static_cast<int>(v.size()); ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

}  // namespace

yaml::ComposeOptions StudyComposeOptions() {
  yaml::ComposeOptions options;
  options.base_key = "scenario";
  options.include_keys = {"plant"};
  options.kind = "study file";
  return options;
}

yaml::ConfigNode LoadStudyDocument(const std::string& path) {
  return yaml::LoadComposed(path, StudyComposeOptions());
}

yaml::ConfigNode ParseStudyDocument(const std::string& text, const std::string& file_label) {
  return yaml::ParseComposed(text, file_label, StudyComposeOptions());
}

StudyConfig ReadStudyConfig(const yaml::ConfigNode& root,
                            const std::vector<std::string>& extra_top_level_keys) {
  if (root.IsNull()) throw ConfigError(root.file(), 0, "", "the study file is empty");
  if (!root.IsMap())
    root.Fail("expected a map of study keys (name, plant, simulation, ...), got " +
              root.Describe());
  std::vector<std::string> allowed = kTopLevelKeys;
  allowed.insert(allowed.end(), extra_top_level_keys.begin(), extra_top_level_keys.end());
  root.CheckKeys(allowed);

  StudyConfig study;
  study.path = root.file();
  Scenario& s = study.scenario;
  if (const ConfigNode name = root["name"]; name.IsPresent()) {
    s.name = name.AsString();
    CheckName(name, s.name);
  }
  ReadPlant(root["plant"], &s.plant, &s.initial_state);
  ReadSimulation(root["simulation"], &s.simulation);
  ReadReference(root["reference"], &s.reference);
  // Absent: the default single disturbance; an empty list: none.
  if (const ConfigNode d = root["disturbances"]; d.IsPresent())
    s.disturbances = ReadDisturbances(d);
  ReadNoise(root["noise"], &s.noise);
  if (const ConfigNode limits = root["limits"]; limits.IsPresent() && !limits.IsNull()) {
    // Symmetric saturation |U_i| <= limit_i, so each must be > 0.
    s.limits = ReadVector<kInputSize>(limits, Range::Positive());
  }
  study.controllers =
      root.Has("controllers") ? ReadControllers(root["controllers"]) : DefaultControllers();

  // The moving-average window is allocated per run: it cannot exceed the
  // run's N samples (a window of 1e9 once aborted with std::bad_alloc).
  const long n = s.simulation.NumSamples();
  const std::vector<ConfigNode> items =
      root.Has("controllers") ? root["controllers"].Items() : std::vector<ConfigNode>{};
  for (std::size_t i = 0; i < study.controllers.size(); ++i) {
    if (study.controllers[i].reset_filter_window > n) {
      const ConfigNode at = i < items.size() && items[i].Has("reset_filter_window")
                                ? items[i]["reset_filter_window"]
                                : root;
      at.Fail("must be at most the run's " + std::to_string(n) + " samples (duration / sample_time), got " +
              std::to_string(study.controllers[i].reset_filter_window));
    }
  }

  // Backstop: the checks above should have caught everything IsValid knows.
  std::string error;
  if (!s.IsValid(&error)) throw ConfigError(root.file(), 0, "", error);
  for (const ControllerConfig& c : study.controllers) {
    if (!c.IsValid(&error)) throw ConfigError(root.file(), 0, "controllers", error);
  }
  return study;
}

StudyConfig LoadStudyConfig(const std::string& path) { return LoadStudyConfig(path, {}); }

StudyConfig LoadStudyConfig(const std::string& path,
                            const std::vector<std::string>& extra_top_level_keys) {
  return ReadStudyConfig(LoadStudyDocument(path), extra_top_level_keys);
}

StudyConfig ParseStudyConfig(const std::string& yaml_text, const std::string& file_label) {
  StudyConfig study = ReadStudyConfig(ParseStudyDocument(yaml_text, file_label));
  study.path.clear();  // not read from a file
  return study;
}

std::string ToYaml(const StudyConfig& study) {
  const Scenario& s = study.scenario;
  const ManipulatorParameters& p = s.plant;
  const State& q = s.initial_state;
  const IntegratorOptions& integ = s.simulation.integrator;
  std::ostringstream out;
  out << "# Fully resolved study config (every default written out); cleggtune reads it back.\n";
  out << "name: " << yaml::QuoteString(s.name) << "\n";
  out << "plant:\n"
      << "  l1: " << Num(p.l1) << "  # m\n"
      << "  l2: " << Num(p.l2) << "  # m\n"
      << "  l3: " << Num(p.l3) << "  # m\n"
      << "  lm: " << Num(p.lm) << "  # m\n"
      << "  a: " << Num(p.a) << "  # m\n"
      << "  b: " << Num(p.b) << "  # m\n"
      << "  B: " << List(p.B) << "  # eq. 9, SI units\n"
      << "  platform: " << ToString(p.platform) << "\n"
      << "  velocity_loop_gain: " << Num(p.velocity_loop_gain) << "  # 1/s\n"
      << "  initial_state: {x: " << Num(q[kX]) << ", y: " << Num(q[kY]) << ", psi: " << Num(q[kPsi])
      << ", u: " << Num(q[kU]) << ", omega: " << Num(q[kOmega])
      << ", theta: " << List(Eigen::Vector3d(q.segment<3>(kTheta1))) << "}  # m, rad, m/s, rad/s\n";
  out << "simulation:\n"
      << "  sample_time: " << Num(s.simulation.sample_time) << "  # s\n"
      << "  duration: " << Num(s.simulation.duration) << "  # s\n"
      << "  divergence_error: " << Num(s.simulation.divergence_error) << "  # m\n"
      << "  max_samples: " << s.simulation.max_samples << "\n"
      << "  integrator: {method: " << ToString(integ.method) << ", rtol: " << Num(integ.rtol)
      << ", atol: " << Num(integ.atol) << ", max_steps: " << integ.max_steps << "}\n";
  out << "reference:\n"
      << "  type: " << yaml::QuoteString(s.reference.type) << "\n"
      << "  side: " << Num(s.reference.side) << "  # m\n"
      << "  tilt_deg: " << Num(s.reference.tilt_deg) << "  # deg\n"
      << "  edge_time: " << Num(s.reference.edge_time) << "  # s\n";
  if (s.disturbances.empty()) {
    out << "disturbances: []\n";
  } else {
    out << "disturbances:  # added to U on [start, end) s\n";
    for (const Disturbance& d : s.disturbances)
      out << "  - {start: " << Num(d.start) << ", end: " << Num(d.end)
          << ", input: " << List(d.input) << "}\n";
  }
  out << "noise: {position_std: " << Num(s.noise.position_std) << ", seed: " << s.noise.seed
      << "}  # m\n";
  if (s.limits) {
    out << "limits: " << List(*s.limits) << "  # |U_i| <= limit_i\n";
  } else {
    out << "limits: null  # no saturation\n";
  }
  if (study.controllers.empty()) {
    out << "controllers: []\n";
  } else {
    out << "controllers:\n";
    for (const ControllerConfig& c : study.controllers) {
      out << "  - {name: " << yaml::QuoteString(c.name) << ", type: " << ToString(c.type)
          << ", lambda1: " << Num(c.lambda1) << ", kD: " << Num(c.k_d)
          << ", delta: " << Num(c.delta);
      // K_Cl is an error on an smc controller, so it is written only where it applies.
      if (c.type == ControllerType::kSmcClegg) out << ", K_Cl: " << Num(c.k_cl);
      out << ", reset_filter_window: " << c.reset_filter_window
          << ", sigma_min: " << Num(c.sigma_min) << ", damping: " << Num(c.damping) << "}\n";
    }
  }
  return out.str();
}

}  // namespace cleggtune
