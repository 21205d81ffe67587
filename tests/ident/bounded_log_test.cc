// The CSV log reader's bounds (docs/failure.md): a record longer than the
// line cap is refused as soon as that many bytes are buffered, with its
// line and byte offset, a cell longer than the cell cap is refused with its
// column, and messages quote bounded excerpts. Small caps through
// LogReadOptions keep these cheap; the CLI test of a 1 TiB sparse log is in
// tests/cli/bounded_input_test.cc. Also: the excite memory bound.
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/ident/platform_log.h"
#include "test_util/expect_contains.h"

namespace cleggtune {
namespace {

std::string ErrorOf(const std::string& text, std::size_t max_line, std::size_t max_cell = kMaxCsvCellBytes) {
  LogReadOptions options;
  options.max_line_bytes = max_line;
  options.max_cell_bytes = max_cell;
  try {
    ParsePlatformLog(text, "log.csv", options, "logs[0]");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kHeader = "t,u_ref,omega_ref,u,omega\n";  // 26 bytes

TEST(BoundedLog, ALineOverTheCapIsRefusedWithItsLineAndByteOffset) {
  const std::string text = kHeader + "0,0,0,0,0\n" + std::string(100, '1') + "\n0.02,0,0,0,0\n";
  const std::string e = ErrorOf(text, 64);
  EXPECT_CONTAINS(e, "log.csv:3: line 3 (at byte offset 36) is longer than the 64 bytes a record may have");
  EXPECT_CONTAINS(e, std::string(1, '\'') + std::string(60, '1') + "...' (100 bytes)");
  // At the cap exactly it is read (and then fails as a row, not as a line).
  EXPECT_CONTAINS(ErrorOf(kHeader + "0,0,0,0,0\n" + std::string(64, '1') + "\n", 64), "has 1 cells");
}

TEST(BoundedLog, AQuotedCellSpanningLinesCountsAsOneRecord) {
  // An unclosed quote joins lines into one record: its length is bounded too.
  std::string text = kHeader + "0,0,0,0,\"";
  for (int i = 0; i < 20; ++i) text += "0123456789\n";
  const std::string e = ErrorOf(text, 128);
  EXPECT_CONTAINS(e, "log.csv:2: line 2 (at byte offset 26) is longer than the 128 bytes a record may have");
}

TEST(BoundedLog, ACellOverTheCapIsRefusedWithItsColumn) {
  const std::string e = ErrorOf(kHeader + "0,0,0,0,0\n0.01,0,0,0," + std::string(40, '5') + "\n", 1024, 16);
  EXPECT_CONTAINS(e, "log.csv:3: omega: cell 5 ('omega') is 40 bytes, longer than the 16 bytes a cell may have");
  // The header's cells too.
  EXPECT_CONTAINS(ErrorOf("t,u_ref,omega_ref,u," + std::string(40, 'w') + "\n", 1024, 16),
                  "log.csv:1: cell 5 is 40 bytes, longer than the 16 bytes a cell may have");
}

TEST(BoundedLog, MessagesListABoundedNumberOfColumns) {
  std::string header = "t";
  for (int i = 0; i < 1000; ++i) header += ",c" + std::to_string(i);
  const std::string e = ErrorOf(header + "\n0" + std::string(1000, ',') + "\n", kMaxCsvLineBytes);
  EXPECT_CONTAINS(e, "the file has columns: t, c0, c1,");
  EXPECT_CONTAINS(e, ", ... (1001 columns)");
  EXPECT_LT(e.size(), 1200u) << e;
}

TEST(BoundedLog, DefaultsAreTheDocumentedCaps) {
  const LogReadOptions options;
  EXPECT_EQ(options.max_line_bytes, std::size_t{1} << 20);
  EXPECT_EQ(options.max_cell_bytes, std::size_t{64} << 10);
}

TEST(ExciteMemory, TheEstimateBoundsTheLogBeforeAnythingIsAllocated) {
  ExciteStudy study;
  study.path = "e.yaml";
  study.excitation.sample_time = 0.01;
  study.excitation.duration = 1e6;  // 1e8 samples
  const std::uint64_t need = EstimateExciteBytes(study);
  EXPECT_GT(need, std::uint64_t{10} << 30) << "about 170 bytes a sample at precision 10";
  EXPECT_LT(need, std::uint64_t{20} << 30);
  EXPECT_NO_THROW(CheckExciteMemory(study, need));
  try {
    CheckExciteMemory(study, need - 1);
    FAIL() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "excitation.duration");
    EXPECT_CONTAINS(e.what(), "e.yaml: excitation.duration: an excitation log of 100000000 samples needs about");
  }
  // Half the samples, about half the memory.
  study.excitation.duration = 5e5;
  EXPECT_NEAR(static_cast<double>(EstimateExciteBytes(study)), 0.5 * static_cast<double>(need), 1e-6 * need);
}

}  // namespace
}  // namespace cleggtune
