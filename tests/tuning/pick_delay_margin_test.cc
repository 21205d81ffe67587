// `pick --delay-margin` on a copy of the committed results/pareto_paper: the
// margin line on stdout and as the last (comment) line of STUDY.yaml, with
// the recipe's max_error bound as the tracking criterion; the study's keys
// are those of a pick without the flag.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/tuning/pick.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune::tuning {
namespace {

namespace fs = std::filesystem;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCli;

TEST(PickDelayMargin, ReportsTheMarginWithTheRecipesBound) {
  const fs::path root = testing_util::FreshTestDirectory("cleggtune-pick-delay");
  const fs::path results = root / "results";
  fs::create_directories(results);
  const fs::path source = fs::path(CLEGGTUNE_SOURCE_DIR) / "results/pareto_paper";
  for (const char* f : {"study.yaml", "recipe.yaml", "summary.json", "front_SMC.csv", "front_SMC_Clegg.csv"})
    fs::copy_file(source / f, results / f);
  PickRule knee;
  knee.kind = PickRule::Kind::kKnee;
  const Pick pick = PickFromResults(results.string(), "SMC+Clegg", knee);
  ASSERT_TRUE(pick.max_error_bound.has_value());
  EXPECT_EQ(*pick.max_error_bound, 0.2);  // the recipe's constraint, read from summary.json

  // The same --out twice (the header records the command line): without the
  // flag, then with it.
  const std::string out = (root / "knee.yaml").string();
  const Output plain = RunCli("pick '" + results.string() + "' --controller SMC+Clegg --knee --out '" + out + "'", root);
  const std::string without = ReadText(out);
  const Output o =
      RunCli("pick '" + results.string() + "' --controller SMC+Clegg --knee --delay-margin --out '" + out + "'", root);
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string marker = "delay margin beyond plant.input_delay 0 ms: simulated ";
  EXPECT_NE(o.out.find(marker), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("(max_error <= 0.2 m)"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("(reset_every_sample)"), std::string::npos) << o.out;
  const std::string with = ReadText(out);
  // The same study, plus one comment line at the end.
  ASSERT_GT(with.size(), without.size());
  const std::string last = with.substr(with.rfind('\n', with.size() - 2) + 1);
  EXPECT_EQ(last.rfind("# " + marker, 0), 0u) << last;
  EXPECT_EQ(with.substr(0, with.size() - last.size()), without);
  fs::remove_all(root);
}

}  // namespace
}  // namespace cleggtune::tuning
