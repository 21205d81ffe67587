// Tuning recipes and studies, declared once (schema/schema.h) and read,
// written and documented through schema/archives.h.
#include "cleggtune/tuning/recipe.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

#include "cleggtune/common/config_error.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "schema/archives.h"
#include "schema/yaml_reader.h"
#include "tuning/constraint_keys.h"
#include "tuning/robust_file.h"

namespace cleggtune::tuning {
namespace {

using yaml::ConfigNode;

std::vector<std::string> MethodNames() {
  return {ToString(FrontMethod::kEpsilonConstraint), ToString(FrontMethod::kTchebycheff)};
}

GainRange DefaultGain(const std::string& name) {
  for (const GainRange& g : TuningRecipe::SearchableGains()) {
    if (g.name == name) return g;
  }
  return GainRange{name, 0.0, 1.0, GainScale::kLinear};
}

GainRange FromTunable(const TunableGain& t) {
  return GainRange{t.name, t.min, t.max, t.log_scale ? GainScale::kLog : GainScale::kLinear, t.zero_case};
}

// `gains:` is a map keyed by gain names (those of the registered controller
// types), each a GainRange declaration laid over the gain's default.
std::vector<GainRange> ReadGains(const ConfigNode& node) {
  std::vector<std::string> names;
  for (const GainRange& g : TuningRecipe::SearchableGains()) names.push_back(g.name);
  node.CheckKeys(names);
  if (node.size() == 0) node.Fail("expected at least one gain to search, got an empty map");
  std::vector<GainRange> out;
  for (const std::string& name : names) {  // fixed order, whatever the file's
    const ConfigNode g = node[name];
    if (!g.IsPresent()) continue;
    GainRange range = DefaultGain(name);
    config::ReadArchive::ReadStruct(g, &range);
    out.push_back(range);
  }
  return out;
}

// `gains_by_controller:` a map from controller names to lists of gain names.
std::vector<TuningRecipe::ControllerGains> ReadGainsByController(const ConfigNode& node) {
  std::vector<TuningRecipe::ControllerGains> out;
  if (node.IsNull()) return out;
  node.ExpectMap();
  const std::vector<std::string>& names = ClosedLoopProblem::GainNames();
  for (const auto& [controller, list] : node.Entries()) {
    TuningRecipe::ControllerGains entry;
    entry.controller = controller;
    entry.file = list.file();
    entry.line = list.line();
    entry.key = list.path();
    list.ExpectSequence();
    if (list.size() == 0) list.Fail("expected at least one gain to search, got an empty list");
    std::set<std::string> seen;
    for (const ConfigNode& item : list.Items()) {
      const std::string g = item.AsChoice(names);
      if (!seen.insert(g).second) item.Fail(g + " is listed twice");
    }
    for (const std::string& g : names)  // fixed order, whatever the file's
      if (seen.count(g)) entry.gains.push_back(g);
    out.push_back(std::move(entry));
  }
  return out;
}

// The `front:` and `budget:` blocks over the recipe's flat fields.
struct FrontKeys {
  TuningRecipe* r = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    std::string search = ToString(r->search);
    a->Visit("search", &search,
             Key()
                 .Choices(SearchKindNames())
                 .Doc("surrogate (Gaussian-process models, batches by expected hypervolume improvement) or classic"));
    ParseSearchKind(search, &r->search);
    std::string method = ToString(r->method);
    a->Visit("method", &method, Key().Choices(MethodNames()).Doc("how the classic search poses its subproblems"));
    ParseFrontMethod(method, &r->method);
    a->Visit("points", &r->points, Key().In(Range::AtLeast(2)).Doc("subproblems of the first sweep"));
    a->Check({"points"}, [this]() -> std::string {
      return r->points > 10000 ? "must be <= 10000 (each point is a local search), got " + std::to_string(r->points)
                               : "";
    });
  }
};

struct BudgetKeys {
  TuningRecipe* r = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("evaluations", &r->evaluations,
             Key().In(Range::Positive()).Doc("objective queries per controller (cache hits count)"));
    a->Check({"evaluations"}, [this]() -> std::string {
      return r->evaluations > 1000000000L
                 ? "must be <= 1e9 per controller, got " + std::to_string(r->evaluations)
                 : "";
    });
    a->Visit("seconds", &r->seconds, Key().Unit("s").In(Range::Positive()).Doc("wall-time backstop per controller"));
    a->Visit("starts", &r->starts, Key().In(Range::AtLeast(1)).Doc("local searches per anchor and sweep subproblem"));
    a->Check({"starts"}, [this]() -> std::string {
      return r->starts > 1000 ? "must be <= 1000, got " + std::to_string(r->starts) : "";
    });
  }
};

// The recipe's top-level keys (`gains` is read and written separately: its
// keys are the gain names).
struct RecipeKeys {
  TuningRecipe* r = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &r->name, Key().Doc("a label"));
    std::vector<std::string> objectives(r->objectives.begin(), r->objectives.end());
    a->Visit("objectives", &objectives, Key().Choices(MetricNames()).Doc("two different run metrics, both minimised"));
    a->Check({"objectives"}, [&]() -> std::string {
      return objectives.size() != 2 ? "expected a list of 2 metrics (both minimised), got a list of " +
                                          std::to_string(objectives.size()) +
                                          (objectives.size() == 1 ? " item" : " items")
                                    : "";
    });
    a->Check({"objectives[1]"}, [&]() -> std::string {
      return objectives.size() == 2 && objectives[0] == objectives[1]
                 ? "the two objectives must differ, both are '" + objectives[0] + "'"
                 : "";
    });
    if (objectives.size() == 2) r->objectives = {objectives[0], objectives[1]};
    std::vector<ConstraintKeys> constraints;
    for (const MetricConstraint& c : r->constraints) constraints.push_back({c});
    a->Visit("constraints", &constraints, Key().Doc("{metric, max} and/or {metric, min}, checked on every run; default max_error <= 0.2 m, [] for none"));
    r->constraints.clear();
    for (const ConstraintKeys& c : constraints) r->constraints.push_back(c.c);
    FrontKeys front{r};
    a->Visit("front", &front, Key().Flow().Doc("the front's construction"));
    BudgetKeys budget{r};
    a->Visit("budget", &budget, Key().Flow().Doc("what a controller's search may spend"));
    a->Visit("seed", &r->seed, Key().Doc("seed of the Sobol design (its digital shift)"));
    a->Visit("early_stop", &r->early_stop,
             Key().Doc("end a run as soon as it exceeds a `max` constraint (it cannot be feasible); the fronts are "
                       "the same either way"));
    a->Visit("robust", &r->robust,
             Key().OmitDefault().Doc("robust objectives: every metric a statistic over plant samples of B "
                                     "(docs/robust_tuning.md); null: the scenario's plant only"));
    a->Check({"constraints"}, [this]() -> std::string {
      return r->robust && ConstrainsDelayMargin(r->constraints)
                 ? "a delay_margin constraint is for nominal studies (robust: the margin of every plant sample "
                   "would cost ~10 runs each); drop robust or check the picked point with pick --delay-margin"
                 : "";
    });
    a->Visit("threads", &r->threads, Key().In(Range::NonNegative()).Doc("worker threads; 0 = all cores"));
    a->Check({"threads"}, [this]() -> std::string {
      return r->threads > 1024 ? "must be <= 1024 (0 = all cores), got " + std::to_string(r->threads) : "";
    });
  }
};

TuningRecipe ReadRecipe(const ConfigNode& root) {
  TuningRecipe r;
  if (root.IsNull()) return r;  // an empty recipe: all defaults
  if (!root.IsMap()) root.Fail("expected a map of recipe keys (gains, objectives, ...), got " + root.Describe());
  r.path = root.file();
  RecipeKeys keys{&r};
  config::ReadArchive::ReadStruct(root, &keys, {"gains", "gains_by_controller"});
  if (const ConfigNode by = root["gains_by_controller"]; by.IsPresent()) r.gains_by_controller = ReadGainsByController(by);
  if (r.robust) {
    PlantUncertainty& u = r.robust->plant_uncertainty;
    if (u.from) LoadUncertaintyFile(root["robust"]["plant_uncertainty"]["from"], &u);
    else if (u.source.empty()) u.source = u.B_std ? "B_std" : "covariance";
  }
  if (const ConfigNode gains = root["gains"]; gains.IsPresent()) {
    if (gains.IsNull()) {
      r.gains = TuningRecipe::DefaultGains();
      r.gains_from_types = true;
    } else {
      r.gains = ReadGains(gains);
      r.gains_from_types = false;
    }
  }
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

}  // namespace

namespace {

// The registered types' tunable gains, in registration order (a gain two
// types share keeps the first's bounds), with or without the opt-in ones
// (after all others, as in ClosedLoopProblem::GainNames()).
std::vector<GainRange> RegisteredGains(bool with_opt_in) {
  std::vector<GainRange> out;
  for (bool opt_in : {false, true}) {
    if (opt_in && !with_opt_in) break;
    for (const ControllerTypeInfo& t : ControllerTypes()) {
      for (const TunableGain& g : t.tunable) {
        if (g.opt_in != opt_in) continue;
        bool seen = false;
        for (const GainRange& o : out) seen = seen || o.name == g.name;
        if (!seen) out.push_back(FromTunable(g));
      }
    }
  }
  return out;
}

}  // namespace

std::vector<GainRange> TuningRecipe::DefaultGains() { return RegisteredGains(false); }
std::vector<GainRange> TuningRecipe::SearchableGains() { return RegisteredGains(true); }

SearchSpace TuningRecipe::SearchSpaceFor(const ControllerConfig& controller) const {
  SearchSpace space;
  for (const ControllerGains& entry : gains_by_controller) {
    if (entry.controller != controller.name) continue;
    const ControllerTypeInfo* t = FindControllerType(controller.type);
    for (const std::string& name : entry.gains) {
      std::optional<GainRange> range;
      if (!gains_from_types) {
        for (const GainRange& g : gains)
          if (g.name == name) range = g;
      }
      if (!range && t) {
        for (const TunableGain& g : t->tunable)
          if (g.name == name) range = FromTunable(g);
      }
      space.gains.push_back(range ? *range : DefaultGain(name));
    }
    return space;
  }
  if (gains_from_types) {
    if (const ControllerTypeInfo* t = FindControllerType(controller.type)) {
      for (const TunableGain& g : t->tunable)
        if (!g.opt_in) space.gains.push_back(FromTunable(g));
    }
    return space;
  }
  // The listed gains the controller's type has (K_Cl only where it applies).
  for (const GainRange& g : gains) {
    if (controller.HasKey(g.name)) space.gains.push_back(g);
  }
  return space;
}

void TuningRecipe::ValidateFor(const std::vector<ControllerConfig>& controllers) const {
  std::vector<std::string> names;
  for (const ControllerConfig& c : controllers) names.push_back(c.name);
  for (const ControllerGains& entry : gains_by_controller) {
    const auto it = std::find_if(controllers.begin(), controllers.end(),
                                 [&](const ControllerConfig& c) { return c.name == entry.controller; });
    if (it == controllers.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : " | ") + n;
      throw ConfigError(entry.file, entry.line, entry.key,
                        "no controller named '" + entry.controller + "' in the study (its controllers: " + list +
                            ")" + yaml::DidYouMean(entry.controller, names));
    }
    for (const std::string& g : entry.gains) {
      if (!it->HasKey(g))
        throw ConfigError(entry.file, entry.line, entry.key,
                          g + " is not a gain of controller '" + it->name + "' (type " + it->type + ")");
    }
  }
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
  o.early_stop = early_stop;
  return o;
}

std::string ToYaml(const TuningRecipe& recipe) {
  TuningRecipe r = recipe;
  RecipeKeys keys{&r};
  std::string out = config::WriteYaml(keys);
  // `gains:` second, as the recipes are written by hand.
  std::string gains;
  if (r.gains_from_types) {
    gains = "gains: null  # each controller type's default search space\n";
  } else {
    gains = "gains:\n";
    for (GainRange& g : r.gains) gains += "  " + g.name + ": " + config::FlowMapText(g) + "\n";
  }
  if (!r.gains_by_controller.empty()) {
    gains += "gains_by_controller:\n";
    for (const TuningRecipe::ControllerGains& entry : r.gains_by_controller) {
      gains += "  " + yaml::QuoteString(entry.controller) + ": [";
      for (std::size_t i = 0; i < entry.gains.size(); ++i) gains += (i ? ", " : "") + entry.gains[i];
      gains += "]\n";
    }
  }
  const std::size_t after_name = out.find('\n') + 1;
  return out.substr(0, after_name) + gains + out.substr(after_name);
}

std::vector<KeyDoc> RecipeKeysDoc() {
  TuningRecipe r;
  RecipeKeys keys{&r};
  std::vector<KeyDoc> rows = config::DocumentStruct(keys);
  KeyDoc gains;
  gains.path = "gains";
  gains.type = "map";
  gains.doc = "the searched gains by name (null: each controller type's default search space); gains not listed keep "
              "the controller's value";
  rows.insert(rows.begin() + 1, gains);
  GainRange example{"<gain>", 0.0, 1.0, GainScale::kLinear};
  std::vector<KeyDoc> gain_rows = config::DocumentStruct(example, "gains.<gain>");
  for (KeyDoc& row : gain_rows) row.default_value = "the gain's default";
  rows.insert(rows.begin() + 2, gain_rows.begin(), gain_rows.end());
  KeyDoc by;
  by.path = "gains_by_controller";
  by.type = "map";
  by.default_value = "{}";
  by.doc = "controller name -> list of gain names: that controller searches exactly these gains (bounds from `gains` "
           "when listed there, else its type's defaults)";
  rows.insert(rows.begin() + 2 + static_cast<std::ptrdiff_t>(gain_rows.size()), by);
  return rows;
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
  t.recipe.ValidateFor(t.study.controllers);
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
