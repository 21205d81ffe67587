// Tuning recipes (tuning/*.yaml: what is searched) and tuning studies
// (studies/*.yaml: on which scenario, for which controllers), SPEC §7.
//
// Both are read strictly (unknown keys, wrong types, out-of-range values ->
// ConfigError with file:line and the key); every key has a default, so an
// absent `gains:` searches SPEC §7's four gains.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/robust.h"
#include "cleggtune/tuning/search_space.h"

namespace cleggtune::tuning {

struct TuningRecipe {
  std::string path;  // the file it was read from ("" when inline in a study)
  std::string name = "iae_tvu";
  // The searched gains, in the registry's order; gains not listed keep the
  // controller's configured value, and each controller searches those of
  // the list its type has (K_Cl only where it applies). With
  // gains_from_types (no `gains:` in the recipe, or `gains: null`) each
  // controller searches its type's own default space instead.
  std::vector<GainRange> gains = DefaultGains();
  bool gains_from_types = true;
  // `gains_by_controller:` controllers (by name) that search exactly these
  // gains instead, each with its bounds from `gains:` when listed there,
  // else from the controller type's default space: e.g. SMC+FORE searching
  // the pole with gamma fixed, beside a partial-reset SMC of the same type
  // searching gamma with the pole fixed.
  struct ControllerGains {
    std::string controller;
    std::vector<std::string> gains;  // in ClosedLoopProblem::GainNames() order
    std::string file;                // where the entry was written, for the
    int line = 0;                    // study's checks (ValidateFor)
    std::string key;
  };
  std::vector<ControllerGains> gains_by_controller;
  std::array<std::string, 2> objectives{"IAE", "TVu"};
  // Default: max ||e|| <= 0.2 m on every run, the bound of tuning/iae_tvu.yaml
  // (a fifth of the 1-m square's side): without it a gain set whose arm swings
  // a metre off the path can sit on the front for its low TVu. `constraints: []`
  // removes it.
  std::vector<MetricConstraint> constraints{MetricConstraint{"max_error", 0.2, std::nullopt}};
  FrontMethod method = FrontMethod::kEpsilonConstraint;
  SearchKind search = SearchKind::kSurrogate;  // front.search
  int points = 15;
  long evaluations = 3000;  // per controller (objective queries)
  double seconds = 120.0;   // per controller
  int starts = 4;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores
  // End a run once it exceeds a `max` constraint (FrontSearchOptions::early_stop):
  // the fronts do not depend on it.
  bool early_stop = true;
  // Robust objectives over plant samples (tuning/robust.h); unset: the
  // scenario's plant only.
  std::optional<RobustOptions> robust;

  // The union of the registered types' default search spaces: lambda1
  // [1, 40] log, kD [0.1, 20] log, delta [0.05, 2] log, K_Cl [0, 1] linear, ...
  static std::vector<GainRange> DefaultGains();
  // DefaultGains and the opt-in gains (TunableGain::opt_in: the reset
  // rule's reset_dwell and reset_deadband), which a recipe may name.
  static std::vector<GainRange> SearchableGains();
  SearchSpace SearchSpaceFor(const ControllerConfig& controller) const;
  // Throws ConfigError (at the entry's file:line) when gains_by_controller
  // names a controller `controllers` lacks or a gain its type does not have.
  void ValidateFor(const std::vector<ControllerConfig>& controllers) const;
  FrontSearchOptions SearchOptions() const;
};

// The recipe as YAML that LoadTuningRecipe reads back (every default written).
std::string ToYaml(const TuningRecipe& recipe);

// Every key of a recipe, for `cleggtune keys recipe` and the docs.
std::vector<KeyDoc> RecipeKeysDoc();

// Throws ConfigError naming file:line and key.
TuningRecipe LoadTuningRecipe(const std::string& path);
TuningRecipe ParseTuningRecipe(const std::string& yaml_text, const std::string& file_label);

struct TuningStudy {
  std::string path;
  StudyConfig study;              // scenario + controllers (SPEC §5)
  TuningRecipe recipe;
  std::vector<std::string> tune;  // controller names to tune, in order
};

// A study file: SPEC §5's keys (composed with `scenario: file.yaml`), plus
//   tuning: path/to/recipe.yaml | {recipe keys...} | {include: path, key: override...}
//   tune: [controller names]   (absent: every controller)
TuningStudy LoadTuningStudy(const std::string& path);
TuningStudy ParseTuningStudy(const std::string& yaml_text, const std::string& file_label);

}  // namespace cleggtune::tuning
