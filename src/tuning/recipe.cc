// Tuning recipes and studies, read through io/yaml_reader.h (the one strict
// YAML layer): this file only says which keys exist and what they may hold.
#include "cleggtune/tuning/recipe.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "cleggtune/common/config_error.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "config/yaml_reader.h"

namespace cleggtune::tuning {
namespace {

using yaml::ConfigNode;
using yaml::Range;

const std::vector<std::string> kRecipeKeys = {"name",  "gains",  "objectives", "constraints", "front",
                                              "budget", "seed", "threads"};

std::vector<std::string> MethodNames() {
  return {ToString(FrontMethod::kEpsilonConstraint), ToString(FrontMethod::kTchebycheff)};
}

// What each gain may be, whatever the scale (controller.h's IsValid).
Range GainDomain(const std::string& name) {
  if (name == "kD") return Range::NonNegative();
  if (name == "K_Cl") return Range::UnitInterval();
  return Range::Positive();  // lambda1, delta
}

GainRange DefaultGain(const std::string& name) {
  for (const GainRange& g : TuningRecipe::DefaultGains()) {
    if (g.name == name) return g;
  }
  return GainRange{name, 0.0, 1.0, GainScale::kLinear};
}

std::vector<GainRange> ReadGains(const ConfigNode& node) {
  const std::vector<std::string>& names = ClosedLoopProblem::GainNames();
  node.CheckKeys(names);
  if (node.size() == 0) node.Fail("expected at least one gain to search, got an empty map");
  std::vector<GainRange> out;
  for (const std::string& name : names) {  // fixed order, whatever the file's
    const ConfigNode g = node[name];
    if (!g.IsPresent()) continue;
    GainRange range = DefaultGain(name);
    if (!g.IsNull()) {
      g.CheckKeys({"min", "max", "scale"});
      const Range domain = GainDomain(name);
      g.Read("min", &range.min, domain);
      g.Read("max", &range.max, domain);
      if (const ConfigNode scale = g["scale"]; scale.IsPresent())
        range.scale = scale.AsChoice({"log", "linear"}) == "log" ? GainScale::kLog : GainScale::kLinear;
    }
    if (!(range.min < range.max)) {
      const ConfigNode at = g.Has("min") ? g["min"] : g.Has("max") ? g["max"] : g;
      at.Fail("the lower bound must be < the upper bound, got min " + yaml::FormatNumber(range.min) +
              " >= max " + yaml::FormatNumber(range.max));
    }
    if (range.scale == GainScale::kLog && !(range.min > 0)) {
      const ConfigNode at = g.Has("min") ? g["min"] : g;
      at.Fail("a log scale needs min > 0, got min " + yaml::FormatNumber(range.min) +
              " (use scale: linear)");
    }
    out.push_back(range);
  }
  return out;
}

std::vector<MetricConstraint> ReadConstraints(const ConfigNode& node) {
  std::vector<MetricConstraint> out;
  if (node.IsNull()) return out;
  for (const ConfigNode& item : node.Items()) {
    item.CheckKeys({"metric", "max", "min"});
    MetricConstraint c;
    if (!item.Has("metric")) item.Fail("a constraint needs a metric (one of " + [] {
      std::string s;
      for (const std::string& m : MetricNames()) s += (s.empty() ? "" : " | ") + m;
      return s;
    }() + ")");
    c.metric = item["metric"].AsChoice(MetricNames());
    c.max = item.OptionalDouble("max");
    c.min = item.OptionalDouble("min");
    if (!c.max && !c.min) item.Fail("a constraint needs max and/or min");
    if (c.max && c.min && !(*c.min <= *c.max))
      item["min"].Fail("must be <= max (" + yaml::FormatNumber(*c.max) + "), got " + yaml::FormatNumber(*c.min));
    out.push_back(c);
  }
  return out;
}

TuningRecipe ReadRecipe(const ConfigNode& root) {
  TuningRecipe r;
  if (root.IsNull()) return r;  // an empty recipe: all defaults
  if (!root.IsMap()) root.Fail("expected a map of recipe keys (gains, objectives, ...), got " + root.Describe());
  root.CheckKeys(kRecipeKeys);
  r.path = root.file();
  root.Read("name", &r.name);
  if (const ConfigNode gains = root["gains"]; gains.IsPresent()) r.gains = ReadGains(gains);
  if (const ConfigNode objectives = root["objectives"]; objectives.IsPresent()) {
    const std::vector<ConfigNode> items = objectives.Items();
    if (items.size() != 2)
      objectives.Fail("expected a list of 2 metrics (both minimised), got " + objectives.Describe());
    for (std::size_t i = 0; i < 2; ++i) r.objectives[i] = items[i].AsChoice(MetricNames());
    if (r.objectives[0] == r.objectives[1])
      items[1].Fail("the two objectives must differ, both are '" + r.objectives[0] + "'");
  }
  if (const ConfigNode c = root["constraints"]; c.IsPresent()) r.constraints = ReadConstraints(c);
  if (const ConfigNode front = root["front"]; front.IsPresent() && !front.IsNull()) {
    front.CheckKeys({"search", "method", "points"});
    if (const ConfigNode k = front["search"]; k.IsPresent())
      ParseSearchKind(k.AsChoice({ToString(SearchKind::kSurrogate), ToString(SearchKind::kClassic)}), &r.search);
    if (const ConfigNode m = front["method"]; m.IsPresent()) ParseFrontMethod(m.AsChoice(MethodNames()), &r.method);
    front.Read("points", &r.points, Range::AtLeast(2));
  }
  if (const ConfigNode budget = root["budget"]; budget.IsPresent() && !budget.IsNull()) {
    budget.CheckKeys({"evaluations", "seconds", "starts"});
    budget.Read("evaluations", &r.evaluations, Range::Positive());
    budget.Read("seconds", &r.seconds, Range::Positive());
    budget.Read("starts", &r.starts, Range::AtLeast(1));
  }
  root.Read("seed", &r.seed);
  root.Read("threads", &r.threads, Range::NonNegative());
  return r;
}

// `tuning:` of a study: a path, an inline recipe, or {include: path, overrides}.
TuningRecipe ReadStudyRecipe(const ConfigNode& node) {
  if (!node.IsPresent() || node.IsNull()) return TuningRecipe{};
  if (node.IsScalar()) {
    const std::string path = node.ResolvePath(node.AsString());
    TuningRecipe r = ReadRecipe(yaml::LoadFile(path, "tuning recipe"));
    r.path = path;
    return r;
  }
  if (!node.IsMap()) node.Fail("expected a recipe file name or a map of recipe keys, got " + node.Describe());
  if (const ConfigNode include = node["include"]; include.IsPresent()) {
    const std::string path = include.ResolvePath(include.AsString());
    const ConfigNode base = yaml::LoadFile(path, "tuning recipe");
    TuningRecipe r = ReadRecipe(yaml::Merge(base, yaml::WithoutKey(node, "include")));
    r.path = path;
    return r;
  }
  TuningRecipe r = ReadRecipe(node);
  r.path.clear();  // inline
  return r;
}

std::string Num(double v) { return yaml::FormatNumber(v); }

}  // namespace

std::vector<GainRange> TuningRecipe::DefaultGains() {
  return {{"lambda1", 1.0, 40.0, GainScale::kLog},
          {"kD", 0.1, 20.0, GainScale::kLog},
          {"delta", 0.05, 2.0, GainScale::kLog},
          {"K_Cl", 0.0, 1.0, GainScale::kLinear}};
}

SearchSpace TuningRecipe::SearchSpaceFor(const ControllerConfig& controller) const {
  SearchSpace space;
  for (const GainRange& g : gains) {
    if (g.name == "K_Cl" && controller.type != ControllerType::kSmcClegg) continue;
    space.gains.push_back(g);
  }
  return space;
}

FrontSearchOptions TuningRecipe::SearchOptions() const {
  FrontSearchOptions o;
  o.objectives = objectives;
  o.constraints = constraints;
  o.method = method;
  o.search = search;
  o.points = points;
  o.max_evaluations = evaluations;
  o.max_seconds = seconds;
  o.starts = starts;
  o.seed = seed;
  o.threads = threads;
  return o;
}

std::string ToYaml(const TuningRecipe& r) {
  std::ostringstream out;
  out << "name: " << yaml::QuoteString(r.name) << "\n";
  out << "gains:\n";
  for (const GainRange& g : r.gains)
    out << "  " << g.name << ": {min: " << Num(g.min) << ", max: " << Num(g.max) << ", scale: " << ToString(g.scale)
        << "}\n";
  out << "objectives: [" << r.objectives[0] << ", " << r.objectives[1] << "]\n";
  if (r.constraints.empty()) {
    out << "constraints: []\n";
  } else {
    out << "constraints:\n";
    for (const MetricConstraint& c : r.constraints) {
      out << "  - {metric: " << c.metric;
      if (c.max) out << ", max: " << Num(*c.max);
      if (c.min) out << ", min: " << Num(*c.min);
      out << "}\n";
    }
  }
  out << "front: {search: " << ToString(r.search) << ", method: " << ToString(r.method) << ", points: " << r.points
      << "}\n";
  out << "budget: {evaluations: " << r.evaluations << ", seconds: " << Num(r.seconds) << ", starts: " << r.starts
      << "}\n";
  out << "seed: " << r.seed << "\n";
  out << "threads: " << r.threads << "\n";
  return out.str();
}

TuningRecipe LoadTuningRecipe(const std::string& path) {
  TuningRecipe r = ReadRecipe(yaml::LoadFile(path, "tuning recipe"));
  r.path = path;
  return r;
}

TuningRecipe ParseTuningRecipe(const std::string& yaml_text, const std::string& file_label) {
  return ReadRecipe(yaml::LoadString(yaml_text, file_label));
}

namespace {

TuningStudy ReadTuningStudy(const ConfigNode& root) {
  TuningStudy t;
  t.study = ReadStudyConfig(root, {"tuning", "tune"});
  t.path = root.file();
  t.recipe = ReadStudyRecipe(root["tuning"]);
  std::vector<std::string> names;
  for (const ControllerConfig& c : t.study.controllers) names.push_back(c.name);
  if (const ConfigNode tune = root["tune"]; tune.IsPresent() && !tune.IsNull()) {
    const std::vector<ConfigNode> items = tune.IsScalar() ? std::vector<ConfigNode>{tune} : tune.Items();
    if (items.empty()) tune.Fail("expected at least one controller name, got an empty list");
    std::set<std::string> seen;
    for (const ConfigNode& item : items) {
      const std::string name = item.AsChoice(names);
      if (!seen.insert(name).second) item.Fail("controller '" + name + "' is listed twice");
      t.tune.push_back(name);
    }
  } else {
    t.tune = names;
  }
  return t;
}

}  // namespace

TuningStudy LoadTuningStudy(const std::string& path) {
  TuningStudy t = ReadTuningStudy(LoadStudyDocument(path));
  t.path = path;
  return t;
}

TuningStudy ParseTuningStudy(const std::string& yaml_text, const std::string& file_label) {
  return ReadTuningStudy(ParseStudyDocument(yaml_text, file_label));
}

}  // namespace cleggtune::tuning
