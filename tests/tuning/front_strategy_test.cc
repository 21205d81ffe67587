// The search strategies behind FrontSearchOptions::search are a catalogue
// (src/tuning/front_strategy.h): a strategy registered by name is what
// SearchFront runs and what the recipe key front.search accepts, and a name
// nobody registered is refused with the recipe's file:line and the names
// that exist.
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/recipe.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"
#include "tuning/front_strategy.h"

namespace cleggtune::tuning {
namespace {
namespace fs = std::filesystem;

// A third strategy in a few lines: one design round of 7 points.
class DesignOnly : public internal::FrontStrategy {
 public:
  internal::StrategyOutcome Run(internal::SearchRounds& rounds) override {
    rounds.Design(7);
    return {"design only, " + std::to_string(rounds.remaining()) + " queries left", 0.0};
  }
};

// Registered once per test program (the catalogue is process-wide).
SearchKind DesignOnlyKind() {
  static const bool registered = [] {
    internal::RegisterFrontStrategy(
        {"test_design_only", "a design round only", [] { return std::unique_ptr<internal::FrontStrategy>(new DesignOnly); }});
    return true;
  }();
  (void)registered;
  SearchKind kind;
  EXPECT_TRUE(ParseSearchKind("test_design_only", &kind));
  return kind;
}

FunctionProblem Linear() {
  return FunctionProblem(2, {"f1", "f2"}, [](const std::vector<double>& x) {
    Evaluation e;
    e.metrics = {x[0], 1.0 - x[0] + x[1]};
    return e;
  });
}

TEST(FrontStrategy, TheBuiltInStrategiesAreRegisteredUnderTheirRecipeNames) {
  const std::vector<std::string> names = SearchKindNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "surrogate");
  EXPECT_EQ(names[1], "classic");
  SearchKind kind;
  ASSERT_TRUE(ParseSearchKind("classic", &kind));
  EXPECT_EQ(kind, SearchKind::kClassic);
  EXPECT_STREQ(ToString(kind), "classic");
  EXPECT_EQ(SearchKind{}, SearchKind::kSurrogate);
  EXPECT_FALSE(ParseSearchKind("bayes", &kind));
  EXPECT_EQ(kind, SearchKind::kClassic);  // unchanged
  EXPECT_FALSE(ParseSearchKind("", &kind));
}

TEST(FrontStrategy, ARegisteredStrategyIsWhatSearchFrontRuns) {
  FrontSearchOptions o;
  o.objectives = {"f1", "f2"};
  o.search = DesignOnlyKind();
  EXPECT_STREQ(ToString(o.search), "test_design_only");
  o.max_evaluations = 50;
  o.max_seconds = 600;
  o.threads = 2;
  const FunctionProblem problem = Linear();
  const FrontSearchResult r = SearchFront(problem, o);
  EXPECT_EQ(r.status, SearchStatus::kCompleted);
  EXPECT_EQ(r.message, "design only, 43 queries left");
  EXPECT_EQ(r.rounds, 1);
  EXPECT_EQ(r.queries, 7);
  ASSERT_EQ(r.archive.size(), 7u);
  for (const ArchiveEntry& e : r.archive) EXPECT_EQ(e.subproblem, "design");
  EXPECT_FALSE(r.front.empty());
}

TEST(FrontStrategy, ANameCannotBeRegisteredTwiceNorEmpty) {
  DesignOnlyKind();
  const auto make = [] { return std::unique_ptr<internal::FrontStrategy>(new DesignOnly); };
  EXPECT_THROW(internal::RegisterFrontStrategy({"test_design_only", "again", make}), std::invalid_argument);
  EXPECT_THROW(internal::RegisterFrontStrategy({"classic", "again", make}), std::invalid_argument);
  EXPECT_THROW(internal::RegisterFrontStrategy({"", "no name", make}), std::invalid_argument);
}

class StrategyRecipe : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-strategy"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& text) {
    std::ofstream(dir_ / "recipe.yaml") << text;
    return (dir_ / "recipe.yaml").string();
  }
  fs::path dir_;
};

TEST_F(StrategyRecipe, TheRecipeAcceptsARegisteredNameAndWritesItBack) {
  const SearchKind kind = DesignOnlyKind();
  const TuningRecipe r = LoadTuningRecipe(Write("name: third\nfront: {search: test_design_only}\n"));
  EXPECT_EQ(r.search, kind);
  EXPECT_EQ(r.SearchOptions().search, kind);
  EXPECT_EQ(ParseTuningRecipe(ToYaml(r), "resolved").search, kind);
  EXPECT_NE(ToYaml(r).find("search: test_design_only"), std::string::npos) << ToYaml(r);
}

TEST_F(StrategyRecipe, AnUnknownNameIsRefusedWithFileLineAndTheRegisteredNames) {
  DesignOnlyKind();
  const std::string path = Write("name: typo\n\nfront:\n  search: clasic\n");
  try {
    LoadTuningRecipe(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(std::string(e.what()), path + ":4: front.search: unknown value 'clasic'");
    EXPECT_CONTAINS(std::string(e.what()), "surrogate | classic | test_design_only");
  }
}

}  // namespace
}  // namespace cleggtune::tuning
