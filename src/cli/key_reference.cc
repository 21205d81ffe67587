#include "cli/key_reference.h"

#include <sstream>

#include "cleggtune/study/study_config.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/validate/validate.h"
#include "schema/yaml_reader.h"

namespace cleggtune::cli {

std::string SuggestionFor(const std::string& word, const std::vector<std::string>& candidates) {
  return yaml::DidYouMean(word, candidates);
}

namespace {

std::string Number(double v) { return yaml::FormatNumber(v); }

KeySection ControllerSection() {
  KeySection s;
  s.name = "controllers";
  s.title = "Controller types";
  s.intro =
      "Each item of `controllers:` has a `name`, a `type` and the keys of that type; a key of another type is an "
      "error. The defaults are the paper's gains.";
  std::ostringstream spaces;
  spaces << "Default search spaces (what `tune` searches for a type when the recipe gives no `gains:`):\n\n"
         << "| type | gain | min | max | scale |\n|---|---|---|---|---|\n";
  const ControllerConfig defaults;
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    KeyDoc type_row;
    type_row.path = t.name;
    type_row.type = "type";
    type_row.doc = t.doc;
    s.rows.push_back(type_row);
    for (const ControllerKey& k : t.keys) {
      KeyDoc row;
      row.path = t.name + "." + k.name;
      row.type = std::holds_alternative<int ControllerConfig::*>(k.member) ? "integer" : "number";
      row.unit = k.spec.unit;
      row.allowed = k.spec.range.Describe();
      row.doc = k.spec.doc;
      row.default_value = std::visit(
          [&](auto member) {
            if constexpr (std::is_same_v<decltype(member), int ControllerConfig::*>) {
              return std::to_string(defaults.*member);
            } else {
              return Number(defaults.*member);
            }
          },
          k.member);
      s.rows.push_back(row);
    }
    for (const TunableGain& g : t.tunable) {
      spaces << "| " << t.name << " | " << g.name << " | " << Number(g.min) << " | " << Number(g.max) << " | "
             << (g.log_scale ? "log" : "linear") << (g.zero_case ? " (and 0)" : "")
             << (g.opt_in ? "; opt-in: searched only when a recipe names it" : "") << " |\n";
    }
  }
  s.outro = spaces.str();
  return s;
}

KeySection TuningStudySection() {
  KeySection s;
  s.name = "tuning_study";
  s.title = "Tuning study";
  s.intro =
      "A tuning study is a study (every key of `study`) plus the keys below; `scenario:` may name a base study whose "
      "keys this file overrides key by key.";
  s.rows.push_back({"scenario", "string", "", "", "a file",
                    "a base study (relative to this file); this file's keys override it key by key"});
  s.rows.push_back({"tuning", "string or map", "", "", "a file, a map of recipe keys, or {include: file, ...}",
                    "the recipe (see `recipe`); absent: the default recipe"});
  s.rows.push_back({"tune", "list of strings", "", "", "controller names",
                    "the controllers to tune, in order; absent: every controller"});
  return s;
}

}  // namespace

std::vector<KeySection> KeyReference() {
  std::vector<KeySection> sections;
  sections.push_back({"study", "Study file",
                      "The keys of a study (`cleggtune simulate`, and the base of every other study). Every key is "
                      "optional and has the default shown; unknown keys are errors with file:line and a \"did you "
                      "mean\". `plant:` may also be the path of a YAML file whose top-level `plant:` block is used "
                      "(e.g. an identified.yaml), or `{include: path, ...}` with overrides.",
                      StudyKeys(),
                      ""});
  sections.push_back(ControllerSection());
  sections.push_back(TuningStudySection());
  sections.push_back({"recipe", "Tuning recipe",
                      "The keys of a recipe (tuning/*.yaml, or a study's `tuning:` map): what is searched, the "
                      "objectives and constraints, the search and its budget.",
                      tuning::RecipeKeysDoc(),
                      ""});
  sections.push_back({"reproduce", "Reproduce block",
                      "The optional top-level `reproduce:` block of a study given to `cleggtune reproduce`.",
                      ReproduceKeysDoc(),
                      ""});
  sections.push_back({"identify", "Identification study",
                      "The keys of a study given to `cleggtune identify`: the logs (CSV or ROS 2 bags) and the fit "
                      "of B1..B6. An item of `logs:` is a path or a map with `path` and the keys of its kind of "
                      "file (`columns`, `time_unit` for CSV; `topics`, `fields`, `stamps` for bags); `window` "
                      "applies to both. See docs/identification.md.",
                      IdentifyKeysDoc(),
                      ""});
  sections.push_back({"excite", "Excite study",
                      "The keys of a study given to `cleggtune excite`: the platform simulated, the designed "
                      "inputs, the noise, and the CSV log written. `plant:` may also be the path of a file with a "
                      "top-level `plant:` block (e.g. an identified.yaml).",
                      ExciteKeysDoc(),
                      ""});
  sections.push_back({"validate", "Validate study",
                      "The keys of a study given to `cleggtune validate`: a study (every key of `study`; "
                      "`scenario:` names the picked study, `plant:` the identified.yaml) plus the keys below: which "
                      "controller ran, the task's start, the band, and the closed-loop recordings. See "
                      "docs/validate.md.",
                      ValidateKeysDoc(),
                      ""});
  return sections;
}

std::string KeyReferencePreamble() {
  return "# Config keys\n\n"
         "Generated by `cleggtune keys --markdown` from the declarations in the code (a test checks that this file "
         "matches it; regenerate with `build/cleggtune keys --markdown > docs/keys.md`). Every key is optional "
         "unless said otherwise; numbers are SI (m, s, rad); lists of inputs are [u, omega, dth1, dth2, dth3] "
         "(m/s, rad/s x4).\n\n";
}

}  // namespace cleggtune::cli
