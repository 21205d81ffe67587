// The default recipe bounds the tracking error (max_error <= 0.2 m, as
// tuning/iae_tvu.yaml does): a configured gain set that swings a metre off
// the path is not a feasible point unless the recipe says `constraints: []`.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/tuning/recipe.h"
#include "cleggtune/app/tune_workflow.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

TEST(DefaultRecipe, BoundsMaxErrorAtTheShippedRecipesValue) {
  const TuningRecipe recipe;
  ASSERT_EQ(recipe.constraints.size(), 1u);
  EXPECT_EQ(recipe.constraints[0].metric, "max_error");
  ASSERT_TRUE(recipe.constraints[0].max.has_value());
  EXPECT_EQ(*recipe.constraints[0].max, 0.2);
  EXPECT_FALSE(recipe.constraints[0].min.has_value());
  // The same as tuning/iae_tvu.yaml's.
  const TuningRecipe shipped = LoadTuningRecipe(std::string(CLEGGTUNE_SOURCE_DIR) + "/tuning/iae_tvu.yaml");
  ASSERT_EQ(shipped.constraints.size(), 1u);
  EXPECT_EQ(shipped.constraints[0].metric, recipe.constraints[0].metric);
  EXPECT_EQ(shipped.constraints[0].max, recipe.constraints[0].max);
  // A recipe file without the key has it; `[]` removes it; it is written back.
  EXPECT_EQ(ParseTuningRecipe("name: r\n", "r.yaml").constraints.size(), 1u);
  EXPECT_TRUE(ParseTuningRecipe("name: r\nconstraints: []\n", "r.yaml").constraints.empty());
  EXPECT_EQ(ParseTuningRecipe(ToYaml(recipe), "back.yaml").constraints.size(), 1u);
  EXPECT_TRUE(ParseTuningRecipe(ToYaml(ParseTuningRecipe("constraints: []\n", "r.yaml")), "back.yaml")
                  .constraints.empty());
  EXPECT_EQ(recipe.SearchOptions().constraints.size(), 1u);
}

// The paper's gains on the default (dynamic) platform end `ok` with a
// max ||e|| of about 1.08 m.
const char* kStudy = R"(name: paper_gains_tuned
simulation: {integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}}
controllers:
  - {name: Paper, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
tuning: {front: {search: classic, points: 3}, budget: {evaluations: 12, seconds: 60, starts: 1}%s}
)";

TuningStudyResult Tune(const std::string& recipe_extra, const fs::path& dir) {
  // Split at the placeholder and appended (g++ 12 reports a false -Wrestrict
  // on std::string::replace here).
  const std::string study = kStudy;
  const std::size_t at = study.find("%s");
  std::string text = study.substr(0, at);
  text += recipe_extra;
  text += study.substr(at + 2);
  TuneOptions options;
  options.out_dir = dir.string();
  options.draw_figure = false;
  options.threads = 2;
  return RunTuningStudy(ParseTuningStudy(text, "paper_gains.yaml"), options);
}

TEST(DefaultRecipe, TheConfiguredOscillatingGainsAreInfeasible) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-default-constraint-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const TuningStudyResult bounded = Tune("", dir / "a");
  ASSERT_EQ(bounded.controllers.size(), 1u);
  EXPECT_GT(bounded.controllers[0].configured_run.metrics[Metric::kMaxError], 1.0);
  EXPECT_EQ(bounded.controllers[0].configured_run.status, RunStatus::kOk);
  EXPECT_FALSE(bounded.controllers[0].configured_feasible);
  const TuningStudyResult free = Tune(", constraints: []", dir / "b");
  EXPECT_TRUE(free.controllers[0].configured_feasible);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune::tuning
