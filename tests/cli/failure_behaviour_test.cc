// Hostile input and faults, one test per class of defect (issue 8): every
// test asserts the exit code, the message (naming the file or key), and that
// nothing outside the output directory changed.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/common/atomic_file.h"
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

class FailureBehaviour : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = cleggtune::testing_util::FreshTestDirectory("cleggtune-fail");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  Output Cli(const std::string& args) { return RunCli(args, dir_); }
  // A 10-s study: each run takes a few ms.
  fs::path ShortStudy(const std::string& extra = "") {
    return Write("short.yaml", "scenario: " + kCheckStudy + "\nsimulation: {duration: 10}\n" + extra);
  }
  // A device node where we can make one (root), else a FIFO: both are
  // files a writer must never replace.
  std::string MakeSpecial(const fs::path& p) {
    if (::geteuid() == 0 && ::mknod(p.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) return "device";
    EXPECT_EQ(::mkfifo(p.c_str(), 0666), 0);
    return "fifo";
  }
  static bool IsSpecial(const fs::path& p) {
    struct stat st = {};
    return ::lstat(p.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode));
  }
  fs::path dir_;
};

// ---- 1. never replace what is not a regular file ----------------------------

TEST_F(FailureBehaviour, ExciteRefusesToReplaceADeviceOrFifo) {
  const fs::path target = dir_ / "mynull";
  const std::string kind = MakeSpecial(target);
  const Output o = Cli("excite " + kSource + "/studies/excite_platform.yaml --out '" + target.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, target.string());
  EXPECT_CONTAINS(o.err, kind == "device" ? "character device" : "FIFO");
  EXPECT_TRUE(IsSpecial(target)) << "the " << kind << " was replaced";
}

TEST_F(FailureBehaviour, PlantedFifoSymlinkOrDeviceInsideAnOutputDirectoryIsRefusedBeforeTheWork) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  const fs::path outside = Write("precious.txt", "do not touch\n");
  fs::create_symlink(outside, out / "metrics.json");
  Output o = Cli("simulate " + ShortStudy().string() + " --out '" + out.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, (out / "metrics.json").string());
  EXPECT_CONTAINS(o.err, "symbolic link");
  EXPECT_EQ(ReadText(outside), "do not touch\n");
  EXPECT_TRUE(fs::is_symlink(out / "metrics.json"));
  EXPECT_FALSE(fs::exists(out / "SMC.csv")) << "nothing is written when a target is refused";

  fs::remove(out / "metrics.json");
  MakeSpecial(out / "summary.json");
  o = Cli("tune " + kCiStudy + " --evaluations 10 --no-figure --out '" + out.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, (out / "summary.json").string());
  EXPECT_TRUE(IsSpecial(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "evaluations.csv")) << "refused before any evaluation";
}

TEST_F(FailureBehaviour, OneCheckGuardsEveryWriter) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  EXPECT_THROW(cleggtune::WriteFileAtomic(fifo.string(), "x"), cleggtune::UnsafeOutputError);
  EXPECT_THROW(cleggtune::OpenForAppend(fifo.string()), cleggtune::UnsafeOutputError);
  const fs::path link = dir_ / "link";
  fs::create_symlink(dir_ / "absent-target", link);
  EXPECT_THROW(cleggtune::WriteFileAtomic(link.string(), "x"), cleggtune::UnsafeOutputError);
  EXPECT_FALSE(fs::exists(dir_ / "absent-target")) << "a symlink is never followed";
  EXPECT_THROW(cleggtune::EnsureDirectory(fifo.string()), cleggtune::UnsafeOutputError);
  EXPECT_TRUE(IsSpecial(fifo));
}

// ---- 2. inputs that are not regular files, and the size cap -----------------

TEST_F(FailureBehaviour, NonRegularInputsAreRefusedWithoutReadingThem) {
  const fs::path fifo = dir_ / "study.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  for (const std::string& input : {std::string("/dev/zero"), fifo.string(), dir_.string()}) {
    const auto t0 = std::chrono::steady_clock::now();
    const Output o = Cli("simulate '" + input + "'");
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << input;  // a hang guard: /dev/zero never ends
    EXPECT_EQ(o.code, 2) << input << ": " << o.err;
    EXPECT_CONTAINS(o.err, input);
    EXPECT_CONTAINS(o.err, "only regular files are read");
  }
  // A recipe named by a study goes through the same reader.
  const fs::path study = Write("tune.yaml", "scenario: " + kCheckStudy + "\ntuning: /dev/urandom\n");
  const Output o = Cli("tune '" + study.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "/dev/urandom");
}

TEST_F(FailureBehaviour, ConfigFilesLargerThanTheCapAreRefused) {
  const fs::path big = dir_ / "big.yaml";
  {
    std::ofstream out(big);
    out << "name: big\n";
    const std::string comment = "# " + std::string(1022, 'x') + "\n";
    for (int i = 0; i < 17 * 1024; ++i) out << comment;  // 17 MiB of comments
  }
  const Output o = Cli("simulate '" + big.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, big.string());
  EXPECT_CONTAINS(o.err, "larger than the 16.0 MiB");
}

// ---- 3. sizes that cannot be honoured ------------------------------------

TEST_F(FailureBehaviour, SampleCountsThatCannotBeHonouredAreErrorsNamingTheKey) {
  struct Case {
    std::string yaml, key, text;
  };
  const std::vector<Case> cases = {
      {"simulation: {duration: 1.0e17}", "simulation.duration", "more than simulation.max_samples"},
      {"simulation: {sample_time: 1.0e-300}", "simulation.sample_time", "more than simulation.max_samples"},
      {"simulation: {duration: 10, max_samples: 999}", "simulation.duration", "(999)"},
      {"simulation: {duration: 10.005}", "simulation.duration", "not a whole number of sample times"},
      {"controllers: [{name: A, type: smc_clegg, reset_filter_window: 1000000000}]",
       "controllers[0].reset_filter_window", "at most the run's 4000 samples"},
      {"reproduce: {sample_times: [0.01, 1.0e-300]}", "reproduce.sample_times[1]", "max_samples"},
  };
  for (const Case& c : cases) {
    const fs::path study = Write("sizes.yaml", "scenario: " + kCheckStudy + "\n" + c.yaml + "\n");
    const bool reproduce = c.yaml.rfind("reproduce", 0) == 0;
    const Output o = Cli(std::string(reproduce ? "reproduce" : "simulate") + " '" + study.string() + "'");
    EXPECT_EQ(o.code, 2) << c.yaml << ": " << o.err;
    EXPECT_CONTAINS(o.err, study.string() + ":");
    EXPECT_CONTAINS(o.err, c.key);
    EXPECT_CONTAINS(o.err, c.text);
  }
}

TEST_F(FailureBehaviour, ALoggedRunTooLargeForMemoryIsRefusedWithTheEstimate) {
  // 1e8 samples x 2 controllers x ~341 bytes: ~64 GiB, more than half of any
  // CI machine's memory; refused before anything is allocated.
  const fs::path study = Write("long.yaml", "scenario: " + kCheckStudy +
                                                "\nsimulation: {duration: 1.0e6, max_samples: 100000000}\n");
  const Output o = Cli("simulate '" + study.string() + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "simulation.duration");
  EXPECT_CONTAINS(o.err, "GiB of memory");
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "a refused run leaves no directory behind";
}

TEST_F(FailureBehaviour, OutOfMemoryIsExitCodeOneWithAMessageNotACoreDump) {
  // Under an address-space limit the log's allocation fails with bad_alloc
  // although the estimate is below half of the machine's memory.
  const fs::path study = Write("long.yaml", "scenario: " + kCheckStudy + "\nsimulation: {duration: 40000}\n");
  const Output o = cleggtune::testing_util::RunCommand(
      "ulimit -v 600000; '" + std::string(CLEGGTUNE_CLI) + "' simulate '" + study.string() + "' --out '" +
          (dir_ / "out").string() + "'",
      dir_);
  EXPECT_EQ(o.code, 1) << o.err;
  EXPECT_CONTAINS(o.err, "out of memory");
}

// ---- 4. Ctrl-C stops every command ------------------------------------------

// Starts `cleggtune ARGS`, waits until the run holds the lock of its output
// directory `out` (DIR/.cleggtune.lock names the holder's pid: the command has
// checked its input, taken the directory and started the work, which lasts
// many seconds) and, when `rows` is given, until that file has a data row,
// sends SIGINT, and returns the exit code and how long the process took to
// end after the signal. Driven by what is on disk, not by a delay: a loaded
// machine only makes the wait longer.
std::pair<int, double> InterruptWhenWorking(const std::vector<std::string>& args, const fs::path& out,
                                            const fs::path& log, const fs::path& rows = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    std::string cli = CLEGGTUNE_CLI;
    argv.push_back(cli.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(cli.c_str(), argv.data());
    ::_exit(127);
  }
  const std::string holder = "pid " + std::to_string(pid) + " ";
  const auto started = std::chrono::steady_clock::now();
  int status = 0;
  bool ended = false;
  const auto ready = [&] {
    if (ReadText(out / ".cleggtune.lock").rfind(holder, 0) != 0) return false;
    if (rows.empty()) return true;
    const std::string text = ReadText(rows);
    return std::count(text.begin(), text.end(), '\n') >= 2;  // the header and one evaluation
  };
  while (!ready()) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {  // ended before it took the directory
      ended = true;
      break;
    }
    if (std::chrono::steady_clock::now() - started > std::chrono::seconds(120)) break;  // hang guard
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(ended) << "the command ended before it started its work: " << ReadText(log);
  if (ended) return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0.0};
  // Stopped as soon as it is seen working, it gets the signal at that very
  // point of its work, however long the test took to look.
  ::kill(pid, SIGSTOP);
  ::waitpid(pid, &status, WUNTRACED);
  ::kill(pid, SIGINT);
  ::kill(pid, SIGCONT);
  const auto t0 = std::chrono::steady_clock::now();
  ::waitpid(pid, &status, 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, seconds};
}

// How long a command may take to end after Ctrl-C before the test calls it
// a hang. The loops poll the flag every sample (milliseconds); the bound is
// generous so that a loaded machine cannot fail the test.
constexpr double kHangSeconds = 60.0;

TEST_F(FailureBehaviour, CtrlCStopsSimulateAndLeavesThePreviousSetWhole) {
  const fs::path out = dir_ / "out";
  // A complete earlier run...
  ASSERT_EQ(Cli("simulate " + ShortStudy().string() + " --out '" + out.string() + "'").code, 0);
  const std::string metrics = ReadText(out / "metrics.json");
  // ...then a long one (~6 s per controller), interrupted.
  const fs::path study = Write("long.yaml", "scenario: " + kCheckStudy + "\nsimulation: {duration: 4000}\n");
  const auto [code, seconds] =
      InterruptWhenWorking({"simulate", study.string(), "--out", out.string()}, out, dir_ / "log.txt");
  EXPECT_EQ(code, 130) << ReadText(dir_ / "log.txt");
  EXPECT_LT(seconds, kHangSeconds);
  EXPECT_EQ(ReadText(out / "metrics.json"), metrics) << "the earlier set is untouched";
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".staging."), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  }
}

TEST_F(FailureBehaviour, CtrlCStopsReproduceAndTune) {
  {
    const fs::path out = dir_ / "rep";
    const auto [code, seconds] =
        InterruptWhenWorking({"reproduce", kSource + "/studies/paper.yaml", "--out", out.string()}, out, dir_ / "log.txt");
    EXPECT_EQ(code, 130) << ReadText(dir_ / "log.txt");
    EXPECT_LT(seconds, kHangSeconds);
    EXPECT_FALSE(fs::exists(out / "tables.json"));
    EXPECT_FALSE(fs::exists(out / "report.md"));
  }
  {
    const fs::path out = dir_ / "tune";
    const auto [code, seconds] =
        InterruptWhenWorking({"tune", kCiStudy, "--no-figure", "--out", out.string()}, out, dir_ / "log.txt",
                             out / "evaluations.csv");
    EXPECT_EQ(code, 130) << ReadText(dir_ / "log.txt");
    EXPECT_LT(seconds, kHangSeconds);
    // What was evaluated is kept, as a consistent set that --resume continues.
    EXPECT_TRUE(fs::exists(out / "evaluations.csv"));
    EXPECT_CONTAINS(ReadText(out / "summary.json"), "\"status\": \"interrupted\"");
  }
}

// ---- 5. a result directory is one consistent set ---------------------------

TEST_F(FailureBehaviour, FilesOfAnEarlierRunThatANewRunDoesNotWriteAreRemovedButUserFilesStay) {
  const fs::path out = dir_ / "out";
  const fs::path two = ShortStudy();
  ASSERT_EQ(Cli("simulate '" + two.string() + "' --out '" + out.string() + "'").code, 0);
  ASSERT_TRUE(fs::exists(out / "SMC_Clegg.csv"));
  Write("out/notes.md", "mine\n");
  // Leftovers of a kill -9: a staging directory and an atomic temporary.
  fs::create_directories(out / ".staging.999999999.0");
  Write("out/.metrics.json.tmp.999999999.3", "torn");
  const fs::path one = ShortStudy("controllers: [{name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}]\n");
  ASSERT_EQ(Cli("simulate '" + one.string() + "' --out '" + out.string() + "'").code, 0);
  EXPECT_TRUE(fs::exists(out / "SMC.csv"));
  EXPECT_FALSE(fs::exists(out / "SMC_Clegg.csv")) << "an old file must not look current";
  EXPECT_EQ(ReadText(out / "notes.md"), "mine\n") << "files cleggtune did not write are left alone";
  EXPECT_FALSE(fs::exists(out / ".staging.999999999.0"));
  EXPECT_FALSE(fs::exists(out / ".metrics.json.tmp.999999999.3"));
  EXPECT_CONTAINS(ReadText(out / cleggtune::kManifestFileName), "file: SMC.csv");
}

// ---- 6. one writer per output directory -------------------------------------

TEST_F(FailureBehaviour, ASecondWriterOfTheSameDirectoryIsRefusedNamingTheHolder) {
  const fs::path out = dir_ / "out";
  cleggtune::OutputDirectory held = cleggtune::OutputDirectory::Open(out.string(), "tune");
  const Output o = Cli("tune " + kCiStudy + " --evaluations 10 --no-figure --out '" + out.string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "in use by another cleggtune process");
  EXPECT_CONTAINS(o.err, "pid " + std::to_string(::getpid()));
  EXPECT_FALSE(fs::exists(out / "evaluations.csv"));
}

TEST_F(FailureBehaviour, ARerunOverEvaluationsNeedsResumeOrOverwrite) {
  const fs::path out = dir_ / "out";
  const std::string base = "tune " + kCiStudy + " --evaluations 20 --no-figure --out '" + out.string() + "'";
  ASSERT_EQ(Cli(base).code, 0);
  const std::string evaluations = ReadText(out / "evaluations.csv");
  Output o = Cli(base);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, (out / "evaluations.csv").string());
  EXPECT_CONTAINS(o.err, "--resume");
  EXPECT_CONTAINS(o.err, "--overwrite");
  EXPECT_EQ(ReadText(out / "evaluations.csv"), evaluations);
  o = Cli(base + " --overwrite");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "discarding");
}

// ---- 7. --resume trusts nothing it cannot check -----------------------------

TEST_F(FailureBehaviour, ResumeRefusesEvaluationsWithoutStudyAndRejectsImplausibleRows) {
  const fs::path out = dir_ / "out";
  const std::string base = "tune " + kCiStudy + " --evaluations 40 --no-figure --json --out '" + out.string() + "'";
  ASSERT_EQ(Cli(base).code, 0);
  // An edited row: IAE = -5 would be the best point of any front.
  std::string csv = ReadText(out / "evaluations.csv");
  std::vector<std::string> lines;
  for (std::size_t p = 0, e; (e = csv.find('\n', p)) != std::string::npos; p = e + 1)
    lines.push_back(csv.substr(p, e - p));
  // Header: controller,subproblem,<the gains>,status,feasible,IAE,...
  std::vector<std::string> cells;
  {
    std::string cell;
    for (char ch : lines[1]) {
      if (ch == ',') {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += ch;
      }
    }
    cells.push_back(cell);
  }
  std::size_t iae = 0;
  {
    std::stringstream header(lines[0]);
    std::size_t i = 0;
    for (std::string name; std::getline(header, name, ','); ++i)
      if (name == "IAE") iae = i;
  }
  ASSERT_GT(iae, 0u) << lines[0];
  ASSERT_GT(cells.size(), iae);
  cells[iae] = "-5";
  std::string edited;
  for (std::size_t i = 0; i < cells.size(); ++i) edited += (i ? "," : "") + cells[i];
  lines[1] = edited;
  std::string rewritten;
  for (const std::string& l : lines) rewritten += l + "\n";
  std::ofstream(out / "evaluations.csv", std::ios::trunc) << rewritten;

  Output o = Cli(base + " --resume");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "\"resume_rejected\": 1");
  EXPECT_EQ(o.out.find("\"IAE\": -5"), std::string::npos) << "the edited row reached a front";
  EXPECT_CONTAINS(o.err, "failed the resume checks");

  fs::remove(out / "study.yaml");
  o = Cli(base + " --resume");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "no study.yaml");
}

// ---- 8. names that collide, control characters --------------------------------

TEST_F(FailureBehaviour, ColliderNamesAndControlCharactersAreRefusedAtLoad) {
  Output o = Cli("simulate '" +
                 ShortStudy("controllers: [{name: A/B, type: smc}, {name: A_B, type: smc}]\n").string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "controllers[1].name");
  EXPECT_CONTAINS(o.err, "'A/B' and 'A_B'");
  const auto t0 = std::chrono::steady_clock::now();
  o = Cli("reproduce '" + ShortStudy("name: \"bad\\0name\"\n").string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, ":3: name: must not contain control characters");
  // Refused when the study is loaded, before the reproduction's runs start
  // (they would print progress); the time bound is only a hang guard.
  EXPECT_EQ(o.err.find("runs"), std::string::npos) << o.err;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << "validated at load";
}

// ---- 9. search spaces that overflow --------------------------------------------

TEST_F(FailureBehaviour, ASearchRangeWhoseRatioOverflowsIsRefused) {
  const fs::path study = Write(
      "wide.yaml", "scenario: " + kCheckStudy +
                       "\ntuning: {gains: {lambda1: {min: 1.0e-200, max: 1.0e+200, scale: log}}}\n");
  const Output o = Cli("tune '" + study.string() + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "gains.lambda1.max");
  EXPECT_CONTAINS(o.err, "max / min overflows");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- 11. smaller ones ------------------------------------------------------------

TEST_F(FailureBehaviour, EmptyOutAndNonFiniteSecondsAreErrors) {
  Output o = Cli("simulate " + ShortStudy().string() + " --out ''");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "--out");
  o = Cli("tune " + kCiStudy + " --seconds nan");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "--seconds");
  EXPECT_CONTAINS(o.err, "finite");
}

}  // namespace
