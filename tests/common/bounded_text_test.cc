// Bounded reading of CSV tables (the line and cell caps, with the line and
// byte offset in the message) and bounded, escaped excerpts of input text
// in messages; a results directory's files are read only inside it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

TEST(Excerpt, QuotesAtMostSixtyBytesWithControlCharactersEscaped) {
  EXPECT_EQ(QuoteExcerpt("abc"), "'abc'");
  EXPECT_EQ(QuoteExcerpt("a\nb\rc\td\x1b[2J\x7f'\\"), "'a\\nb\\rc\\td\\x1b[2J\\x7f\\'\\\\'");
  EXPECT_EQ(QuoteExcerpt(std::string(268435456 / 4096, 'x')),
            std::string(1, '\'') + std::string(60, 'x') + "...' (65536 bytes)");
  // UTF-8 is kept, except C1 controls; a byte that is not UTF-8 is escaped.
  EXPECT_EQ(QuoteExcerpt("\xc2\xb5s \xc2\x9b \xff"), "'\xc2\xb5s \\xc2\\x9b \\xff'");
  EXPECT_EQ(EscapeControlCharacters("it's a\\b\nc"), "it's a\\b\\nc");
}

class CsvTableRead : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-csv-table"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Error(const std::string& text, const CsvLimits& limits) {
    std::ofstream(dir_ / "t.csv", std::ios::binary) << text;
    InputFile file = InputFile::Open((dir_ / "t.csv").string(), "table");
    try {
      ReadCsvTable(file, limits);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(CsvTableRead, ReadsRowsWithTheirLines) {
  std::ofstream(dir_ / "t.csv") << "a,b\r\n1,\"x,y\"\n\n2,3";
  InputFile file = InputFile::Open((dir_ / "t.csv").string(), "table");
  const CsvTable t = ReadCsvTable(file);
  EXPECT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"1", "x,y"}));
  EXPECT_EQ(t.lines, (std::vector<int>{2, 4}));
}

TEST_F(CsvTableRead, ALineOverTheCapIsRefusedWithItsByteOffset) {
  CsvLimits limits;
  limits.max_line_bytes = 32;
  const std::string e = Error("a,b\n1,2\n" + std::string(100, 'z') + "\n3,4\n", limits);
  EXPECT_CONTAINS(e, "t.csv:3: line 3 (at byte offset 8) is longer than the 32 bytes a line may have");
  EXPECT_CONTAINS(e, std::string(1, '\'') + std::string(60, 'z') + "...'");
  // The last line, without a line break, too.
  EXPECT_CONTAINS(Error("a,b\n" + std::string(100, 'z'), limits), "t.csv:2: line 2 (at byte offset 4)");
  limits.max_line_bytes = 100;
  EXPECT_EQ(Error("a,b\n" + std::string(100, 'z') + "\n", limits), "no error");
}

TEST_F(CsvTableRead, ACellOverTheCapIsRefusedWithItsColumn) {
  CsvLimits limits;
  limits.max_cell_bytes = 4;
  EXPECT_CONTAINS(Error("a,b\n1,22222\n", limits), "t.csv:2: b: cell 2 ('b') is 5 bytes, longer than the 4 bytes");
  EXPECT_CONTAINS(Error("", limits), "the file is empty");
}

TEST_F(CsvTableRead, OpenInsideRefusesALinkThatLeadsOut) {
  fs::create_directories(dir_ / "results");
  std::ofstream(dir_ / "secret") << "SECRET\n";
  std::ofstream(dir_ / "results" / "inner") << "inner\n";
  fs::create_symlink(dir_ / "secret", dir_ / "results" / "out");
  fs::create_symlink("inner", dir_ / "results" / "in");
  fs::create_symlink(dir_ / "nowhere", dir_ / "results" / "dangling");
  const std::string results = (dir_ / "results").string();
  EXPECT_EQ(InputFile::OpenInside(results, "in", "file").ReadAll(), "inner\n");
  for (const char* name : {"out", "dangling"}) {
    try {
      InputFile::OpenInside(results, name, "file");
      ADD_FAILURE() << name << ": not refused";
    } catch (const ConfigError& e) {
      EXPECT_CONTAINS(e.what(), results + "/" + name + ": cannot open file '" + results + "/" + name +
                                    "': it is a symbolic link that leads out of " + results);
      EXPECT_EQ(std::string(e.what()).find("SECRET"), std::string::npos);
    }
  }
  EXPECT_TRUE(ExistsInside(results, "dangling"));
  EXPECT_FALSE(ExistsInside(results, "absent"));
}

}  // namespace
}  // namespace cleggtune
