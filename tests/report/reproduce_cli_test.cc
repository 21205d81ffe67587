// `cleggtune reproduce` end to end on a short study: the --json contract of
// issue 5, the files it writes, the progress line, --check, bad input -> 2.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "report_test_util.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::RunCommand;
using cleggtune::testing_util::TempDir;

Output Cli(const std::string& args, const fs::path& dir) {
  return RunCommand(std::string(CLEGGTUNE_CLI) + " " + args, dir);
}

TEST(ReproduceCli, JsonHasTable1AndClaimsAndTheFilesAreWritten) {
  TempDir tmp;
  const fs::path study = tmp.Write("short.yaml", cleggtune::testing_util::kShortReproduceStudy);
  const fs::path out = tmp.path() / "out";
  const Output o = Cli("reproduce " + study.string() + " --json --no-figures --out " + out.string(), tmp.path());
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["study"], "short_repro");
  ASSERT_EQ(j["table1"].size(), 6u);
  for (const auto& row : j["table1"]) {
    for (const char* key : {"platform", "controller", "status", "IAE", "ISE", "TVu", "TVu_D", "max_error"})
      EXPECT_TRUE(row.contains(key)) << key;
    EXPECT_EQ(row["status"], "ok");
  }
  EXPECT_EQ(j["table1"][0]["platform"], "dynamic");
  EXPECT_EQ(j["table1"][0]["controller"], "SMC");
  ASSERT_EQ(j["claims"].size(), 12u);
  for (const auto& c : j["claims"]) {
    EXPECT_TRUE(c["holds"].is_boolean());
    EXPECT_TRUE(c["metric"] == "IAE" || c["metric"] == "ISE" || c["metric"] == "TVu" || c["metric"] == "TVu_D");
  }
  for (const char* name : {"tables.json", "config.yaml", "report.md", "report.html"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  EXPECT_NE(o.err.find("reproduce short_repro:"), std::string::npos) << "no progress line on stderr";

  // The written config reads back, and --check agrees with what was written.
  const Output again = Cli("reproduce " + (out / "config.yaml").string() + " --check --check-file " +
                               (out / "tables.json").string(),
                           tmp.path());
  EXPECT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("agree"), std::string::npos) << again.out;
}

TEST(ReproduceCli, CheckFailsOnStaleTables) {
  TempDir tmp;
  const fs::path study = tmp.Write("short.yaml", cleggtune::testing_util::kShortReproduceStudy);
  const fs::path stale = tmp.Write("stale.json", R"({"study": "short_repro", "table1": []})");
  const Output o = Cli("reproduce " + study.string() + " --check --check-file " + stale.string(), tmp.path());
  EXPECT_EQ(o.code, 1) << o.out << o.err;
  EXPECT_NE(o.out.find("difference"), std::string::npos) << o.out;
}

TEST(ReproduceCli, BadInputExitsWithTwoAndWritesNothing) {
  TempDir tmp;
  const fs::path study = tmp.Write("bad.yaml", "name: bad\nreproduce:\n  k_cl: [0, 2]\n");
  const fs::path out = tmp.path() / "out";
  const Output o = Cli("reproduce " + study.string() + " --out " + out.string(), tmp.path());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("bad.yaml:3"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("reproduce.k_cl"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(Cli("reproduce " + (tmp.path() / "missing.yaml").string(), tmp.path()).code, 2);
}

}  // namespace
