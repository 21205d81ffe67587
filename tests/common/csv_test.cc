// The one CSV splitter and field quoter (common/csv.h), on hand-written
// records.
#include "cleggtune/common/csv.h"

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

std::vector<std::string> Split(std::string_view record, const CsvDialect& dialect = {}, bool* closed = nullptr) {
  std::vector<std::string> fields;
  const bool ok = SplitCsvRecord(record, &fields, dialect);
  if (closed) *closed = ok;
  return fields;
}

using Fields = std::vector<std::string>;

TEST(Csv, SplitsPlainFieldsKeepingEveryByte) {
  EXPECT_EQ(Split("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(Split(""), (Fields{""}));
  EXPECT_EQ(Split(",,"), (Fields{"", "", ""}));
  EXPECT_EQ(Split("a,"), (Fields{"a", ""}));
  // Without trimming, spaces and a CR are data.
  EXPECT_EQ(Split(" a , b\r"), (Fields{" a ", " b\r"}));
}

TEST(Csv, QuotedFieldsFollowRfc4180) {
  EXPECT_EQ(Split(R"("a,b",c)"), (Fields{"a,b", "c"}));
  EXPECT_EQ(Split(R"(x,"say ""hi""",y)"), (Fields{"x", R"(say "hi")", "y"}));
  EXPECT_EQ(Split(R"("")"), (Fields{""}));
  EXPECT_EQ(Split(R"("""")"), (Fields{R"(")"}));
  EXPECT_EQ(Split("\"line\nbreak\",z"), (Fields{"line\nbreak", "z"}));
  // A quote inside an unquoted field is a character; text after a closing
  // quote up to the delimiter is dropped.
  EXPECT_EQ(Split(R"(a"b,c)"), (Fields{R"(a"b)", "c"}));
  EXPECT_EQ(Split(R"("ab"cd,e)"), (Fields{"ab", "e"}));
}

TEST(Csv, AnUnclosedQuoteIsReportedAndRunsToTheEnd) {
  bool closed = true;
  EXPECT_EQ(Split(R"(a,"b,c)", {}, &closed), (Fields{"a", "b,c"}));
  EXPECT_FALSE(closed);
  Split(R"(a,"b",c)", {}, &closed);
  EXPECT_TRUE(closed);
}

TEST(Csv, TrimmedDialectAsTheLogReaderUsesIt) {
  CsvDialect d;
  d.trim = true;
  d.single_quotes = true;
  EXPECT_EQ(Split("  a , b\t,c\r", d), (Fields{"a", "b", "c"}));
  EXPECT_EQ(Split(R"(  "x, y"  , 'z' , 'w)", d), (Fields{"x, y", "z", "'w"}));
  d.single_quotes = false;
  EXPECT_EQ(Split("'z'", d), (Fields{"'z'"}));
  // A tab delimiter is not trimmed away: empty cells stay cells.
  d.delimiter = '\t';
  EXPECT_EQ(Split("a\t\t b ", d), (Fields{"a", "", "b"}));
  d.delimiter = ';';
  EXPECT_EQ(Split("1,5; 2,5", d), (Fields{"1,5", "2,5"}));
}

TEST(Csv, ViewsOfEscapedFieldsLiveInTheScratch) {
  std::vector<std::string_view> fields;
  std::deque<std::string> scratch;
  const std::string record = R"(plain,"a""b","c")";
  ASSERT_TRUE(SplitCsvRecord(record, CsvDialect{}, &fields, &scratch));
  ASSERT_EQ(fields.size(), 3u);
  EXPECT_EQ(fields[0], "plain");
  EXPECT_EQ(fields[1], R"(a"b)");
  EXPECT_EQ(fields[2], "c");
  EXPECT_EQ(scratch.size(), 1u);  // only the field with an escape was copied
  EXPECT_EQ(fields[0].data(), record.data());
  EXPECT_EQ(fields[2].data(), record.data() + 14);
}

TEST(Csv, DetectsTheDelimiterOnTheHeader) {
  EXPECT_EQ(DetectCsvDelimiter("t,u;v\tw"), ',');
  EXPECT_EQ(DetectCsvDelimiter("t;u\tv"), ';');
  EXPECT_EQ(DetectCsvDelimiter("t\tu"), '\t');
  EXPECT_EQ(DetectCsvDelimiter("time"), ',');
}

TEST(Csv, QuotedFieldsReadBackAsWritten) {
  EXPECT_EQ(CsvField("plain text"), "plain text");
  EXPECT_EQ(CsvField("a,b"), R"("a,b")");
  EXPECT_EQ(CsvField(R"(say "hi")"), R"("say ""hi""")");
  EXPECT_EQ(CsvField("two\nlines\r"), R"("two lines ")");  // one record per line
  for (const std::string text : {"", "x", "a,b", R"(")", R"(",",")", " lead", "trail ", "a;b"}) {
    const std::string record = CsvField(text) + "," + CsvField(text);
    bool closed = false;
    EXPECT_EQ(Split(record, {}, &closed), (Fields{text, text})) << record;
    EXPECT_TRUE(closed);
  }
}

// The lines of the files cleggtune reads back (fronts, plant samples) as
// std::getline returns them: a CRLF file's '\r' is not part of the last
// field, a '\r' elsewhere is data, and an empty last field is a field.
TEST(Csv, SplitCsvLineDropsTheCarriageReturnOfACrlfLine) {
  EXPECT_EQ(SplitCsvLine("a,b,c\r"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvLine("a,\"x\r\"\r"), (std::vector<std::string>{"a", "x\r"}));
  EXPECT_EQ(SplitCsvLine("1,2,"), (std::vector<std::string>{"1", "2", ""}));
  EXPECT_EQ(SplitCsvLine(""), (std::vector<std::string>{""}));
  // A front's quoted text column: its comma and its doubled quote.
  EXPECT_EQ(SplitCsvLine("0.5,\"lambda1=min, k_d=\"\"max\"\"\",3"),
            (std::vector<std::string>{"0.5", "lambda1=min, k_d=\"max\"", "3"}));
  // CsvField's output reads back as the text it quoted.
  const std::string text = "say \"hi\", twice";
  EXPECT_EQ(SplitCsvLine(CsvField(text) + "," + CsvField("plain") + "\r"),
            (std::vector<std::string>{text, "plain"}));
}

}  // namespace
}  // namespace cleggtune
