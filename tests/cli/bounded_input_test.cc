// Inputs are read as what they are, with bounds: a CSV log line over the
// 1 MiB cap is refused at once (a 1 TiB sparse file is not read to its
// end), messages quote bounded, escaped excerpts, identify and excite names
// are checked like every study's name (no "../../x", no line breaks), a
// field path's index cannot overflow, excite's log is bounded by an
// estimate of its memory, and --out naming a regular file says so. Each
// refusal exits 2, names the file and key, and writes nothing.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {

namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;

std::map<std::string, std::string> Snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().filename() == "stderr.txt") continue;
    files[e.path().string()] =
        e.is_regular_file() ? std::to_string(e.file_size()) + ":" + (e.file_size() < (1 << 20) ? ReadText(e.path()) : "")
                            : "(other)";
  }
  return files;
}

class BoundedInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-bounded-input");
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }
  // The binary run in the test's directory, so that a default output
  // (results/<name>/) that escaped would land beside it, not in the tree.
  Output Run(const std::string& args) {
    return cleggtune::testing_util::RunCommand(
        "cd '" + (dir_ / "work").string() + "' && '" + CLEGGTUNE_CLI + "' " + args, dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name, std::ios::binary) << text; }
  // Exit 2, every part of the message, and nothing changed under the test's directory.
  void ExpectRefused(const std::string& args, const std::vector<std::string>& parts) {
    const auto before = Snapshot(dir_);
    const Output o = Run(args);
    EXPECT_EQ(o.code, 2) << args << ": " << o.err;
    for (const std::string& p : parts) EXPECT_CONTAINS(o.err, p);
    EXPECT_LT(o.err.size(), 1000u) << "a bounded message: " << o.err;
    EXPECT_EQ(Snapshot(dir_), before) << args << ": a refused command changed files";
  }
  fs::path dir_;
};

const char* kIdentify = "name: bounded\nlogs: [log.csv]\nplots: false\n";

TEST_F(BoundedInput, ALogLineOverTheCapIsRefusedWithoutReadingTheRest) {
  // Two good rows, then a line of NUL bytes to the end of a 1 TiB sparse
  // file: reading it whole would take far longer than the test's timeout.
  Write("log.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,0,0,0,0\n");
  const std::uintmax_t start = fs::file_size(dir_ / "log.csv");
  std::error_code ec;
  fs::resize_file(dir_ / "log.csv", std::uintmax_t{1} << 40, ec);
  if (ec) GTEST_SKIP() << "no sparse 1 TiB file here: " << ec.message();
  Write("s.yaml", kIdentify);
  ExpectRefused("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'",
                {Path("log.csv") + ":4: line 4 (at byte offset " + std::to_string(start) +
                     ") is longer than the 1 MiB a record may have",
                 "the rest of the file was not", "'\\x00\\x00"});
  EXPECT_FALSE(fs::exists(dir_ / "res"));
}

TEST_F(BoundedInput, ACellThatIsNotANumberIsQuotedAsABoundedExcerpt) {
  Write("log.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,0,0,\x1b]0;owned\x07" + std::string(5000, 'x') +
                       ",0\n");
  Write("s.yaml", kIdentify);
  ExpectRefused("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'",
                {Path("log.csv") + ":3: logs[0].columns.u: column 'u': '\\x1b]0;owned\\x07xxx", "...' (5010 bytes)"});
}

TEST_F(BoundedInput, IdentifyAndExciteNamesAreCheckedLikeStudyNames) {
  Write("log.csv", "t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.01,0,0,0,0\n");
  Write("s.yaml", "name: ../../x\nlogs: [log.csv]\nplots: false\n");
  ExpectRefused("identify '" + Path("s.yaml") + "'", {Path("s.yaml") + ":1: name: must be a non-empty name without '/'"});
  Write("s.yaml", "name: \"a\\nb: injected\"\nlogs: [log.csv]\nplots: false\n");
  ExpectRefused("identify '" + Path("s.yaml") + "'",
                {Path("s.yaml") + ":1: name: must not contain control characters (found 0x0a)"});
  const std::string excite = ReadText(fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/excite_platform.yaml");
  std::string text = excite;
  text.replace(text.find("name: excite_platform"), 21, "name: ../../x");
  text.replace(text.find("output: ../data/platform.csv\n"), 29, "");
  Write("e.yaml", text);
  ExpectRefused("excite '" + Path("e.yaml") + "'", {Path("e.yaml") + ":5: name: must be a non-empty name without '/'"});
  text = excite;
  text.replace(text.find("name: excite_platform"), 21, "name: \"a\\rb\"");
  Write("e.yaml", text);
  ExpectRefused("excite '" + Path("e.yaml") + "' --out '" + Path("x.csv") + "'",
                {Path("e.yaml") + ":5: name: must not contain control characters (found 0x0d)"});
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(BoundedInput, AFieldIndexBeyondSixtyFourBitsIsAnInputErrorWithTheKey) {
  const std::string bag = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/long_zstd.mcap";
  Write("s.yaml", "name: bag\nlogs:\n  - path: " + bag +
                      "\n    topics: {command: /cmd_vel, odometry: /odom}\n"
                      "    fields: {u: \"twist.twist.linear[99999999999999999999999]\"}\nplots: false\n");
  ExpectRefused("identify '" + Path("s.yaml") + "' --out '" + Path("res") + "'",
                {Path("s.yaml") + ":5: logs[0].fields.u: field path 'twist.twist.linear[99999999999999999999999]': "
                                  "the array index has more than 9 digits"});
}

TEST_F(BoundedInput, ExciteAtItsMaximumIsBoundedByItsMemoryEstimate) {
  // 1e8 samples (the most an excitation may have): about 17 GB, above half
  // of the memory of any machine this suite runs on with less than 34 GB.
  std::string text = ReadText(fs::path(CLEGGTUNE_SOURCE_DIR) / "studies/excite_platform.yaml");
  text.replace(text.find("duration: 60 "), 13, "duration: 2e6");
  text.replace(text.find("output: ../data/platform.csv"), 28, "output: big.csv");
  Write("e.yaml", text);
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0 && static_cast<double>(pages) * static_cast<double>(page) / 2 > 1.6e10)
    GTEST_SKIP() << "this machine could hold the log";
  ExpectRefused("excite '" + Path("e.yaml") + "'",
                {Path("e.yaml") + ": excitation.duration: an excitation log of 100000000 samples needs about",
                 "allowed (half of this machine's memory)"});
  EXPECT_FALSE(fs::exists(dir_ / "big.csv"));
}

TEST_F(BoundedInput, OutNamingARegularFileSaysSo) {
  Write("file", "not a directory\n");
  ExpectRefused("simulate '" + std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/paper.yaml' --out '" + Path("file") + "'",
                {"it exists and is a regular file, not a directory"});
  // A parent that is a regular file is the same mistake (it was exit 1).
  ExpectRefused("simulate '" + std::string(CLEGGTUNE_SOURCE_DIR) + "/studies/paper.yaml' --out '" + Path("file") +
                    "/x/y'",
                {Path("file/x/y") + ": not written: " + Path("file") + " is a regular file, not a directory"});
}

TEST_F(BoundedInput, RobustSamplesDocumentsItsRealBound) {
  const Output keys = Run("keys recipe");
  EXPECT_EQ(keys.code, 0) << keys.err;
  EXPECT_CONTAINS(keys.out, "robust.samples");
  EXPECT_CONTAINS(keys.out, "in [1, 4096]");
}

}  // namespace
