// The zero band of a searched gain (`zero: true`, the pole of a reset
// element): x in [0, 0.1) is the value 0, [0.1, 1] the range. Mapping, round
// trips, bounds; the recipe key; the reset family's default search spaces
// and per-controller gains in a recipe.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/recipe.h"
#include "cleggtune/tuning/search_space.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

GainRange Pole() { return GainRange{"pole", 0.05, 50.0, GainScale::kLog, true}; }

TEST(ZeroBand, TheBottomTenthOfTheCoordinateIsZero) {
  const GainRange g = Pole();
  EXPECT_EQ(GainRange::kZeroBand, 0.1);
  EXPECT_EQ(g.ToValue(0.0), 0.0);
  EXPECT_EQ(g.ToValue(0.05), 0.0);
  EXPECT_EQ(g.ToValue(std::nextafter(0.1, 0.0)), 0.0);
  EXPECT_EQ(g.ToValue(0.1), 0.05);  // x0 is min exactly
  EXPECT_EQ(g.ToValue(1.0), 50.0);
  // [x0, 1] is log over [min, max]: the middle, x = 0.55, is the geometric
  // mean sqrt(0.05 * 50) = 1.58113883008 (12 digits).
  EXPECT_EQ(g.ToValue(0.55), 1.58113883008);
  // A quarter of the way: 0.05 * 1000^0.25.
  EXPECT_NEAR(g.ToValue(0.1 + 0.25 * 0.9), 0.05 * std::pow(1000.0, 0.25), 1e-11);
  // Outside [0, 1]: clamped.
  EXPECT_EQ(g.ToValue(-0.5), 0.0);
  EXPECT_EQ(g.ToValue(1.5), 50.0);
}

TEST(ZeroBand, ZeroMapsToTheMiddleOfTheBandAndValuesRoundTrip) {
  const GainRange g = Pole();
  EXPECT_EQ(g.ToScaled(0.0), 0.05);
  EXPECT_EQ(g.ToValue(g.ToScaled(0.0)), 0.0);
  EXPECT_EQ(g.ToScaled(0.05), 0.1);
  EXPECT_EQ(g.ToScaled(50.0), 1.0);
  EXPECT_NEAR(g.ToScaled(1.58113883008), 0.55, 1e-12);
  for (double v : {0.05, 0.1, 0.37, 1.0, 2.0, 12.5, 49.999, 50.0}) {
    EXPECT_EQ(g.ToValue(g.ToScaled(v)), v) << v;
    EXPECT_GE(g.ToScaled(v), 0.1) << v;
  }
  // Between 0 and min: the range's lower end, x0 (the band is for 0 only).
  EXPECT_EQ(g.ToScaled(0.01), 0.1);
  // A linear range with a zero band: [x0, 1] linear over [min, max].
  const GainRange lin{"k2", 0.5, 2.5, GainScale::kLinear, true};
  EXPECT_EQ(lin.ToValue(0.02), 0.0);
  EXPECT_EQ(lin.ToValue(0.55), 1.5);
  EXPECT_NEAR(lin.ToScaled(1.5), 0.55, 1e-15);
  EXPECT_EQ(lin.ToScaled(0.0), 0.05);
}

TEST(ZeroBand, BoundsAreTheRangesEndsNotTheZeroValue) {
  const GainRange g = Pole();
  const double tol = SearchSpace::kOnBoundTolerance;
  EXPECT_STREQ(g.BoundAt(0.0, tol), "");   // the value 0: searched, not a bound
  EXPECT_STREQ(g.BoundAt(0.05, tol), "");
  EXPECT_STREQ(g.BoundAt(0.1, tol), "min");
  EXPECT_STREQ(g.BoundAt(0.1 + 0.0009, tol), "min");   // within 0.1 % of the span 0.9
  EXPECT_STREQ(g.BoundAt(0.1 + 0.00095, tol), "");
  EXPECT_STREQ(g.BoundAt(0.5, tol), "");
  EXPECT_STREQ(g.BoundAt(1.0 - 0.0009, tol), "max");
  EXPECT_STREQ(g.BoundAt(1.0 - 0.00095, tol), "");
  // Without a zero band the semantics are the old ones: within tol of 0 or 1.
  const GainRange lambda{"lambda1", 1.0, 40.0, GainScale::kLog};
  EXPECT_STREQ(lambda.BoundAt(0.0, tol), "min");
  EXPECT_STREQ(lambda.BoundAt(0.001, tol), "min");
  EXPECT_STREQ(lambda.BoundAt(0.0011, tol), "");
  EXPECT_STREQ(lambda.BoundAt(0.9995, tol), "max");
  SearchSpace space{{lambda, Pole()}};
  EXPECT_EQ(space.OnBound({0.0, 0.0}), std::vector<std::string>{"lambda1=min"});
  EXPECT_EQ(space.OnBound({0.5, 0.1}), std::vector<std::string>{"pole=min"});
  EXPECT_EQ(space.OnBound({0.5, 1.0}), std::vector<std::string>{"pole=max"});
  EXPECT_TRUE(space.OnBound({0.5, 0.04}).empty());
}

TEST(ZeroBand, WithoutItTheMappingIsTheOldOne) {
  // lambda1 [1, 40] log: x -> min (max/min)^x, rounded to 12 digits.
  const GainRange g{"lambda1", 1.0, 40.0, GainScale::kLog};
  for (double x : {0.0, 0.1, 0.05, 0.3, 0.77, 1.0}) {
    const double old = x == 0 ? 1.0 : x == 1 ? 40.0 : std::stod([&] {
      char b[32];
      std::snprintf(b, sizeof b, "%.12g", 1.0 * std::exp(x * std::log(40.0)));
      return std::string(b);
    }());
    EXPECT_EQ(g.ToValue(x), old) << x;
    EXPECT_NEAR(g.ToScaled(g.ToValue(x)), x, 1e-11) << x;
  }
  EXPECT_EQ(g.ToScaled(0.5), 0.0);  // below min: clamped to the bound
}

class ZeroBandRecipes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-zero");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  ConfigError RecipeError(const std::string& text) {
    const std::string path = Write("r.yaml", text);
    try {
      LoadTuningRecipe(path);
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "no error for " << text;
    return ConfigError("", 0, "", "");
  }
  fs::path dir_;
};

TEST_F(ZeroBandRecipes, TheZeroKeyIsReadCheckedAndWrittenOnlyWhenSet) {
  const TuningRecipe r = LoadTuningRecipe(Write("r.yaml", R"(gains:
  lambda1: {min: 2, max: 30, scale: log}
  pole: {min: 0.1, max: 10, scale: log, zero: true}
  gamma: {min: 0, max: 1, scale: linear}
)"));
  ASSERT_EQ(r.gains.size(), 3u);
  EXPECT_FALSE(r.gains[0].zero);
  EXPECT_EQ(r.gains[1].name, "pole");
  EXPECT_TRUE(r.gains[1].zero);
  EXPECT_EQ(r.gains[1].min, 0.1);
  EXPECT_FALSE(r.gains[2].zero);
  const std::string yaml = ToYaml(r);
  EXPECT_CONTAINS(yaml, "  pole: {min: 0.1, max: 10, scale: log, zero: true}\n");
  EXPECT_CONTAINS(yaml, "  lambda1: {min: 2, max: 30, scale: log}\n");
  EXPECT_EQ(ToYaml(ParseTuningRecipe(yaml, "back.yaml")), yaml);
  // Not written: the pole's default (zero: true) is laid under.
  const TuningRecipe d = LoadTuningRecipe(Write("d.yaml", "gains:\n  pole: {min: 1, max: 5}\n"));
  EXPECT_TRUE(d.gains[0].zero);
  EXPECT_EQ(d.gains[0].scale, GainScale::kLog);
  const TuningRecipe off = LoadTuningRecipe(Write("o.yaml", "gains:\n  pole: {min: 1, max: 5, zero: false}\n"));
  EXPECT_FALSE(off.gains[0].zero);
}

TEST_F(ZeroBandRecipes, AZeroBandOutsideTheDomainOrOverlappingTheRangeIsRefused) {
  const ConfigError l = RecipeError("gains:\n  lambda1:\n    min: 1\n    max: 40\n    zero: true\n");
  EXPECT_EQ(l.line(), 5);
  EXPECT_EQ(l.key(), "gains.lambda1.zero");
  EXPECT_CONTAINS(l.what(), "zero: true searches lambda1 = 0, which is outside its allowed values (> 0)");
  const ConfigError m = RecipeError("gains:\n  gamma: {min: 0, max: 1, scale: linear, zero: true}\n");
  EXPECT_EQ(m.line(), 2);
  EXPECT_CONTAINS(m.what(), "zero: true needs min > 0 (0 is searched separately, below the range), got min 0");
  const ConfigError t = RecipeError("gains:\n  pole: {min: 1, max: 5, zero: 1}\n");
  EXPECT_EQ(t.key(), "gains.pole.zero");
}

TEST_F(ZeroBandRecipes, TheShippedRecipesKeepTheirSearchSpaces) {
  for (const char* name : {"iae_tvu.yaml", "ci_small.yaml"}) {
    const TuningRecipe r = LoadTuningRecipe(std::string(CLEGGTUNE_SOURCE_DIR) + "/tuning/" + name);
    ASSERT_EQ(r.gains.size(), 4u) << name;
    for (const GainRange& g : r.gains) EXPECT_FALSE(g.zero) << name << " " << g.name;
    EXPECT_EQ(ToYaml(r).find("zero"), std::string::npos) << name;
    ControllerConfig smc;
    smc.type = "smc";
    EXPECT_EQ(r.SearchSpaceFor(smc).Dimension(), 3) << name;
  }
}

TEST_F(ZeroBandRecipes, EachTypeSearchesItsOwnDefaultSpace) {
  const TuningRecipe r;  // gains: null
  ControllerConfig c;
  c.type = "smc_reset";
  SearchSpace s = r.SearchSpaceFor(c);
  ASSERT_EQ(s.Dimension(), 6);
  EXPECT_EQ(s.gains[4].name, "pole");
  EXPECT_TRUE(s.gains[4].zero);
  EXPECT_EQ(s.gains[4].scale, GainScale::kLog);
  EXPECT_EQ(s.gains[5].name, "gamma");
  EXPECT_EQ(s.gains[5].min, -0.5);
  c.type = "sta";
  s = r.SearchSpaceFor(c);
  ASSERT_EQ(s.Dimension(), 4);
  EXPECT_EQ(s.gains[1].name, "k1");
  EXPECT_EQ(s.gains[2].name, "k2");
  EXPECT_EQ(s.gains[2].scale, GainScale::kLog);
  // The union of the types' spaces: every searchable gain, the paper's four first.
  std::vector<std::string> names;
  for (const GainRange& g : TuningRecipe::DefaultGains()) names.push_back(g.name);
  EXPECT_EQ(names, (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl", "pole", "gamma", "k1", "k2"}));
  // GainNames() adds the opt-in gains (the reset rule's regularisation) after them.
  std::vector<std::string> all = names;
  all.insert(all.end(), {"reset_dwell", "reset_deadband"});
  EXPECT_EQ(all, ClosedLoopProblem::GainNames());
}

TEST_F(ZeroBandRecipes, GainsByControllerChooseEachControllersGains) {
  Write("recipe.yaml", R"(gains: null
gains_by_controller:
  FORE: [pole, lambda1, kD]
  partial: [gamma]
)");
  const std::string study = Write("study.yaml", R"(name: s
tuning: recipe.yaml
controllers:
  - {name: FORE, type: smc_reset}
  - {name: partial, type: smc_reset}
  - {name: other, type: smc_reset}
)");
  const TuningStudy t = LoadTuningStudy(study);
  const SearchSpace fore = t.recipe.SearchSpaceFor(t.study.controllers[0]);
  ASSERT_EQ(fore.Dimension(), 3);
  EXPECT_EQ(fore.gains[0].name, "lambda1");  // registry order, whatever the file's
  EXPECT_EQ(fore.gains[1].name, "kD");
  EXPECT_EQ(fore.gains[2].name, "pole");
  EXPECT_TRUE(fore.gains[2].zero);  // the type's default bounds
  const SearchSpace partial = t.recipe.SearchSpaceFor(t.study.controllers[1]);
  ASSERT_EQ(partial.Dimension(), 1);
  EXPECT_EQ(partial.gains[0].name, "gamma");
  EXPECT_EQ(t.recipe.SearchSpaceFor(t.study.controllers[2]).Dimension(), 6);
  const std::string yaml = ToYaml(t.recipe);
  EXPECT_CONTAINS(yaml, "gains_by_controller:\n  FORE: [lambda1, kD, pole]\n  partial: [gamma]\n");
  const TuningRecipe back = ParseTuningRecipe(yaml, "back.yaml");
  ASSERT_EQ(back.gains_by_controller.size(), 2u);
  EXPECT_EQ(back.gains_by_controller[0].gains, (std::vector<std::string>{"lambda1", "kD", "pole"}));
}

TEST_F(ZeroBandRecipes, GainsByControllerNamingWhatTheStudyLacksAreRefused) {
  Write("r1.yaml", "gains_by_controller:\n  FORE: [lambda1]\n  SMC: [pole]\n");
  const std::string s1 = Write("s1.yaml", "tuning: r1.yaml\ncontrollers:\n  - {name: FORE, type: smc_reset}\n  - {name: SMC, type: smc}\n");
  try {
    LoadTuningStudy(s1);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), (dir_ / "r1.yaml").string());
    EXPECT_EQ(e.line(), 3);
    EXPECT_CONTAINS(e.what(), "pole is not a gain of controller 'SMC' (type smc)");
  }
  Write("r2.yaml", "gains_by_controller:\n  FOR: [lambda1]\n");
  const std::string s2 = Write("s2.yaml", "tuning: r2.yaml\ncontrollers:\n  - {name: FORE, type: smc_reset}\n");
  try {
    LoadTuningStudy(s2);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_CONTAINS(e.what(), "no controller named 'FOR' in the study (its controllers: FORE) (did you mean 'FORE'?)");
  }
  const ConfigError bad = RecipeError("gains_by_controller:\n  FORE: [lambda1, polee]\n");
  EXPECT_EQ(bad.line(), 2);
  EXPECT_CONTAINS(bad.what(), "did you mean 'pole'?");
  const ConfigError twice = RecipeError("gains_by_controller:\n  FORE: [pole, pole]\n");
  EXPECT_CONTAINS(twice.what(), "pole is listed twice");
  const ConfigError empty = RecipeError("gains_by_controller:\n  FORE: []\n");
  EXPECT_CONTAINS(empty.what(), "expected at least one gain");
}

TEST(ZeroBandProblem, TheZeroBandReachesTheController) {
  // A controller with the pole searched: x in the band runs the Clegg
  // integrator (pole = 0), the bottom of the range pole = min.
  const Scenario scenario;
  const ClosedLoop loop(scenario);
  ControllerConfig c;
  c.name = "FORE";
  c.type = "smc_reset";
  const ClosedLoopProblem p(loop, c, SearchSpace{{GainRange{"pole", 0.05, 50.0, GainScale::kLog, true}}},
                            ClosedLoopProblem::GainNames());
  EXPECT_EQ(p.Controller({0.03}).pole, 0.0);
  EXPECT_EQ(p.Controller({0.1}).pole, 0.05);
  EXPECT_EQ(p.ScaledOf(c), std::vector<double>{0.05});  // the default pole 0
  // The recorded parameters (here every gain): NaN where the type has none (k1, k2).
  const std::vector<double> params = p.Parameters({1.0});
  ASSERT_EQ(params.size(), ClosedLoopProblem::GainNames().size());
  EXPECT_EQ(params[4], 50.0);
  EXPECT_TRUE(std::isnan(params[6]));
  EXPECT_TRUE(std::isnan(params[7]));
  EXPECT_EQ(p.ControllerWithParameters(params).pole, 50.0);
  // A gain the type does not have is refused.
  ControllerConfig sta;
  sta.type = "sta";
  EXPECT_THROW(ClosedLoopProblem(loop, sta, SearchSpace{{GainRange{"kD", 0.1, 20, GainScale::kLog}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune::tuning
