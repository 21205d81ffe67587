// Tuning recipes and studies: SPEC §7's keys work, and bad input gets a
// message with file:line and the key, and exit code 2 from the CLI.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/recipe.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

class RecipeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-recipe");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  // The what() of the ConfigError that loading `text` as a recipe throws.
  std::string RecipeError(const std::string& text) {
    const std::string path = Write("bad.yaml", text);
    try {
      LoadTuningRecipe(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string StudyError(const std::string& text) {
    const std::string path = Write("study.yaml", text);
    try {
      LoadTuningStudy(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(RecipeFiles, TheShippedRecipeHasSpecSevensValues) {
  const TuningRecipe r = LoadTuningRecipe(std::string(CLEGGTUNE_SOURCE_DIR) + "/tuning/iae_tvu.yaml");
  EXPECT_EQ(r.name, "iae_tvu");
  ASSERT_EQ(r.gains.size(), 4u);
  EXPECT_EQ(r.gains[0].name, "lambda1");
  EXPECT_EQ(r.gains[0].min, 1.0);
  EXPECT_EQ(r.gains[0].max, 40.0);
  EXPECT_EQ(r.gains[0].scale, GainScale::kLog);
  EXPECT_EQ(r.gains[1].name, "kD");
  EXPECT_EQ(r.gains[2].name, "delta");
  EXPECT_EQ(r.gains[2].min, 0.05);
  EXPECT_EQ(r.gains[3].name, "K_Cl");
  EXPECT_EQ(r.gains[3].scale, GainScale::kLinear);
  EXPECT_EQ(r.objectives[0], "IAE");
  EXPECT_EQ(r.objectives[1], "TVu");
  ASSERT_EQ(r.constraints.size(), 1u);
  EXPECT_EQ(r.constraints[0].metric, "max_error");
  EXPECT_EQ(*r.constraints[0].max, 0.2);
  EXPECT_EQ(r.method, FrontMethod::kEpsilonConstraint);
  EXPECT_EQ(r.points, 15);
  EXPECT_EQ(r.evaluations, 3000);
  EXPECT_EQ(r.seconds, 120.0);
  EXPECT_EQ(r.starts, 4);
  EXPECT_EQ(r.seed, 1u);
  EXPECT_EQ(r.threads, 0);
}

TEST_F(RecipeFiles, FrontSearchChoosesTheSurrogateOrTheClassicSearch) {
  // A recipe without the key (every recipe written before it) gets the default.
  EXPECT_EQ(ParseTuningRecipe("name: old\nfront: {method: tchebycheff, points: 9}\n", "old.yaml").search,
            SearchKind::kSurrogate);
  const TuningRecipe classic = ParseTuningRecipe("front: {search: classic}\n", "c.yaml");
  EXPECT_EQ(classic.search, SearchKind::kClassic);
  EXPECT_EQ(classic.SearchOptions().search, SearchKind::kClassic);
  EXPECT_EQ(ParseTuningRecipe(ToYaml(classic), "resolved").search, SearchKind::kClassic);
  EXPECT_NE(ToYaml(classic).find("front: {search: classic, method: epsilon_constraint, points: 15}"), std::string::npos)
      << ToYaml(classic);
  EXPECT_CONTAINS(RecipeError("front: {search: bayes}\n"),
                  "bad.yaml:1: front.search: unknown value 'bayes'; expected one of surrogate | classic");
}

TEST_F(RecipeFiles, ResolvedRecipeReadsBackTheSame) {
  TuningRecipe r = LoadTuningRecipe(std::string(CLEGGTUNE_SOURCE_DIR) + "/tuning/iae_tvu.yaml");
  const TuningRecipe back = ParseTuningRecipe(ToYaml(r), "resolved");
  EXPECT_EQ(ToYaml(back), ToYaml(r));
}

TEST_F(RecipeFiles, K_ClIsSearchedOnlyForSmcClegg) {
  const TuningRecipe r;
  ControllerConfig smc;
  smc.type = "smc";
  ControllerConfig clegg;
  clegg.type = "smc_clegg";
  EXPECT_EQ(r.SearchSpaceFor(smc).Dimension(), 3);
  EXPECT_EQ(r.SearchSpaceFor(clegg).Dimension(), 4);
}

TEST_F(RecipeFiles, AListedGainTakesDefaultsForWhatItOmits) {
  const std::string path = Write("r.yaml", "gains:\n  kD: {max: 50}\n  lambda1:\n");
  const TuningRecipe r = LoadTuningRecipe(path);
  ASSERT_EQ(r.gains.size(), 2u);  // only these are searched, in canonical order
  EXPECT_EQ(r.gains[0].name, "lambda1");
  EXPECT_EQ(r.gains[0].max, 40.0);
  EXPECT_EQ(r.gains[1].name, "kD");
  EXPECT_EQ(r.gains[1].min, 0.1);
  EXPECT_EQ(r.gains[1].max, 50.0);
}

TEST_F(RecipeFiles, UnknownGainNamesTheFileLineAndTheClosestGain) {
  const std::string e = RecipeError("name: x\ngains:\n  lamda1: {min: 1, max: 40}\n");
  EXPECT_CONTAINS(e, "bad.yaml:3: gains.lamda1: unknown key (did you mean 'lambda1'?)");
}

TEST_F(RecipeFiles, LowerBoundNotBelowUpperBound) {
  EXPECT_CONTAINS(RecipeError("gains:\n  kD: {min: 5, max: 5}\n"),
                  "bad.yaml:2: gains.kD.min: the lower bound must be < the upper bound, got min 5 >= max 5");
  EXPECT_CONTAINS(RecipeError("gains:\n  lambda1:\n    max: 0.5\n"),
                  "bad.yaml:3: gains.lambda1.max: the lower bound must be < the upper bound, got min 1 >= max 0.5");
}

TEST_F(RecipeFiles, BoundsOutsideTheGainsDomainAndLogScaleOfZero) {
  EXPECT_CONTAINS(RecipeError("gains:\n  K_Cl: {min: 0, max: 1.5}\n"), "bad.yaml:2: gains.K_Cl.max: must be in [0, 1]");
  EXPECT_CONTAINS(RecipeError("gains:\n  kD: {min: 0, max: 5, scale: log}\n"),
                  "bad.yaml:2: gains.kD.min: a log scale needs min > 0, got min 0");
  EXPECT_CONTAINS(RecipeError("gains:\n  delta: {min: 0.1, max: 1, scale: exp}\n"),
                  "bad.yaml:2: gains.delta.scale: unknown value 'exp'; expected one of log | linear");
}

TEST_F(RecipeFiles, UnknownMetricInObjectivesOrConstraints) {
  EXPECT_CONTAINS(RecipeError("objectives: [IAE, TVU]\n"),
                  "bad.yaml:1: objectives[1]: unknown value 'TVU'; expected one of IAE | ISE | TVu | TVu_D | "
                  "max_error | resets | ITAE (did you mean 'TVu'?)");
  EXPECT_CONTAINS(RecipeError("constraints:\n  - {metric: max_eror, max: 0.2}\n"),
                  "bad.yaml:2: constraints[0].metric: unknown value 'max_eror'");
  EXPECT_CONTAINS(RecipeError("objectives: [IAE]\n"), "bad.yaml:1: objectives: expected a list of 2 metrics");
  EXPECT_CONTAINS(RecipeError("objectives: [IAE, IAE]\n"), "objectives[1]: the two objectives must differ");
  EXPECT_CONTAINS(RecipeError("constraints:\n  - {metric: max_error}\n"),
                  "bad.yaml:2: constraints[0]: a constraint needs max and/or min");
}

TEST_F(RecipeFiles, BudgetMustBePositive) {
  EXPECT_CONTAINS(RecipeError("budget: {evaluations: 0}\n"), "bad.yaml:1: budget.evaluations: must be > 0, got 0");
  EXPECT_CONTAINS(RecipeError("budget:\n  seconds: -5\n"), "bad.yaml:2: budget.seconds: must be > 0, got -5");
  EXPECT_CONTAINS(RecipeError("budget: {starts: 0}\n"), "bad.yaml:1: budget.starts: must be >= 1, got 0");
  EXPECT_CONTAINS(RecipeError("budget: {evaluatons: 10}\n"),
                  "bad.yaml:1: budget.evaluatons: unknown key (did you mean 'evaluations'?)");
}

TEST_F(RecipeFiles, FrontMethodPointsAndThreads) {
  EXPECT_CONTAINS(RecipeError("front: {method: epsilon, points: 15}\n"),
                  "bad.yaml:1: front.method: unknown value 'epsilon'; expected one of epsilon_constraint | tchebycheff");
  EXPECT_CONTAINS(RecipeError("front: {points: 1}\n"), "bad.yaml:1: front.points: must be >= 2, got 1");
  EXPECT_CONTAINS(RecipeError("threads: -1\n"), "bad.yaml:1: threads: must be >= 0, got -1");
  EXPECT_CONTAINS(RecipeError("seeds: 3\n"), "bad.yaml:1: seeds: unknown key (did you mean 'seed'?)");
}

TEST_F(RecipeFiles, TheShippedStudyComposesScenarioRecipeAndControllers) {
  const TuningStudy t = LoadTuningStudy(std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/pareto_paper.yaml");
  EXPECT_EQ(t.study.scenario.name, "pareto_paper");
  EXPECT_EQ(t.study.scenario.simulation.duration, 40.0);
  EXPECT_EQ(t.recipe.name, "iae_tvu");
  EXPECT_EQ(t.tune, (std::vector<std::string>{"SMC", "SMC+Clegg"}));
  ASSERT_EQ(t.study.controllers.size(), 2u);
  EXPECT_EQ(t.study.controllers[0].lambda1, 28.0);  // the paper's gains, from paper.yaml
}

TEST_F(RecipeFiles, AStudyMayOverrideRecipeKeysOrInlineARecipe) {
  Write("r.yaml", "name: base\nbudget: {evaluations: 500, starts: 3}\nseed: 4\n");
  const std::string path = Write("s.yaml",
                                 "name: s\nsimulation: {duration: 2}\n"
                                 "tuning: {include: r.yaml, budget: {evaluations: 50}}\ntune: [SMC]\n");
  const TuningStudy t = LoadTuningStudy(path);
  EXPECT_EQ(t.recipe.name, "base");
  EXPECT_EQ(t.recipe.evaluations, 50);
  EXPECT_EQ(t.recipe.starts, 3);  // merged key by key
  EXPECT_EQ(t.recipe.seed, 4u);
  EXPECT_EQ(t.tune, (std::vector<std::string>{"SMC"}));
  const TuningStudy inline_recipe = LoadTuningStudy(Write("i.yaml", "name: i\ntuning: {front: {points: 5}}\n"));
  EXPECT_EQ(inline_recipe.recipe.points, 5);
  EXPECT_EQ(inline_recipe.tune, (std::vector<std::string>{"SMC", "SMC+Clegg"}));  // default: all
}

TEST_F(RecipeFiles, StudyErrorsPointAtTheirFileAndLine) {
  EXPECT_CONTAINS(StudyError("name: s\ntune: [SMC, SMC+Cleg]\n"),
                  "study.yaml:2: tune[1]: unknown value 'SMC+Cleg'; expected one of SMC | SMC+Clegg (did you mean "
                  "'SMC+Clegg'?)");
  EXPECT_CONTAINS(StudyError("name: s\ntune: [SMC, SMC]\n"), "study.yaml:2: tune[1]: controller 'SMC' is listed twice");
  EXPECT_CONTAINS(StudyError("name: s\ntunning: x.yaml\n"), "study.yaml:2: tunning: unknown key (did you mean");
  EXPECT_CONTAINS(StudyError("name: s\ntuning: missing.yaml\n"), "missing.yaml");
  // An error inside the recipe a study includes names the recipe's file.
  Write("bad_recipe.yaml", "name: r\ngains:\n  kD: {min: 3, max: 2}\n");
  EXPECT_CONTAINS(StudyError("name: s\ntuning: bad_recipe.yaml\n"), "bad_recipe.yaml:3: gains.kD.min: the lower bound");
}

// ---- the CLI: exit code 2 and the message on stderr ----

using testing_util::Output;
using testing_util::RunCli;

TEST_F(RecipeFiles, TheCliExitsWithTwoOnABadRecipeAndWritesNothing) {
  Write("bad_recipe.yaml", "name: r\nbudget: {evaluations: -3}\n");
  const std::string study = Write("s.yaml", "name: s\nsimulation: {duration: 1}\ntuning: bad_recipe.yaml\n");
  const fs::path out = dir_ / "out";
  const Output o = RunCli("tune " + study + " --out " + out.string(), dir_);
  EXPECT_EQ(o.code, 2);
  EXPECT_CONTAINS(o.err, "bad_recipe.yaml:2: budget.evaluations: must be > 0, got -3");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace cleggtune::tuning
