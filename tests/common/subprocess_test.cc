// RunChild and FindExecutable (common/subprocess.h): children run without a
// shell, in our process group with the stop signals at their defaults, are
// always reaped, and a Ctrl-C (the child dying of SIGINT, or the flag set
// while it runs) ends in Cancelled. Every wait is on observable progress (a
// pipe the child writes its pid to), bounded only as a hang guard.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/subprocess.h"
#include "test_util/cli_runner.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {
namespace fs = std::filesystem;
using testing_util::ReadText;

constexpr int kHangGuardMs = 120000;

class Subprocess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_util::FreshTestDirectory("cleggtune-subprocess");
    const char* path = std::getenv("PATH");
    path_ = path ? path : "";
    ResetCancellation();
  }
  void TearDown() override {
    ::setenv("PATH", path_.c_str(), 1);
    ResetCancellation();
    fs::remove_all(dir_);
  }
  fs::path Script(const std::string& relative, const std::string& body, fs::perms perms = fs::perms::owner_all) {
    const fs::path p = dir_ / relative;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << "#!/bin/sh\n" << body;
    fs::permissions(p, perms);
    return p;
  }
  // PATH = DIR (then the usual one, for sh and sleep).
  void PrependPath(const fs::path& dir) { ::setenv("PATH", (dir.string() + ":" + path_).c_str(), 1); }
  fs::path dir_;
  std::string path_;
};

// The first line written to `fd`, or "" at its end or after the hang guard.
std::string ReadLine(int fd) {
  std::string line;
  for (;;) {
    pollfd p = {fd, POLLIN, 0};
    if (::poll(&p, 1, kHangGuardMs) <= 0) return line;
    char c;
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || c == '\n') return line;
    line += c;
  }
}

bool Alive(pid_t pid) { return ::kill(pid, 0) == 0; }

TEST_F(Subprocess, FindExecutableSearchesPathInOrderAndSkipsFilesThatCannotRun) {
  Script("a/tool", "exit 0\n", fs::perms::owner_read | fs::perms::owner_write);  // not executable
  fs::create_directories(dir_ / "b/tool");                                       // a directory
  const fs::path runnable = Script("c/tool", "exit 0\n");
  Script("d/tool", "exit 0\n");
  ::setenv("PATH", ((dir_ / "a").string() + ":" + (dir_ / "b").string() + ":" + (dir_ / "c").string() + ":" +
                    (dir_ / "d").string()).c_str(), 1);
  EXPECT_EQ(FindExecutable("tool"), runnable.string());
  EXPECT_EQ(FindExecutable("no-such-tool-cleggtune"), "");
  EXPECT_EQ(FindExecutable(runnable.string()), runnable.string());  // a path is checked as given
  EXPECT_EQ(FindExecutable((dir_ / "a/tool").string()), "");
  ::setenv("PATH", (dir_ / "a").string().c_str(), 1);
  EXPECT_EQ(FindExecutable("tool"), "");
  EXPECT_FALSE(GnuplotAvailable());
}

TEST_F(Subprocess, ReportsTheExitCodeAndWritesOrCapturesTheOutput) {
  ChildResult r = RunChild({"sh", "-c", "exit 3"});
  EXPECT_TRUE(r.exited);
  EXPECT_EQ(r.exit_code, 3);

  std::string out;
  ChildOptions capture;
  capture.captured = &out;
  r = RunChild({"sh", "-c", "echo to-stdout; echo to-stderr >&2"}, capture);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(out, "to-stdout\n");

  ChildOptions file;
  file.output_path = (dir_ / "log.txt").string();
  r = RunChild({"sh", "-c", "echo one; echo two >&2; read x || echo stdin-is-empty"}, file);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(ReadText(dir_ / "log.txt"), "one\ntwo\nstdin-is-empty\n");
}

TEST_F(Subprocess, RunsNoShellSoThatArgumentsReachTheProgramAsGiven) {
  std::string out;
  ChildOptions capture;
  capture.captured = &out;
  const std::string substitution = "$(touch " + (dir_ / "x").string() + ")";
  RunChild({"printf", "%s|", "a b", "'q'", substitution, ";"}, capture);
  EXPECT_EQ(out, "a b|'q'|" + substitution + "|;|");
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(Subprocess, AProgramThatIsNotThereIsAnErrorNamingIt) {
  try {
    RunChild({"no-such-program-cleggtune"});
    FAIL() << "no exception";
  } catch (const Cancelled&) {
    FAIL() << "not a cancellation";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-program-cleggtune"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(CancellationRequested());
}

TEST_F(Subprocess, AChildThatDiesOfSigintCancelsTheWorkflow) {
  EXPECT_THROW(RunChild({"sh", "-c", "kill -INT $$; exit 0"}), Cancelled);
  EXPECT_TRUE(CancellationRequested()) << "the rest of the workflow stops too";
}

TEST_F(Subprocess, TheChildGetsDefaultStopSignalsEvenWhenWeIgnoreThem) {
  // A shell cannot undo a SIGINT ignored at its start (std::system's child
  // and a background job's): RunChild resets it, so Ctrl-C ends the child.
  struct sigaction ignore = {}, old = {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGINT, &ignore, &old);
  bool cancelled = false;
  try {
    RunChild({"sh", "-c", "kill -INT $$; exit 0"});
  } catch (const Cancelled&) {
    cancelled = true;
  }
  ::sigaction(SIGINT, &old, nullptr);
  EXPECT_TRUE(cancelled) << "the child ran with SIGINT ignored";
}

TEST_F(Subprocess, TheFlagSetWhileTheChildRunsStopsAndReapsIt) {
  // The child writes its pid to a pipe and blocks; the flag is set once the
  // pid has arrived (a signal to us alone, e.g. SIGTERM from a supervisor).
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  pid_t child = -1;
  std::thread canceller([&] {
    const std::string line = ReadLine(fds[0]);
    if (!line.empty()) child = static_cast<pid_t>(std::stol(line));
    RequestCancellation();
  });
  const std::string script = "echo $$ >&" + std::to_string(fds[1]) + "; exec sleep 1000";
  bool cancelled = false;
  try {
    RunChild({"sh", "-c", script});
  } catch (const Cancelled&) {
    cancelled = true;
  }
  canceller.join();
  ::close(fds[0]);
  ::close(fds[1]);
  EXPECT_TRUE(cancelled);
  ASSERT_GT(child, 0) << "the child did not start";
  EXPECT_FALSE(Alive(child)) << "the child was left running";
  if (Alive(child)) ::kill(child, SIGKILL);
}

TEST_F(Subprocess, NothingStartsOnceTheFlagIsSet) {
  RequestCancellation();
  EXPECT_THROW(RunChild({"touch", (dir_ / "ran").string()}), Cancelled);
  EXPECT_FALSE(fs::exists(dir_ / "ran"));
}

TEST_F(Subprocess, DrawFigureLeavesItsTargetsAloneOnFailureAndOnCtrlC) {
  const fs::path stem = dir_ / "out" / "fig";
  fs::create_directories(stem.parent_path());
  std::ofstream(stem.string() + ".svg") << "old svg";
  Figure figure;
  figure.stem = stem.string();
  figure.body = "plot x";

  Script("failing/gnuplot", "echo 'line 1: oops' >&2; exit 1\n");
  PrependPath(dir_ / "failing");
  try {
    DrawFigure(figure);
    FAIL() << "no exception";
  } catch (const Cancelled&) {
    FAIL() << "not a cancellation";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 1: oops"), std::string::npos) << e.what();
  }

  Script("interrupted/gnuplot", "kill -INT $$\n");
  PrependPath(dir_ / "interrupted");
  EXPECT_TRUE(GnuplotAvailable());
  EXPECT_THROW(DrawFigure(figure), Cancelled);
  EXPECT_EQ(ReadText(stem.string() + ".svg"), "old svg");
  EXPECT_FALSE(fs::exists(stem.string() + ".png"));
}

TEST_F(Subprocess, GnuplotVersionIsTheFirstLineOfItsOutputOrEmpty) {
  Script("fake/gnuplot", "echo 'gnuplot 9.9 patchlevel 1'\n");
  PrependPath(dir_ / "fake");
  EXPECT_EQ(GnuplotVersion(), "gnuplot 9.9 patchlevel 1");
  Script("broken/gnuplot", "exit 2\n");
  PrependPath(dir_ / "broken");
  EXPECT_EQ(GnuplotVersion(), "");
  ::setenv("PATH", (dir_ / "nothing").string().c_str(), 1);
  EXPECT_EQ(GnuplotVersion(), "");
}

}  // namespace
}  // namespace cleggtune
