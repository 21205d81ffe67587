// tune --resume reads evaluations.csv a line at a time with the CSV line cap:
// a hostile file (one endless line, a FIFO) is refused with its line and byte
// offset instead of being read whole; ordinary rows and a torn last line read
// as before.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "test_util/test_dir.h"
#include "tuning/evaluations_csv.h"

namespace cleggtune::tuning::internal {
namespace {
namespace fs = std::filesystem;

const std::string kHeader = "controller,subproblem,status,progress,message,lambda1,IAE\n";

class EvaluationsCsvBounds : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-evalcsv"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& text) {
    const fs::path p = dir_ / "evaluations.csv";
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  std::vector<EvaluationRow> Read(const std::string& path) {
    return ReadEvaluationsCsv(path, {"lambda1"}, {"IAE"}, {});
  }
  fs::path dir_;
};

TEST_F(EvaluationsCsvBounds, RowsReadAndATornLastLineIsNoRecord) {
  const std::string path = Write(kHeader + "SMC,0,ok,1,,10,0.2\nSMC,1,ok,1,,12,0.3\nSMC,2,ok,1,,1");
  const std::vector<EvaluationRow> rows = Read(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].parameters[0], 12.0);
  EXPECT_EQ(rows[1].evaluation.metrics[0], 0.3);
}

TEST_F(EvaluationsCsvBounds, ALineOverTheCapIsRefusedWithItsLineAndByteOffset) {
  const std::string first = "SMC,0,ok,1,,10,0.2\n";
  const std::string path = Write(kHeader + first + "SMC,1,ok,1," + std::string(kMaxCsvLineBytes + 10, 'x') + ",1,1\n");
  try {
    Read(path);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("line 3 (at byte offset " + std::to_string(kHeader.size() + first.size()) + ")"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("longer than 1 MiB"), std::string::npos) << what;
    EXPECT_LT(what.size(), 1000u) << "the message quotes nothing of the line";
  }
}

TEST_F(EvaluationsCsvBounds, ACellOverTheCapIsRefusedWithItsLine) {
  const std::string path = Write(kHeader + "SMC,0,ok,1," + std::string(kMaxCsvCellBytes + 1, 'm') + ",10,0.2\n");
  try {
    Read(path);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2:"), std::string::npos) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 1000u);
  }
}

TEST_F(EvaluationsCsvBounds, AFifoIsRefusedWithoutBlocking) {
  const fs::path fifo = dir_ / "fifo.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  EXPECT_THROW(Read(fifo.string()), ConfigError);
}

}  // namespace
}  // namespace cleggtune::tuning::internal
