// A results directory through the CLI (issue 19): another command's set is
// refused with exit 2 and left as it was, and replaced only with
// --overwrite, which says what it discards; a link or special file planted
// below --out is refused before anything is written, and nothing outside
// the directory ever changes.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/common/output_directory.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;
const std::string kCheckStudy = kSource + "/studies/check_value.yaml";
const std::string kCiStudy = kSource + "/studies/pareto_ci.yaml";

// Every entry below `root`, links not followed, with the contents of files.
std::map<std::string, std::string> Snapshot(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const fs::file_status st = it->symlink_status();
    const std::string name = fs::relative(it->path(), root).generic_string();
    // The runner's stderr, and the lock file, which holds the pid of the
    // last run that took the lock (it is not part of a set).
    if (name == "stderr.txt" || fs::path(name).filename() == cleggtune::kLockFileName) continue;
    if (fs::is_symlink(st)) out[name] = "link " + fs::read_symlink(it->path()).string();
    else if (fs::is_regular_file(st)) out[name] = "file " + ReadText(it->path());
    else out[name] = fs::is_directory(st) ? "dir" : "special";
  }
  return out;
}

class ResultsDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-results");
    out_ = dir_ / "out";
    outside_ = dir_ / "outside";
    fs::create_directories(outside_);
    std::ofstream(outside_ / "errors.svg") << "someone else's figure\n";
    std::ofstream(outside_ / "precious.txt") << "do not touch\n";
    std::ofstream(dir_ / "short.yaml") << "scenario: " << kCheckStudy << "\nsimulation: {duration: 10}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  Output Cli(const std::string& args) { return RunCli(args, dir_); }
  std::string Simulate(const std::string& extra = "") {
    return "simulate '" + (dir_ / "short.yaml").string() + "' --out '" + out_.string() + "'" + extra;
  }
  fs::path dir_, out_, outside_;
};

TEST_F(ResultsDirectory, AnotherCommandsDirectoryIsRefusedUnchangedThenReplacedWithOverwrite) {
  ASSERT_EQ(Cli("tune " + kCiStudy + " --evaluations 10 --no-figure --out '" + out_.string() + "'").code, 0);
  ASSERT_TRUE(fs::exists(out_ / "evaluations.csv"));
  const auto before = Snapshot(dir_);

  // simulate, sensitivity and compare over a tune directory: exit 2, naming
  // the directory, its owner and the way out; nothing changed.
  const std::string sensitivity =
      "sensitivity '" + (dir_ / "short.yaml").string() + "' --controller SMC --no-figure --out '" + out_.string() + "'";
  const std::string compare = "compare '" + out_.string() + "' --no-figure --out '" + out_.string() + "'";
  for (const std::string& command : {Simulate(), sensitivity, compare}) {
    const Output o = Cli(command);
    EXPECT_EQ(o.code, 2) << command << "\n" << o.err;
    EXPECT_CONTAINS(o.err, out_.string());
    EXPECT_CONTAINS(o.err, "`cleggtune tune`");
    EXPECT_CONTAINS(o.err, "evaluations.csv");
    EXPECT_CONTAINS(o.err, "--overwrite");
    EXPECT_EQ(Snapshot(dir_), before) << command;
  }

  // With --overwrite: said on stderr, then the set is simulate's alone.
  const Output o = Cli(Simulate(" --overwrite"));
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "note: --overwrite");
  EXPECT_CONTAINS(o.err, "`cleggtune tune`");
  EXPECT_CONTAINS(o.err, "evaluations.csv");
  EXPECT_TRUE(fs::exists(out_ / "metrics.json"));
  for (const char* gone : {"evaluations.csv", "summary.json", "front_SMC.csv", "study.yaml"})
    EXPECT_FALSE(fs::exists(out_ / gone)) << gone;
  EXPECT_CONTAINS(ReadText(out_ / cleggtune::kManifestFileName), "command: simulate");

  // And the other way round: tune over simulate's set.
  const Output t = Cli("tune " + kCiStudy + " --evaluations 10 --no-figure --out '" + out_.string() + "'");
  EXPECT_EQ(t.code, 2) << t.err;
  EXPECT_CONTAINS(t.err, "`cleggtune simulate`");
  EXPECT_FALSE(fs::exists(out_ / "evaluations.csv")) << "refused before any evaluation";
  // Its own command again needs no flag.
  EXPECT_EQ(Cli(Simulate()).code, 0);
}

TEST_F(ResultsDirectory, EveryResultsWritingCommandHasOverwrite) {
  for (const char* command : {"simulate", "tune", "compare", "sensitivity", "identify", "reproduce", "pick"}) {
    const Output o = Cli(std::string(command) + " --help");
    EXPECT_EQ(o.code, 0) << command;
    EXPECT_CONTAINS(o.out, "--overwrite");
    EXPECT_CONTAINS(o.out, "another command wrote them");
  }
}

TEST_F(ResultsDirectory, APlantedFiguresLinkIsRefusedAndNothingOutsideChanges) {
  ASSERT_EQ(Cli(Simulate()).code, 0);
  fs::create_directory_symlink(outside_, out_ / "figures");
  const auto before = Snapshot(dir_);
  const Output o = Cli(Simulate(" --plot"));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, (out_ / "figures").string());
  EXPECT_CONTAINS(o.err, "symbolic link");
  EXPECT_EQ(Snapshot(dir_), before) << "neither the outside directory nor the set changed";
}

TEST_F(ResultsDirectory, ALinkUnderAResultNameIsRefusedAndNothingOutsideChanges) {
  ASSERT_EQ(Cli(Simulate()).code, 0);
  fs::remove(out_ / "SMC.csv");
  fs::create_symlink(outside_ / "precious.txt", out_ / "SMC.csv");
  const auto before = Snapshot(dir_);
  const Output o = Cli(Simulate());
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, (out_ / "SMC.csv").string());
  EXPECT_CONTAINS(o.err, "symbolic link");
  EXPECT_EQ(Snapshot(dir_), before);
}

TEST_F(ResultsDirectory, APlantedManifestThatIsNotARegularFileIsRefusedBeforeAnythingMoves) {
  const fs::path manifest = out_ / cleggtune::kManifestFileName;
  for (const std::string kind : {"symbolic link", "FIFO", "directory"}) {
    fs::remove_all(out_);
    ASSERT_EQ(Cli(Simulate()).code, 0);
    fs::remove(manifest);
    if (kind == "symbolic link") fs::create_symlink(outside_ / "precious.txt", manifest);
    if (kind == "FIFO") {
      ASSERT_EQ(::mkfifo(manifest.c_str(), 0666), 0);
    }
    if (kind == "directory") fs::create_directories(manifest);
    const auto before = Snapshot(dir_);
    const Output o = Cli(Simulate());
    EXPECT_EQ(o.code, 2) << kind << "\n" << o.err;
    EXPECT_CONTAINS(o.err, manifest.string());
    EXPECT_CONTAINS(o.err, kind);
    EXPECT_EQ(Snapshot(dir_), before) << kind << ": nothing moved";
  }
}

TEST_F(ResultsDirectory, AnEditedManifestNamingPathsOutsideIsIgnored) {
  ASSERT_EQ(Cli(Simulate()).code, 0);
  fs::create_directory_symlink(outside_, out_ / "figures");
  {
    std::ofstream m(out_ / cleggtune::kManifestFileName, std::ios::app);
    m << "file: ../outside/precious.txt\nfile: " << (outside_ / "precious.txt").string()
      << "\nfile: figures/errors.svg\n";
  }
  const auto outside_before = Snapshot(outside_);
  // A run that writes other files: the old ones of the manifest are removed,
  // the lines naming paths outside are not acted on.
  std::ofstream(dir_ / "one.yaml") << "scenario: " << kCheckStudy
                                   << "\nsimulation: {duration: 10}\ncontrollers: [{name: SMC, type: smc, lambda1: "
                                      "10, kD: 1, delta: 0.2}]\n";
  const Output o = Cli("simulate '" + (dir_ / "one.yaml").string() + "' --out '" + out_.string() + "'");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(out_ / "SMC_Clegg.csv")) << "the previous set's own file is removed";
  EXPECT_EQ(Snapshot(outside_), outside_before);
  EXPECT_TRUE(fs::is_symlink(out_ / "figures"));
}

}  // namespace
