// The results-directory transaction (common/output_directory.h): one kind of
// workflow per directory, nothing written or removed through a link below
// it, and a commit that is all or nothing, also when it fails or the process
// is killed between two of its renames. Interruptions are injected through
// the commit's step hook (deterministic: no timing involved).
#include "cleggtune/common/output_directory.h"

// GCC 12 reports a false -Wrestrict inside std::string's assignment here
// (GCC bug 105329); the code is plain std::string use.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::ConfigError;
using cleggtune::OutputDirectory;
using cleggtune::UnsafeOutputError;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Every entry below `root` (links not followed): "f <content>" for a regular
// file, "l <target>" for a link, "d" for a directory, "o" for anything else.
// `visible_only` leaves out our bookkeeping (lock, manifest).
using Listing = std::map<std::string, std::string>;
Listing Snapshot(const fs::path& root, bool visible_only = false) {
  Listing out;
  if (!fs::exists(fs::symlink_status(root))) return out;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = fs::relative(it->path(), root).generic_string();
    if (visible_only && (name == cleggtune::kLockFileName || name == cleggtune::kManifestFileName)) continue;
    const fs::file_status st = it->symlink_status();
    if (fs::is_symlink(st)) out[name] = std::string("l ").append(fs::read_symlink(it->path()).string());
    else if (fs::is_regular_file(st)) out[name] = std::string("f ").append(ReadText(it->path()));
    else if (fs::is_directory(st)) out[name] = "d";
    else out[name] = "o";
  }
  return out;
}

using Files = std::map<std::string, std::string>;

void CommitSet(const fs::path& dir, const std::string& command, const Files& files) {
  OutputDirectory out = OutputDirectory::Open(dir.string(), command);
  OutputDirectory::Transaction t = out.Begin();
  for (const auto& [name, content] : files) t.Write(name, content);
  t.Commit();
}

// The listing a directory holding exactly `files` (plus its bookkeeping) has.
Listing Expected(const Files& files) {
  Listing l;
  for (const auto& [name, content] : files) {
    l[name] = std::string("f ").append(content);
    for (std::string p = fs::path(name).parent_path().generic_string(); !p.empty();
         p = fs::path(p).parent_path().generic_string())
      l[p] = "d";
  }
  return l;
}

class OutputDirectoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-outdir");
    dir_ = root_ / "out";
    outside_ = root_ / "outside";
    WriteText(outside_ / "precious.txt", "do not touch\n");
    WriteText(outside_ / "a.svg", "outside figure\n");
  }
  void TearDown() override {
    cleggtune::internal::SetCommitStepHook(nullptr);
    fs::remove_all(root_);
  }
  fs::path root_, dir_, outside_;
  const Files old_ = {{"a.csv", "old a\n"}, {"b.json", "old b\n"}, {"figures/a.svg", "old fig\n"},
                      {"gone.csv", "old only\n"}};
  const Files new_ = {{"a.csv", "new a\n"}, {"b.json", "new b\n"}, {"figures/a.svg", "new fig\n"},
                      {"figures/new.svg", "new only\n"}};
};

// ---- one kind of workflow per directory ------------------------------------

TEST_F(OutputDirectoryTest, AnotherCommandsSetIsRefusedUntouchedThenReplacedWithOverwrite) {
  CommitSet(dir_, "tune", old_);
  const Listing before = Snapshot(root_);
  try {
    OutputDirectory::Open(dir_.string(), "simulate");
    FAIL() << "a tune directory was accepted by simulate";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), dir_.string());
    EXPECT_CONTAINS(e.what(), "`cleggtune tune`");
    EXPECT_CONTAINS(e.what(), "a.csv");
    EXPECT_CONTAINS(e.what(), "--overwrite");
  }
  EXPECT_EQ(Snapshot(root_), before) << "a refused run changes nothing";
  EXPECT_CONTAINS(OutputDirectory::OverwriteNote(dir_.string(), "simulate"), "`cleggtune tune`");
  EXPECT_EQ(OutputDirectory::OverwriteNote(dir_.string(), "tune"), "") << "its own directory: nothing to say";

  {
    OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate", {.overwrite = true});
    OutputDirectory::Transaction t = out.Begin();
    t.Write("SMC.csv", "sim\n");
    t.Commit();
  }
  EXPECT_EQ(Snapshot(dir_, true), (Listing{{"SMC.csv", "f sim\n"}, {"figures", "d"}}))
      << "every file of the tune set is gone (the emptied figures/ directory stays)";
  EXPECT_CONTAINS(ReadText(dir_ / cleggtune::kManifestFileName), "command: simulate");
  EXPECT_THROW(OutputDirectory::Open(dir_.string(), "tune"), ConfigError) << "now it is simulate's";
}

TEST_F(OutputDirectoryTest, PickSensitivityAndSensitivityWriteOneKindOfSet) {
  CommitSet(dir_, "sensitivity", {{"sensitivity.csv", "1\n"}});
  EXPECT_NO_THROW(CommitSet(dir_, "pick --sensitivity", {{"sensitivity.csv", "2\n"}}));
  EXPECT_NO_THROW(CommitSet(dir_, "sensitivity", {{"sensitivity.csv", "3\n"}}));
  EXPECT_THROW(OutputDirectory::Open(dir_.string(), "compare"), ConfigError);
}

// ---- nothing through a link ------------------------------------------------

TEST_F(OutputDirectoryTest, ALinkedSubdirectoryIsRefusedBeforeAnythingMovesAndNothingOutsideChanges) {
  CommitSet(dir_, "simulate", {{"a.csv", "old a\n"}});
  fs::create_directory_symlink(outside_, dir_ / "figures");
  const Listing before = Snapshot(root_);
  OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate");
  try {
    out.CheckTargets({"a.csv", "figures/a.svg"});
    FAIL() << "a link planted as figures/ was accepted";
  } catch (const UnsafeOutputError& e) {
    EXPECT_CONTAINS(e.what(), (dir_ / "figures").string());
    EXPECT_CONTAINS(e.what(), "symbolic link");
  }
  {
    OutputDirectory::Transaction t = out.Begin();
    t.Write("a.csv", "new a\n");
    t.Write("figures/a.svg", "new fig\n");
    EXPECT_THROW(t.Commit(), UnsafeOutputError);
  }
  EXPECT_EQ(Snapshot(root_), before) << "neither outside nor DIR changed";
}

TEST_F(OutputDirectoryTest, ALinkOrSpecialFileUnderAResultsNameIsRefused) {
  CommitSet(dir_, "simulate", {{"a.csv", "old a\n"}});
  fs::create_symlink(outside_ / "precious.txt", dir_ / "SMC.csv");
  ASSERT_EQ(::mkfifo((dir_ / "fifo.csv").c_str(), 0666), 0);
  fs::create_directories(dir_ / "sub");
  WriteText(dir_ / "sub" / "x", "a file where a directory is expected");
  const Listing before = Snapshot(root_);
  for (const char* name : {"SMC.csv", "fifo.csv", "sub", "sub/x/y"}) {
    OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate");
    EXPECT_THROW(out.CheckTargets({name}), UnsafeOutputError) << name;
    OutputDirectory::Transaction t = out.Begin();
    t.Write("a.csv", "new a\n");
    t.Write(name, "new\n");
    EXPECT_THROW(t.Commit(), UnsafeOutputError) << name;
  }
  EXPECT_EQ(Snapshot(root_), before);
}

TEST_F(OutputDirectoryTest, ManifestLinesNamingPathsOutsideTheDirectoryAreIgnored) {
  CommitSet(dir_, "simulate", {{"a.csv", "old a\n"}});
  fs::create_directory_symlink(outside_, dir_ / "link");
  WriteText(root_ / "victim", "outside\n");
  {
    std::ofstream m(dir_ / cleggtune::kManifestFileName, std::ios::app);
    m << "file: ../victim\nfile: " << (root_ / "victim").string() << "\nfile: link/precious.txt\n"
      << "file: ./a.csv\nfile: " << cleggtune::kLockFileName << "\nfile: .staging.1.0/x\n";
  }
  const Listing outside_before = Snapshot(outside_);
  {
    OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate");
    EXPECT_EQ(out.previous_files(), (std::vector<std::string>{"a.csv", "link/precious.txt"}))
        << "absolute names, '..', '.' and our bookkeeping names are dropped when read";
    OutputDirectory::Transaction t = out.Begin();
    t.Write("b.csv", "new b\n");
    t.Commit();  // removes the previous files it does not write: a.csv only
  }
  EXPECT_EQ(ReadText(root_ / "victim"), "outside\n");
  EXPECT_EQ(Snapshot(outside_), outside_before) << "a manifest line reaching through a link is not acted on";
  EXPECT_TRUE(fs::is_symlink(dir_ / "link"));
  EXPECT_FALSE(fs::exists(dir_ / "a.csv"));
  EXPECT_EQ(ReadText(dir_ / cleggtune::kManifestFileName).find("precious"), std::string::npos)
      << "the new manifest lists only the new set";

  // The same for DiscardPrevious (tune --overwrite).
  {
    std::ofstream m(dir_ / cleggtune::kManifestFileName, std::ios::app);
    m << "file: link/precious.txt\nfile: ../victim\n";
  }
  OutputDirectory::Open(dir_.string(), "simulate").DiscardPrevious();
  EXPECT_EQ(ReadText(root_ / "victim"), "outside\n");
  EXPECT_EQ(Snapshot(outside_), outside_before);
  EXPECT_FALSE(fs::exists(dir_ / "b.csv"));
}

TEST_F(OutputDirectoryTest, ANonRegularManifestOrJournalIsRefusedBeforeAnythingMoves) {
  const fs::path manifest = dir_ / cleggtune::kManifestFileName;
  const fs::path journal = dir_ / cleggtune::kJournalFileName;
  const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> plants = {
      {"symbolic link", [&](const fs::path& p) { fs::create_symlink(outside_ / "precious.txt", p); }},
      {"FIFO", [](const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0666), 0); }},
      {"directory", [](const fs::path& p) { fs::create_directory(p); }},
  };
  for (const fs::path& target : {manifest, journal}) {
    for (const auto& [kind, plant] : plants) {
      fs::remove_all(dir_);
      CommitSet(dir_, "simulate", old_);
      fs::remove(manifest);
      plant(target);
      if (target == journal) WriteText(manifest, "command: simulate\nfile: a.csv\n");
      const Listing before = Snapshot(root_);
      try {
        OutputDirectory::Open(dir_.string(), "simulate");
        ADD_FAILURE() << target << " as a " << kind << " was accepted";
      } catch (const UnsafeOutputError& e) {
        EXPECT_CONTAINS(e.what(), target.string());
        EXPECT_CONTAINS(e.what(), kind);
      }
      EXPECT_EQ(Snapshot(root_), before) << target << " " << kind;
    }
  }
  // Planted after Open, before Commit: refused by the commit's checks, before
  // anything moves.
  fs::remove_all(dir_);
  CommitSet(dir_, "simulate", old_);
  {
    OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate");
    OutputDirectory::Transaction t = out.Begin();
    for (const auto& [name, content] : new_) t.Write(name, content);
    fs::remove(manifest);
    ASSERT_EQ(::mkfifo(manifest.c_str(), 0666), 0);
    EXPECT_THROW(t.Commit(), UnsafeOutputError);
  }
  EXPECT_EQ(Snapshot(dir_, true), Expected(old_)) << "the old set, and the staging directory gone";
}

// ---- all or nothing ----------------------------------------------------------

// The number of renames a commit of new_ over old_ makes (counted by the hook).
int CountSteps(const fs::path& dir, const Files& old_set, const Files& new_set) {
  CommitSet(dir, "simulate", old_set);
  int steps = 0;
  cleggtune::internal::SetCommitStepHook([&](int) { ++steps; });
  CommitSet(dir, "simulate", new_set);
  cleggtune::internal::SetCommitStepHook(nullptr);
  fs::remove_all(dir);
  return steps;
}

TEST_F(OutputDirectoryTest, ACommitKilledBetweenAnyTwoRenamesIsRolledForwardByTheNextOpen) {
  const int steps = CountSteps(dir_, old_, new_);
  // a.csv, b.json, figures/a.svg: backup + move in; figures/new.svg: move in;
  // gone.csv: backup; the manifest: backup + move in.
  ASSERT_EQ(steps, 2 * 3 + 1 + 1 + 2);
  for (int kill_at = 0; kill_at < steps; ++kill_at) {
    SCOPED_TRACE("killed before step " + std::to_string(kill_at));
    fs::remove_all(dir_);
    CommitSet(dir_, "simulate", old_);
    const Listing outside_before = Snapshot(outside_);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      cleggtune::internal::SetCommitStepHook([kill_at](int step) {
        if (step == kill_at) ::raise(SIGKILL);
      });
      try {
        CommitSet(dir_, "simulate", new_);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
    ASSERT_TRUE(fs::exists(dir_ / cleggtune::kJournalFileName)) << "killed inside the commit";
    {
      OutputDirectory recovered = OutputDirectory::Open(dir_.string(), "simulate");
      std::vector<std::string> expected_files;
      for (const auto& [name, content] : new_) expected_files.push_back(name);
      EXPECT_EQ(recovered.previous_files(), expected_files);
    }
    Listing expected = Expected(new_);
    EXPECT_EQ(Snapshot(dir_, true), expected) << "the new set, whole; no journal, staging or backup left";
    EXPECT_EQ(Snapshot(outside_), outside_before);
  }
}

TEST_F(OutputDirectoryTest, AKillBeforeTheJournalOrAJournalWithoutItsEndLeavesTheOldSetWhole) {
  CommitSet(dir_, "simulate", old_);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    OutputDirectory out = OutputDirectory::Open(dir_.string(), "simulate");
    OutputDirectory::Transaction t = out.Begin();
    for (const auto& [name, content] : new_) t.Write(name, content);
    ::raise(SIGKILL);  // staged, never committed
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  OutputDirectory::Open(dir_.string(), "simulate");
  EXPECT_EQ(Snapshot(dir_, true), Expected(old_));

  // A journal cut before its end line was never acted on: removed, and the
  // staging it names with it.
  WriteText(dir_ / ".staging.999999999.0" / "a.csv", "staged\n");
  WriteText(dir_ / cleggtune::kJournalFileName,
            "# cleggtune journal 1: torn\nstaging: .staging.999999999.0\nreplace: a.csv\n");
  OutputDirectory::Open(dir_.string(), "simulate");
  EXPECT_EQ(Snapshot(dir_, true), Expected(old_));
}

TEST_F(OutputDirectoryTest, AStepThatFailsMidwayUndoesTheCommitAndTheOldSetStaysWhole) {
  const int steps = CountSteps(dir_, old_, new_);
  for (int fail_at = 0; fail_at < steps; ++fail_at) {
    SCOPED_TRACE("failing step " + std::to_string(fail_at));
    fs::remove_all(dir_);
    CommitSet(dir_, "simulate", old_);
    const Listing before = Snapshot(root_);
    cleggtune::internal::SetCommitStepHook([fail_at](int step) {
      if (step == fail_at) throw std::runtime_error("injected: No space left on device");
    });
    try {
      CommitSet(dir_, "simulate", new_);
      ADD_FAILURE() << "the commit succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_CONTAINS(e.what(), "injected");
    }
    cleggtune::internal::SetCommitStepHook(nullptr);
    EXPECT_EQ(Snapshot(root_), before) << "exactly as before: old files, manifest, no journal or staging";
  }
  // A real failure: a directory planted under a new name while the commit
  // runs (after its checks) makes that rename fail; the steps done are undone.
  fs::remove_all(dir_);
  CommitSet(dir_, "simulate", old_);
  const Listing before = Snapshot(root_);
  cleggtune::internal::SetCommitStepHook([&](int step) {
    if (step == 0) fs::create_directories(dir_ / "figures" / "new.svg" / "inside");
  });
  EXPECT_THROW(CommitSet(dir_, "simulate", new_), UnsafeOutputError);
  cleggtune::internal::SetCommitStepHook(nullptr);
  fs::remove_all(dir_ / "figures" / "new.svg");
  EXPECT_EQ(Snapshot(root_), before);
  // And the directory works on: the next commit goes through.
  CommitSet(dir_, "simulate", new_);
  EXPECT_EQ(Snapshot(dir_, true), Expected(new_));
}

TEST_F(OutputDirectoryTest, ADirectoryLinkedAsAWholeIsAccepted) {
  // DIR itself may be a link (results on a bigger disk): only what is below
  // it is checked.
  fs::create_directories(root_ / "disk");
  fs::create_directory_symlink(root_ / "disk", dir_);
  CommitSet(dir_, "simulate", new_);
  EXPECT_EQ(Snapshot(root_ / "disk", true), Expected(new_));
}

}  // namespace
