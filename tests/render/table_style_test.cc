// A table's Markdown separator row: `---:` after the first column by
// default, `---` for a kPlain table (report.md of a tuning study), and the
// same HTML for both.
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/render/document.h"

namespace cleggtune {
namespace {

TEST(DocumentTable, PlainTableWritesPlainSeparatorsAndDefaultAlignsNumbersRight) {
  const std::vector<std::vector<std::string>> rows = {{"controller", "IAE"}, {"SMC", "0.01"}};
  Document numbers, plain;
  numbers.Table(rows);
  plain.Table(rows, TableStyle::kPlain);
  EXPECT_EQ(RenderMarkdown(numbers), "| controller | IAE |\n|---|---:|\n| SMC | 0.01 |\n\n");
  EXPECT_EQ(RenderMarkdown(plain), "| controller | IAE |\n|---|---|\n| SMC | 0.01 |\n\n");
  EXPECT_EQ(RenderHtml(plain, "t", "."), RenderHtml(numbers, "t", "."));
}

TEST(DocumentTable, AHeaderOnlyTableKeepsItsSeparatorRow) {
  Document doc;
  doc.Table({{"controller", "status", "feasible"}}, TableStyle::kPlain);
  EXPECT_EQ(RenderMarkdown(doc), "| controller | status | feasible |\n|---|---|---|\n\n");
}

}  // namespace
}  // namespace cleggtune
