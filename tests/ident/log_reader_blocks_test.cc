// The streaming CSV log reader on files (read in 1 MiB blocks): records
// that straddle a block boundary, quoted cells, and a last line without a
// line break, compared with the same text parsed from memory.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "cleggtune/ident/platform_log.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

class LogFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() /
            ("cleggtune-log-blocks-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv");
  }
  void TearDown() override { fs::remove(path_); }
  void Write(const std::string& text) { std::ofstream(path_, std::ios::binary) << text; }
  fs::path path_;
};

// n rows, every cell quoted, sample k: t = k / 100, u_ref = k, omega_ref =
// -k, u = k + 0.5, omega = 2k. About 50 bytes a row.
std::string QuotedLog(int n) {
  std::string text = "\"t\",\"u_ref\",\"omega_ref\",\"u\",\"omega\"\n";
  char row[128];
  for (int k = 0; k < n; ++k) {
    std::snprintf(row, sizeof row, "\"%d.%02d\",\"%d\",\"%d\",\"%d.5\",\"%d\"\n", k / 100, k % 100, k, -k, k, 2 * k);
    text += row;
  }
  return text;
}

TEST_F(LogFile, QuotedCellsAcrossBlockBoundariesReadAsFromMemory) {
  const int n = 60000;  // ~2.6 MiB: two block boundaries, each inside some record
  const std::string text = QuotedLog(n);
  ASSERT_GT(text.size(), 2u << 20);
  Write(text);
  const PlatformLog log = ReadPlatformLog(path_.string(), LogReadOptions{});
  ASSERT_EQ(log.size(), static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(log.command.u_ref[k], k) << k;
    ASSERT_EQ(log.omega[k], 2.0 * k) << k;
    ASSERT_EQ(log.u[k], k + 0.5) << k;
    ASSERT_EQ(log.line[k], k + 2) << k;  // the header is line 1
  }
  const PlatformLog memory = ParsePlatformLog(text, path_.string(), LogReadOptions{});
  EXPECT_EQ(log.t, memory.t);
  EXPECT_EQ(log.line, memory.line);
}

TEST_F(LogFile, AQuotedLineBreakAtABlockBoundaryStaysInItsRecord) {
  // The header's last name is quoted and holds a line break; padding comment
  // lines put that break right after the first 1 MiB block.
  const std::string header_start = "t,u_ref,omega_ref,u,\"ome";
  const std::size_t block = 1u << 20;
  std::string text;
  while (text.size() + 100 < block - header_start.size()) text += "# " + std::string(96, 'x') + "\n";
  text += "#" + std::string(block - header_start.size() - text.size() - 2, 'y') + "\n";
  ASSERT_EQ(text.size() + header_start.size(), block);
  text += header_start + "\nga\"\n0,0,0,0,0\n0.01,1,1,0.5,2\n";
  Write(text);
  LogReadOptions options;
  options.columns.omega = "ome\nga";
  const PlatformLog log = ReadPlatformLog(path_.string(), options);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log.omega[1], 2.0);
  EXPECT_EQ(log.line[1], static_cast<int>(std::count(text.begin(), text.end(), '\n')));
}

TEST_F(LogFile, ALastLineWithoutALineBreakIsARecord) {
  Write("t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,1,1,0,0\n0.02,1,1,0.1,0.2");
  const PlatformLog log = ReadPlatformLog(path_.string(), LogReadOptions{});
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log.u[2], 0.1);
  EXPECT_EQ(log.omega[2], 0.2);
  EXPECT_EQ(log.line[2], 4);
}

}  // namespace
}  // namespace cleggtune
