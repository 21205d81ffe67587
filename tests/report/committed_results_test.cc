// results/paper/ is what `cleggtune reproduce` writes: regenerate the tables
// of studies/paper.yaml and compare them with the committed tables.json
// within tolerance, so the committed results never go stale (issue 5). The
// only test of this folder that runs the full default reproduction (~10 s).
#include <filesystem>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/report/reproduce_config.h"
#include "cleggtune/report/tables.h"
#include "report_test_util.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadText;

const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

TEST(CommittedResults, PaperTablesMatchAFreshReproduction) {
  const fs::path committed = kSource / "results/paper/tables.json";
  ASSERT_TRUE(fs::exists(committed)) << committed << " is missing: run `cleggtune reproduce` and commit results/paper/";
  const ReproduceStudy rs = LoadReproduceStudy((kSource / "studies/paper.yaml").string());
  const Reproduction rep = RunReproduction(rs.study, rs.options);
  const std::vector<std::string> diffs = CompareTablesJson(ReadText(committed), ReproductionJson(rep));
  std::string list;
  for (std::size_t i = 0; i < diffs.size() && i < 25; ++i) list += "  " + diffs[i] + "\n";
  EXPECT_TRUE(diffs.empty()) << diffs.size() << " difference(s) between " << committed
                             << " and a fresh run; regenerate with `cleggtune reproduce` (from the repository "
                                "root) and commit results/paper/:\n"
                             << list;
}

TEST(CommittedResults, ReportFilesAndTheirFiguresArePresent) {
  const fs::path dir = kSource / "results/paper";
  for (const char* name : {"report.md", "report.html", "tables.json", "config.yaml"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  const std::string md = ReadText(dir / "report.md");
  const std::regex link(R"(\]\((figures/[^)]+)\))");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it, ++n)
    EXPECT_TRUE(fs::exists(dir / (*it)[1].str())) << (*it)[1].str();
  EXPECT_GT(n, 0u) << "the committed report has no figures";
  // The committed tables carry the issue's JSON keys.
  const auto j = nlohmann::json::parse(ReadText(dir / "tables.json"));
  EXPECT_EQ(j["table1"].size(), 6u);
  EXPECT_EQ(j["claims"].size(), 12u);
}

}  // namespace
}  // namespace cleggtune
