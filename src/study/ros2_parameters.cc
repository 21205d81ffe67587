// The ROS 2 parameter file of one controller: its writer (pick) and its
// reader (the runtime's loader), one format.
//
// The names under ros__parameters are the study's own: the controller's keys
// as in an item of `controllers:` (name and type as controller_name and
// controller_type) and sample_time (simulation.sample_time), then the study
// key paths the law's task needs (CarriedKeys: the geometry,
// plant.initial_state, reference.*, limits), taken from the key declarations
// (StudyKeys), so a key added to the reference is carried without an edit
// here.
//
// The reader checks the file's shape and names here (one node, no unknown
// or missing parameter, no name given twice, dotted and nested names alike),
// then writes the parameters as the study document they stand for, each
// value in its own source text (a quoted scalar stays quoted), and reads that
// with the study reader: the types, ranges and rules are the study's, and a
// message about a line of that document is re-pointed to the file's line and
// parameter.
#include "cleggtune/study/ros2_parameters.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <exception>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/did_you_mean.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/model/kinematics.h"
#include "cleggtune/schema/names.h"
#include "schema/json_archive.h"
#include "schema/yaml_reader.h"
#include "study/ros2_parameters_writer.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;

constexpr const char* kParameters = "ros__parameters";
constexpr const char* kNameKey = "controller_name";
constexpr const char* kTypeKey = "controller_type";
// The controller's period, the study's simulation.sample_time: a parameter
// of the controller's own, beside its gains.
constexpr const char* kSampleTime = "sample_time";

// The study keys the file carries besides the controller's and its period:
// these paths and everything below them.
constexpr const char* kCarried[] = {"plant.l1", "plant.l2", "plant.l3",           "plant.lm", "plant.a",
                                    "plant.b",  "plant.initial_state", "reference", "limits"};
// What the law cannot do without, besides the controller's keys (the others
// default when absent).
constexpr const char* kRequired[] = {kSampleTime, "plant.l1", "plant.l2", "plant.l3", "plant.lm", "plant.a", "plant.b"};

constexpr std::size_t kNoSource = static_cast<std::size_t>(-1);

bool Below(const std::string& path, const std::string& prefix) {
  return path == prefix || path.rfind(prefix + ".", 0) == 0;
}

bool IsList(const KeyDoc& key) { return key.type.rfind("list", 0) == 0; }

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', from)) {
    parts.push_back(path.substr(from, dot - from));
    from = dot + 1;
  }
  parts.push_back(path.substr(from));
  return parts;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The carried study keys that are parameters (not maps, not the items of a
// list of maps), in declaration order.
const std::vector<KeyDoc>& CarriedKeys() {
  static const std::vector<KeyDoc> keys = [] {
    std::vector<KeyDoc> out;
    for (const KeyDoc& k : StudyKeys()) {
      if (k.type.rfind("map", 0) == 0 || k.path.find("[]") != std::string::npos) continue;
      for (const char* carried : kCarried) {
        if (Below(k.path, carried)) {
          out.push_back(k);
          break;
        }
      }
    }
    return out;
  }();
  return keys;
}

// ---- nested block YAML with the source of every line ----------------------

struct Entry {
  std::vector<std::string> path;  // nested keys
  std::string value;              // the text after "key: " ("" for a block list)
  std::vector<std::pair<std::string, std::size_t>> items;  // a block list: (text, source)
  bool block_list = false;
  std::string comment;            // trailing, "" for none
  std::size_t source = kNoSource; // the caller's index for the line
};

class Lines {
 public:
  void Add(const std::string& text, std::size_t source) {
    text_ += text + "\n";
    sources_.push_back(source);
  }
  const std::string& text() const { return text_; }
  // The source of 1-based `line`, or kNoSource.
  std::size_t SourceOf(int line) const {
    return line >= 1 && static_cast<std::size_t>(line) <= sources_.size() ? sources_[static_cast<std::size_t>(line) - 1]
                                                                           : kNoSource;
  }

 private:
  std::string text_;
  std::vector<std::size_t> sources_;
};

// `entries` (each map's entries consecutive, as in declaration order) as
// nested block maps indented by `indent` spaces; a map's header line has
// the source of its first entry.
void EmitNested(const std::vector<Entry>& entries, int indent, Lines* out) {
  std::vector<std::string> open;
  const auto pad = [&](std::size_t depth) { return std::string(static_cast<std::size_t>(indent) + 2 * depth, ' '); };
  for (const Entry& e : entries) {
    std::size_t common = 0;
    while (common < open.size() && common + 1 < e.path.size() && open[common] == e.path[common]) ++common;
    open.resize(common);
    for (std::size_t d = common; d + 1 < e.path.size(); ++d) {
      out->Add(pad(d) + e.path[d] + ":", e.source);
      open.push_back(e.path[d]);
    }
    const std::size_t depth = e.path.size() - 1;
    std::string line = pad(depth) + e.path.back() + ":";
    if (!e.block_list) line += " " + e.value;
    if (!e.comment.empty()) line += "  # " + e.comment;
    out->Add(line, e.source);
    for (const auto& [text, source] : e.items) out->Add(pad(depth + 1) + "- " + text, source);
  }
}

// ---- the writer ------------------------------------------------------------

// A double as a literal that ROS 2 reads as a double: always with a '.' or
// an exponent, the shortest form that reads back to the same bits.
std::string RosDouble(double v) {
  std::string s = yaml::FormatNumber(v);  // "28", "0.8", "1.0e-05", ".inf"
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// A declared value (JsonArchive's) as a ROS 2 parameter literal; nullopt for
// an unset optional. A list ROS 2 cannot type (empty, of maps, mixed) is
// written as a string holding the list in flow YAML, which the reader reads
// back as the list.
std::optional<std::string> RosValue(const nlohmann::json& j) {
  if (j.is_null()) return std::nullopt;
  if (j.is_number_float()) return RosDouble(j.get<double>());
  if (j.is_number()) return j.dump();
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_string()) return yaml::QuoteString(j.get<std::string>());
  if (j.is_array()) {
    const auto all = [&](auto pred) { return std::all_of(j.begin(), j.end(), pred); };
    const bool scalars = !j.empty() && (all([](const nlohmann::json& x) { return x.is_number_float(); }) ||
                                        all([](const nlohmann::json& x) { return x.is_number_integer(); }) ||
                                        all([](const nlohmann::json& x) { return x.is_boolean(); }) ||
                                        all([](const nlohmann::json& x) { return x.is_string(); }));
    if (!scalars) return yaml::QuoteString(j.dump());
    std::string s = "[";
    for (std::size_t i = 0; i < j.size(); ++i) s += (i ? ", " : "") + *RosValue(j[i]);
    return s + "]";
  }
  return std::nullopt;  // a map: its keys are rows of their own
}

const nlohmann::json* JsonAt(const nlohmann::json& root, const std::string& path) {
  const nlohmann::json* v = &root;
  for (const std::string& part : Split(path)) {
    if (!v->is_object() || !v->contains(part)) return nullptr;
    v = &(*v)[part];
  }
  return v;
}

std::string NodeKey(const std::string& node) {
  return node.find('/') != std::string::npos ? yaml::QuoteString(node) : node;
}

// ---- the reader ------------------------------------------------------------

struct Leaf {
  std::string name;  // the ROS 2 parameter name: "lambda1", "plant.l1"
  ConfigNode node;
};

// Every parameter under `map`, nested maps named with dots as ROS 2 names
// them. A name given twice (nested and dotted, or a duplicate key) is an error.
void Flatten(const ConfigNode& map, const std::string& prefix, std::vector<Leaf>* leaves,
             std::map<std::string, int>* seen) {
  for (const auto& [key, value] : map.Entries()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.IsMap()) {
      Flatten(value, name, leaves, seen);
      continue;
    }
    const auto [where, fresh] = seen->emplace(name, value.line());
    if (!fresh)
      value.Fail("the parameter '" + name + "' is given twice (first on line " + std::to_string(where->second) + ")");
    leaves->push_back({name, value});
  }
}

// A scalar in its source form: plain as written, quoted as a quoted string,
// an explicit tag kept, so the study reader sees the value ROS 2 would.
std::string ScalarSource(const ConfigNode& node) {
  const std::string& tag = node.yaml().Tag();
  if (tag == "?") return node.yaml().Scalar();
  const std::string quoted =
      nlohmann::json(node.yaml().Scalar()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (tag == "!") return quoted;
  return "!<" + tag + "> " + quoted;
}

// A parameter's value as an entry of the study document.
Entry ValueEntry(const Leaf& leaf, bool list_key, std::vector<ConfigNode>* sources) {
  Entry e;
  e.source = sources->size();
  sources->push_back(leaf.node);
  const ConfigNode& n = leaf.node;
  if (n.IsNull())
    n.Fail("has no value (a ROS 2 parameter is a bool, an integer, a double, a string or a list of them)");
  if (n.IsSequence()) {
    if (n.size() == 0) {
      e.value = "[]";
      return e;
    }
    e.block_list = true;
    for (const ConfigNode& item : n.Items()) {
      if (!item.IsScalar())
        item.Fail("expected a scalar (a ROS 2 parameter list holds numbers, bools or strings), got " +
                  item.Describe());
      e.items.emplace_back(ScalarSource(item), sources->size());
      sources->push_back(item);
    }
    return e;
  }
  if (list_key && n.yaml().Tag() == "!") {
    // A list ROS 2 cannot hold as a parameter, written as its flow YAML.
    const std::string& text = n.yaml().Scalar();
    if (text.find_first_of("\n\r") != std::string::npos) n.Fail("expected a list on one line (in flow YAML)");
    e.value = text;
    return e;
  }
  e.value = ScalarSource(n);
  return e;
}

[[noreturn]] void Repoint(const ConfigError& e, const std::string& label, const Lines& lines,
                          const std::vector<ConfigNode>& sources, const ConfigNode& fallback) {
  const std::string prefix = ConfigError(e.file(), e.line(), e.key(), "").what();
  const std::string what = e.what();
  const std::string message = what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
  const std::size_t source = e.file() == label ? lines.SourceOf(e.line()) : kNoSource;
  const ConfigNode& at = source < sources.size() ? sources[source] : fallback;
  throw ConfigError(at.file(), at.line(), at.path(), message);
}

}  // namespace

std::string Ros2ParameterYaml(const StudyConfig& study, const ControllerConfig& c, const std::string& node,
                              const std::vector<std::string>& comment_lines) {
  const ControllerTypeInfo* type = FindControllerType(c.type);
  if (!type) throw std::invalid_argument("unknown controller type '" + c.type + "'");
  std::vector<Entry> entries;
  entries.push_back({{kNameKey}, yaml::QuoteString(c.name), {}, false, "", kNoSource});
  entries.push_back({{kTypeKey}, yaml::QuoteString(c.type), {}, false, "", kNoSource});
  for (const ControllerKey& key : type->keys) {
    const std::string value = std::holds_alternative<int ControllerConfig::*>(key.member)
                                  ? std::to_string(c.*std::get<int ControllerConfig::*>(key.member))
                                  : RosDouble(c.*std::get<double ControllerConfig::*>(key.member));
    entries.push_back({{key.name}, value, {}, false, key.spec.unit, kNoSource});
  }
  entries.push_back({{kSampleTime}, RosDouble(study.scenario.simulation.sample_time), {}, false, "s", kNoSource});
  const nlohmann::json scenario = config::ToJson(study.scenario);
  for (const KeyDoc& key : CarriedKeys()) {
    const nlohmann::json* v = JsonAt(scenario, key.path);
    if (!v) continue;  // a key not written at its default
    const std::optional<std::string> text = RosValue(*v);
    if (!text) continue;  // unset: absent reads back as unset
    entries.push_back({Split(key.path), *text, {}, false, key.unit, kNoSource});
  }
  const TaskVector h0 = ForwardKinematics<double>(study.scenario.plant, study.scenario.initial_state);
  Lines out;
  for (const std::string& line : comment_lines) out.Add("# " + line, kNoSource);
  out.Add("# The reference starts at the end effector's initial position, the forward kinematics of", kNoSource);
  out.Add("# plant.initial_state: h0 = [" + RosDouble(h0[0]) + ", " + RosDouble(h0[1]) + ", " + RosDouble(h0[2]) +
              "] m.",
          kNoSource);
  out.Add(NodeKey(node) + ":", kNoSource);
  out.Add(std::string("  ") + kParameters + ":", kNoSource);
  EmitNested(entries, 4, &out);
  return out.text();
}

bool LooksLikeRos2ParameterFile(const std::string& path) {
  try {
    const ConfigNode root = yaml::LoadFile(path, "ROS 2 parameter file");
    if (!root.IsMap()) return false;
    for (const auto& [name, value] : root.Entries()) {
      if (value.IsMap() && value.Has(kParameters)) return true;
    }
  } catch (const std::exception&) {
    // Not readable as YAML: not a parameter file (the study reader says why).
  }
  return false;
}

StudyConfig ReadRos2ParameterFile(const std::string& path) {
  const ConfigNode root = yaml::LoadFile(path, "ROS 2 parameter file");
  const std::string shape = "a ROS 2 parameter file (NODE: {ros__parameters: {...}})";
  if (!root.IsMap()) root.Fail("expected " + shape + ", got " + root.Describe());
  std::optional<std::pair<std::string, ConfigNode>> node;
  for (const auto& [name, value] : root.Entries()) {
    if (!value.IsMap() || !value.Has(kParameters))
      value.Fail("expected " + name + ": {ros__parameters: {...}} (a ROS 2 parameter file), got " + value.Describe());
    if (node)
      value.Fail("a second node's parameters: the file describes one controller (the first is '" + node->first +
                 "', line " + std::to_string(node->second.line()) + ")");
    node.emplace(name, value);
  }
  if (!node) root.Fail("expected " + shape + ", got an empty map");
  node->second.CheckKeys({kParameters});
  const ConfigNode params = node->second[kParameters];
  params.ExpectMap();

  std::vector<Leaf> leaves;
  std::map<std::string, int> seen;
  Flatten(params, "", &leaves, &seen);
  const auto find = [&](const std::string& name) -> const Leaf* {
    for (const Leaf& l : leaves)
      if (l.name == name) return &l;
    return nullptr;
  };

  const Leaf* type_leaf = find(kTypeKey);
  if (!type_leaf)
    params.Fail(std::string("missing key '") + kTypeKey + "' (one of " + Join(ControllerTypeNames()) + ")");
  const std::string type_name = type_leaf->node.AsChoice(ControllerTypeNames());
  const ControllerTypeInfo& type = *FindControllerType(type_name);

  // The names this file may have, in writing order.
  std::vector<std::string> allowed = {kNameKey, kTypeKey};
  for (const ControllerKey& key : type.keys) allowed.emplace_back(key.name);
  allowed.emplace_back(kSampleTime);
  for (const KeyDoc& key : CarriedKeys()) allowed.push_back(key.path);
  ControllerConfig probe;
  probe.type = type_name;
  for (const Leaf& leaf : leaves) {
    if (std::find(allowed.begin(), allowed.end(), leaf.name) != allowed.end()) continue;
    if (const std::string why = probe.ExplainUnknownKey(leaf.name); !why.empty()) leaf.node.Fail(why);
    std::string hint = DidYouMean(leaf.name, allowed);
    if (hint.empty()) {  // `l1` for plant.l1: the same last name
      for (const std::string& a : allowed)
        if (Split(a).back() == Split(leaf.name).back()) hint = " (did you mean '" + a + "'?)";
    }
    leaf.node.Fail("unknown key" + hint + "; the parameters of a " + type_name + " controller are " + Join(allowed));
  }
  std::vector<std::string> required(std::begin(kRequired), std::end(kRequired));
  for (const ControllerKey& key : type.keys) required.emplace_back(key.name);
  for (const std::string& name : required) {
    if (!find(name))
      params.Fail("missing key '" + name + "' (the law needs controller_type, every key of its type, " +
                  kSampleTime + " and the geometry plant.l1, l2, l3, lm, a, b)");
  }

  // The study document the parameters stand for.
  std::vector<ConfigNode> sources;
  Lines doc;
  const std::size_t at_params = sources.size();
  sources.push_back(params);
  const std::size_t at_type = sources.size();
  sources.push_back(type_leaf->node);
  // The study is named after the node ("paper", the default, for "/**").
  const std::string node_name = node->first.substr(node->first.find_last_of('/') + 1);
  const bool identifier = !node_name.empty() && !std::isdigit(static_cast<unsigned char>(node_name[0])) &&
                          std::all_of(node_name.begin(), node_name.end(), [](char ch) {
                            return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
                          });
  if (identifier && StudyNameProblem(node_name).empty()) doc.Add("name: " + node_name, at_params);
  // The run's length does not matter to the law; a whole number of samples
  // near the default 40 s keeps the study's rules about it satisfied.
  const Leaf& ts_leaf = *find(kSampleTime);
  const double ts = ts_leaf.node.AsDouble(Range::Positive());
  const double samples = std::clamp(std::round(40.0 / ts), 1.0, 1e8);
  doc.Add("controllers:", at_type);
  if (const Leaf* name_leaf = find(kNameKey)) {
    name_leaf->node.AsString();  // a scalar
    const Entry e = ValueEntry(*name_leaf, false, &sources);
    doc.Add("  - name: " + e.value, e.source);
  } else {
    doc.Add("  - name: " + yaml::QuoteString(type_name), at_type);
  }
  doc.Add("    type: " + yaml::QuoteString(type_name), at_type);
  std::vector<Entry> keys;
  for (const ControllerKey& key : type.keys) {
    Entry e = ValueEntry(*find(key.name), false, &sources);
    e.path = {key.name};
    keys.push_back(std::move(e));
  }
  EmitNested(keys, 4, &doc);
  std::vector<Entry> carried;
  {
    Entry duration;
    duration.path = {"simulation", "duration"};
    duration.value = yaml::FormatNumber(samples * ts);
    duration.source = sources.size();
    Entry e = ValueEntry(ts_leaf, false, &sources);
    e.path = {"simulation", "sample_time"};
    carried.push_back(std::move(duration));
    carried.push_back(std::move(e));
  }
  for (const KeyDoc& key : CarriedKeys()) {
    const Leaf* leaf = find(key.path);
    if (!leaf) continue;
    Entry e = ValueEntry(*leaf, IsList(key), &sources);
    e.path = Split(key.path);
    carried.push_back(std::move(e));
  }
  EmitNested(carried, 0, &doc);

  try {
    StudyConfig study = ReadStudyConfig(yaml::LoadString(doc.text(), path));
    study.path = path;
    return study;
  } catch (const ConfigError& e) {
    Repoint(e, path, doc, sources, params);
  }
}

}  // namespace cleggtune
