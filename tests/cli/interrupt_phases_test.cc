// Ctrl-C is never lost (issue 19): in every phase of every workflow it ends
// the command with exit code 130, the previous results set whole (nothing
// new committed), and no child process left behind; a tune study stopped in
// its searches (the robust study's nominal comparison too) is committed as
// an "interrupted" set that --resume completes.
//
// Each command runs in its own process group, as a shell runs a job, and
// gets SIGINT as a terminal's Ctrl-C sends it: to the whole group. The
// signal is sent on observable progress only (a fake gnuplot writing its pid
// to a pipe, a progress line read from the command's stderr); the waits are
// bounded only as a hang guard.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "report/report_test_util.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace {
namespace fs = std::filesystem;
using cleggtune::testing_util::Output;
using cleggtune::testing_util::ReadText;
using cleggtune::testing_util::RunCli;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;
constexpr int kHangGuardMs = 300000;
constexpr int kGnuplotFd = 9;  // the fake gnuplot writes its pid here

// A running `cleggtune` in its own process group.
struct Job {
  pid_t pid = -1;    // = its process group
  int err = -1;      // its stderr
  int gnuplot = -1;  // what the fake gnuplot writes to fd 9
  std::string err_text, gnuplot_text;
};

Job Start(const std::vector<std::string>& args, const fs::path& bin_dir, const fs::path& stdout_path,
          const std::string& stop_on_progress = "") {
  int err[2], gp[2];
  if (::pipe2(err, O_CLOEXEC) != 0 || ::pipe2(gp, O_CLOEXEC) != 0) return {};
  const std::string path = bin_dir.string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "/bin:/usr/bin");
  std::string cli = CLEGGTUNE_CLI;
  std::vector<std::string> copy = args;
  std::vector<char*> argv = {cli.data()};
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int out = ::open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err[1], 2);
    ::dup2(gp[1], kGnuplotFd);  // dup2 clears O_CLOEXEC: cleggtune and its children inherit it
    ::setenv("PATH", path.c_str(), 1);
    if (!stop_on_progress.empty()) ::setenv("CLEGGTUNE_STOP_ON_PROGRESS", stop_on_progress.c_str(), 1);
    ::execv(cli.c_str(), argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: the group exists before we signal it
  ::close(err[1]);
  ::close(gp[1]);
  Job job;
  job.pid = pid;
  job.err = err[0];
  job.gnuplot = gp[0];
  return job;
}

// Reads both pipes until `done` holds or both have ended (the command has
// exited); false then. The poll timeout is a hang guard, not a clock.
bool WaitFor(Job& job, const std::function<bool(const Job&)>& done) {
  while (!done(job)) {
    pollfd fds[2] = {{job.err, POLLIN, 0}, {job.gnuplot, POLLIN, 0}};
    if (job.err < 0 && job.gnuplot < 0) return false;
    const int n = ::poll(fds, 2, kHangGuardMs);  // a negative fd is skipped
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[4096];
      const ssize_t got = ::read(fds[i].fd, buffer, sizeof buffer);
      if (got < 0 && errno == EINTR) continue;
      int& fd = i == 0 ? job.err : job.gnuplot;
      if (got <= 0) {
        ::close(fd);
        fd = -1;
      } else {
        (i == 0 ? job.err_text : job.gnuplot_text).append(buffer, static_cast<std::size_t>(got));
      }
    }
  }
  return true;
}

// Reads to the end and reaps: the exit code, or 1000 + the signal.
int Finish(Job& job) {
  WaitFor(job, [](const Job&) { return false; });
  int status = 0;
  while (::waitpid(job.pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

void CtrlC(const Job& job) { ::kill(-job.pid, SIGINT); }

// For a job started with `stop_on_progress`: waits until it has stopped
// itself at that progress line (false: it ended instead), then sends Ctrl-C
// and lets it go on. The signal is handled before any more of its work.
bool CtrlCWhereItStopped(const Job& job) {
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(job.pid, &status, WUNTRACED)) < 0 && errno == EINTR) {
  }
  if (r != job.pid || !WIFSTOPPED(status)) return false;
  CtrlC(job);
  ::kill(-job.pid, SIGCONT);
  return true;
}

bool Alive(pid_t pid) { return pid > 0 && ::kill(pid, 0) == 0; }

// Every entry under `dir` (but the locks, which hold the pid of their holder):
// files with their bytes, links with their targets, directories.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = fs::relative(it->path(), dir).string();
    if (it->path().filename() == ".cleggtune.lock") continue;
    if (it->is_symlink()) out[name] = "link to " + fs::read_symlink(it->path()).string();
    else if (it->is_directory()) out[name] = "directory";
    else out[name] = ReadText(it->path());
  }
  return out;
}

// A results file with its directory's path (knee.yaml names itself) as DIR.
std::string InDir(const fs::path& file) {
  std::string text = ReadText(file);
  const std::string dir = file.parent_path().string();
  for (std::size_t p = text.find(dir); p != std::string::npos; p = text.find(dir, p)) text.replace(p, dir.size(), "DIR");
  return text;
}

class InterruptPhases : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-interrupt");
    // A gnuplot that says it runs (its pid on fd 9) and then blocks until
    // a signal ends it.
    const fs::path gnuplot = dir_ / "bin" / "gnuplot";
    fs::create_directories(gnuplot.parent_path());
    std::ofstream(gnuplot) << "#!/bin/sh\necho $$ >&" << kGnuplotFd << "\nexec sleep 1000\n";
    fs::permissions(gnuplot, fs::perms::owner_all);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  Output Cli(const std::string& args) { return RunCli(args, dir_); }
  // A short reproduction (tests/report's short study): seconds of work.
  fs::path ShortReproduceStudy() { return Write("short.yaml", cleggtune::testing_util::kShortReproduceStudy); }

  // Runs ARGS with the fake gnuplot first on PATH, sends Ctrl-C once it
  // runs, and checks: exit code 130, `out` exactly as before, no gnuplot left.
  void ExpectCtrlCDuringGnuplotKeepsThePreviousSet(const std::vector<std::string>& args, const fs::path& out,
                                                   const std::string& also_on_stderr = "") {
    const std::map<std::string, std::string> before = Snapshot(out);
    ASSERT_FALSE(before.empty());
    Job job = Start(args, dir_ / "bin", dir_ / "stdout.txt");
    ASSERT_GT(job.pid, 0);
    const bool ran = WaitFor(job, [](const Job& j) { return j.gnuplot_text.find('\n') != std::string::npos; });
    if (ran) CtrlC(job);
    const int code = Finish(job);
    ASSERT_TRUE(ran) << "gnuplot never ran; exit " << code << ": " << job.err_text;
    const pid_t gnuplot = static_cast<pid_t>(std::stol(job.gnuplot_text));
    EXPECT_EQ(code, 130) << job.err_text;
    EXPECT_CONTAINS(job.err_text, "interrupted");
    if (!also_on_stderr.empty()) {
      EXPECT_CONTAINS(job.err_text, also_on_stderr);
    }
    const std::map<std::string, std::string> after = Snapshot(out);
    for (const auto& [name, text] : before) {
      const auto it = after.find(name);
      if (it == after.end()) ADD_FAILURE() << name << " was removed";
      else EXPECT_TRUE(it->second == text) << name << " changed";
    }
    for (const auto& [name, text] : after) EXPECT_TRUE(before.count(name)) << name << " is new";
    EXPECT_FALSE(Alive(gnuplot)) << "gnuplot (pid " << gnuplot << ") was left running";
    if (Alive(gnuplot)) ::kill(gnuplot, SIGKILL);
  }
  // Runs ARGS and sends Ctrl-C when `line` appears on its stderr, with the
  // fake gnuplot first on PATH as a barrier: whichever later phase the
  // signal reaches (the rest of the computation, the figures), it is one
  // before the commit. Checks exit 130 and `out` exactly as before.
  void ExpectCtrlCOnProgressKeepsThePreviousSet(const std::vector<std::string>& args, const fs::path& out,
                                                const std::string& line) {
    const std::map<std::string, std::string> before = Snapshot(out);
    ASSERT_FALSE(before.empty());
    Job job = Start(args, dir_ / "bin", dir_ / "stdout.txt");
    ASSERT_GT(job.pid, 0);
    const bool seen = WaitFor(job, [&](const Job& j) { return j.err_text.find(line) != std::string::npos; });
    if (seen) CtrlC(job);
    const int code = Finish(job);
    ASSERT_TRUE(seen) << "no '" << line << "'; exit " << code << ": " << job.err_text;
    EXPECT_EQ(code, 130) << job.err_text;
    EXPECT_CONTAINS(job.err_text, "interrupted");
    EXPECT_TRUE(Snapshot(out) == before) << "the previous set changed";
    if (!job.gnuplot_text.empty()) {
      EXPECT_FALSE(Alive(static_cast<pid_t>(std::stol(job.gnuplot_text)))) << "gnuplot was left running";
    }
  }
  fs::path dir_;
};

// ---- Ctrl-C while gnuplot draws ---------------------------------------------

TEST_F(InterruptPhases, SimulatePlotDuringGnuplotExits130AndKeepsThePreviousSet) {
  const fs::path study = Write("short.yaml", "scenario: " + kSource + "/studies/check_value.yaml\n"
                                             "simulation: {duration: 10}\n");
  const fs::path out = dir_ / "out";
  ASSERT_EQ(Cli("simulate '" + study.string() + "' --out '" + out.string() + "'").code, 0);
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet({"simulate", study.string(), "--out", out.string(), "--plot"}, out);
}

TEST_F(InterruptPhases, IdentifyDuringGnuplotExits130AndKeepsThePreviousSet) {
  const std::string study = kSource + "/studies/identify_platform.yaml";
  const fs::path out = dir_ / "out";
  const Output first = Cli("identify " + study + " --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet({"identify", study, "--out", out.string()}, out);
}

TEST_F(InterruptPhases, TuneDuringGnuplotExits130KeepsThePreviousSetAndSaysHowToResume) {
  const std::string study = kSource + "/studies/pareto_ci.yaml";
  const fs::path out = dir_ / "out";
  const Output first = Cli("tune " + study + " --evaluations 20 --no-figure --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  // A resumed finished study evaluates nothing new: only its figures run.
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet(
      {"tune", study, "--evaluations", "20", "--resume", "--out", out.string()}, out,
      "--resume --out " + out.string());
}

TEST_F(InterruptPhases, SensitivityDuringGnuplotExits130AndKeepsThePreviousSet) {
  const fs::path study = Write("short.yaml", "scenario: " + kSource + "/studies/check_value.yaml\n"
                                             "simulation: {duration: 5}\n");
  const fs::path out = dir_ / "out";
  const Output first =
      Cli("sensitivity '" + study.string() + "' --controller SMC --no-figure --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet(
      {"sensitivity", study.string(), "--controller", "SMC", "--out", out.string()}, out);
}

TEST_F(InterruptPhases, CompareDuringGnuplotExits130AndKeepsThePreviousSet) {
  const std::string study = kSource + "/studies/pareto_ci.yaml";
  const fs::path tuned = dir_ / "tuned", out = dir_ / "out";
  ASSERT_EQ(Cli("tune " + study + " --evaluations 20 --no-figure --out '" + tuned.string() + "'").code, 0);
  const Output first = Cli("compare '" + tuned.string() + "' --no-figure --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet({"compare", tuned.string(), "--out", out.string()}, out);
}

TEST_F(InterruptPhases, PickSensitivityDuringGnuplotExits130AndWritesNeitherThePickNorItsStudy) {
  const std::string study = kSource + "/studies/pareto_ci.yaml";
  const fs::path tuned = dir_ / "tuned", picks = dir_ / "picks";
  ASSERT_EQ(Cli("tune " + study + " --evaluations 20 --no-figure --out '" + tuned.string() + "'").code, 0);
  fs::create_directories(picks);  // pick writes into an existing directory (a missing one is exit 2)
  const std::string pick = "pick '" + tuned.string() + "' --controller SMC --out '" + (picks / "smc.yaml").string() +
                           "' --ros2-params smc_node --sensitivity";
  const Output first = Cli(pick + " --rank 1");
  ASSERT_EQ(first.code, 0) << first.err;
  // Another row: a pick that finished would change both files.
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet({"pick", tuned.string(), "--controller", "SMC", "--out",
                                               (picks / "smc.yaml").string(), "--ros2-params", "smc_node",
                                               "--sensitivity", "--rank", "2"},
                                              picks);
}

TEST_F(InterruptPhases, ReproduceDuringGnuplotExits130AndKeepsThePreviousSet) {
  const fs::path study = ShortReproduceStudy();
  const fs::path out = dir_ / "out";
  const Output first = Cli("reproduce '" + study.string() + "' --no-figures --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCDuringGnuplotKeepsThePreviousSet({"reproduce", study.string(), "--out", out.string()}, out);
}

// ---- Ctrl-C in the computation, on a progress line -------------------------

TEST_F(InterruptPhases, IdentifyDuringItsFitExits130AndKeepsThePreviousSet) {
  const std::string study = kSource + "/studies/identify_platform.yaml";
  const fs::path out = dir_ / "out";
  const Output first = Cli("identify " + study + " --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCOnProgressKeepsThePreviousSet({"identify", study, "--out", out.string()}, out, "output error (pass 1)");
}

TEST_F(InterruptPhases, ReproduceDuringItsRunsExits130AndKeepsThePreviousSet) {
  const fs::path study = ShortReproduceStudy();
  const fs::path out = dir_ / "out";
  const Output first = Cli("reproduce '" + study.string() + "' --no-figures --out '" + out.string() + "'");
  ASSERT_EQ(first.code, 0) << first.err;
  ExpectCtrlCOnProgressKeepsThePreviousSet({"reproduce", study.string(), "--out", out.string()}, out,
                                           "reproduce short_repro (");
}

// ---- a robust study interrupted in its nominal comparison -------------------

TEST_F(InterruptPhases, TuneStoppedInItsSearchCommitsAnInterruptedSetWithTheResumeHint) {
  const std::string study = kSource + "/studies/pareto_ci.yaml";
  const fs::path out = dir_ / "out";
  // Figures on, the fake gnuplot on PATH: the interrupted set is committed
  // without running it.
  // The first round's line: the search (1000 evaluations) has just begun;
  // the command stops itself there until the test has sent Ctrl-C.
  Job job = Start({"tune", study, "--out", out.string()}, dir_ / "bin", dir_ / "stdout.txt", "SMC (1/2): design");
  ASSERT_GT(job.pid, 0);
  const bool started = CtrlCWhereItStopped(job);
  const int code = Finish(job);
  ASSERT_TRUE(started) << "exit " << code << ": " << job.err_text;
  EXPECT_EQ(code, 130) << job.err_text;
  EXPECT_CONTAINS(job.err_text, "interrupted: continue with `cleggtune tune " + study + " --resume --out " +
                                    out.string() + "`");
  EXPECT_EQ(nlohmann::json::parse(ReadText(out / "summary.json"))["status"], "interrupted");
  EXPECT_CONTAINS(ReadText(out / "summary.json"), "not drawn (interrupted");
  EXPECT_EQ(job.gnuplot_text, "") << "gnuplot ran";
}

TEST_F(InterruptPhases, RobustStudyStoppedInItsNominalComparisonCommitsAnInterruptedSetThatResumeCompletes) {
  const std::string study = kSource + "/studies/robust_ci.yaml";
  const fs::path whole = dir_ / "whole", cut = dir_ / "cut";
  const Output reference = Cli("tune " + study + " --no-figure --out '" + whole.string() + "'");
  ASSERT_EQ(reference.code, 0) << reference.err;

  // Ctrl-C as soon as the first controller's nominal comparison starts.
  Job job = Start({"tune", study, "--no-figure", "--out", cut.string()}, dir_ / "no-bin", dir_ / "stdout.txt",
                  "nominal comparison");
  ASSERT_GT(job.pid, 0);
  const bool started = CtrlCWhereItStopped(job);
  const int code = Finish(job);
  ASSERT_TRUE(started) << "no nominal comparison; exit " << code << ": " << job.err_text;
  EXPECT_EQ(code, 130) << job.err_text;
  EXPECT_CONTAINS(job.err_text, "interrupted: continue with `cleggtune tune " + study + " --resume --out " +
                                    cut.string() + "`");
  ASSERT_TRUE(fs::exists(cut / "summary.json")) << job.err_text;
  const nlohmann::json summary = nlohmann::json::parse(ReadText(cut / "summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  // The fronts so far: SMC's robust search had ended before its comparison.
  EXPECT_EQ(ReadText(cut / "front_SMC.csv"), ReadText(whole / "front_SMC.csv"));
  EXPECT_TRUE(fs::exists(cut / "evaluations.csv"));

  const Output rest = Cli("tune " + study + " --no-figure --resume --out '" + cut.string() + "'");
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_EQ(nlohmann::json::parse(ReadText(cut / "summary.json"))["status"], "completed");
  for (const std::string f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv", "front_SMC_nominal.csv",
                              "front_SMC_Clegg_nominal.csv", "evaluations_nominal.csv", "knee.yaml",
                              "plant_samples.csv"})
    EXPECT_EQ(InDir(cut / f), InDir(whole / f)) << f;
}

}  // namespace
