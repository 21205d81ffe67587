// `cleggtune tune` and `reproduce` under mpirun (docs/distributed.md), on
// the CI study cut to a small budget: one, two and three ranks (three on two
// cores with --oversubscribe) write the same archive, fronts and summary as
// one process with the same seed, for the classic, the surrogate and a
// robust search (plant samples per candidate) and for the reproduction's
// tables; a study interrupted on two ranks
// resumes on three or on one to the same files (a robust one too); Ctrl-C on the ranks ends it
// with exit code 130 and the interrupted set committed; a rank killed with
// SIGKILL ends it (rank 0 says so and ends with exit code 1, no hang) with
// every evaluation that reached rank 0 on disk, from which --resume
// finishes the study to the same files. Skipped without mpirun.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mpi/mpi_util.h"
#include "report/report_test_util.h"
#include "test_util/cli_runner.h"
#include "test_util/process_state.h"

namespace cleggtune {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_util::Background;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCommand;
using testing_util::ProcState;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;
const std::string kCi = kSource + "/studies/pareto_ci.yaml";
const std::vector<std::string> kTuneFiles = {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv", "knee.yaml"};

std::string Cli() { return std::string("'") + CLEGGTUNE_CLI + "'"; }

// summary.json without what depends on the run's timing or process count.
json Comparable(json j) {
  if (j.is_object()) {
    for (const char* k : {"wall_ms", "search_wall_ms", "surrogate_ms", "ranks"}) j.erase(k);
    for (auto& [k, v] : j.items()) v = Comparable(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = Comparable(v);
  }
  return j;
}

// Every name under `dir` (hidden files too), relative.
std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(fs::relative(e.path(), dir).string());
  return names;
}

long DataRows(const fs::path& csv) {
  std::ifstream in(csv);
  long lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return std::max(0L, lines - 1);
}

class MpiCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = testing_util::MpiUnavailable();
    if (!why.empty()) GTEST_SKIP() << why;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("cleggtune-mpi-" + std::to_string(getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  // `cleggtune ARGS` in one process (ranks = 0) or under `mpirun -n ranks`.
  Output Run(int ranks, const std::string& args) {
    const std::string launcher = ranks > 0 ? testing_util::Mpirun(ranks) + " " : "";
    return RunCommand(launcher + Cli() + " " + args, dir_);
  }

  // Runs `args --out DIR/work` and moves the results to DIR/name, so that
  // every run writes the same out_dir into its files.
  Output RunInto(int ranks, const std::string& args, const std::string& name) {
    const Output o = Run(ranks, args + " --out '" + (dir_ / "work").string() + "'");
    fs::rename(dir_ / "work", dir_ / name);
    return o;
  }

  void ExpectSameTuneFiles(const std::string& a, const std::string& b, int ranks_b) {
    for (const std::string& f : kTuneFiles) {
      const std::string x = ReadText(dir_ / a / f);
      EXPECT_FALSE(x.empty()) << a << "/" << f;
      EXPECT_EQ(x, ReadText(dir_ / b / f)) << f << " differs between " << a << " and " << b;
    }
    const json ja = json::parse(ReadText(dir_ / a / "summary.json"));
    const json jb = json::parse(ReadText(dir_ / b / "summary.json"));
    EXPECT_EQ(Comparable(ja).dump(1), Comparable(jb).dump(1)) << "summary.json: " << a << " vs " << b;
    EXPECT_EQ(jb["ranks"], ranks_b);
  }

  std::string SurrogateStudy(long evaluations) {
    const fs::path study = dir_ / "surrogate.yaml";
    std::ofstream(study) << "name: surrogate_ci\nscenario: " << kSource << "/studies/paper.yaml\n"
                         << "simulation: {duration: 10}\n"
                         << "disturbances:\n  - {start: 5.0, end: 5.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}\n"
                         << "tuning: {include: " << kSource << "/tuning/ci_small.yaml, front: {search: surrogate}, "
                         << "budget: {evaluations: " << evaluations << "}}\ntune: [SMC, SMC+Clegg]\n";
    return study.string();
  }

  // Starts `mpirun -n ranks cleggtune ARGS` in the background and waits
  // until rank 0 has appended at least `rows` evaluations.
  std::unique_ptr<Background> StartAndWaitForRows(int ranks, const std::string& args, const fs::path& out,
                                                  long rows) {
    auto p = std::make_unique<Background>(testing_util::Mpirun(ranks) + " " + Cli() + " " + args, dir_ / "bg.out",
                                          dir_ / "bg.err");
    const auto t0 = std::chrono::steady_clock::now();
    while (DataRows(out / "evaluations.csv") < rows &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return p;
  }

  // Stops `pids` with SIGSTOP and returns once each is stopped (or gone),
  // then checks that the study in `out` is unfinished: fewer than `total`
  // evaluations on disk. A stopped rank does no more work, so a signal sent
  // now reaches a study that cannot end before it, however loaded the
  // machine is: what the signal tests assert follows from what is on disk,
  // not from how fast the study runs.
  void FreezeUnfinished(const std::vector<pid_t>& pids, const fs::path& out, long total) {
    for (pid_t r : pids) ASSERT_EQ(kill(r, SIGSTOP), 0) << "rank " << r;
    for (pid_t r : pids) {
      const auto t0 = std::chrono::steady_clock::now();
      while (ProcState(r) != 'T' && ProcState(r) != 0 &&
             std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const char state = ProcState(r);
      ASSERT_TRUE(state == 'T' || state == 0) << "rank " << r << " did not stop (state " << state << ")";
    }
    ASSERT_LT(DataRows(out / "evaluations.csv"), total) << "the study ended before it was frozen";
  }

  // The ranks' processes (the children of mpirun), by rank.
  std::vector<pid_t> Ranks(pid_t mpirun, int ranks) {
    std::vector<pid_t> pids;
    for (int r = 0; r < ranks; ++r) pids.push_back(testing_util::RankPid(mpirun, r));
    return pids;
  }

  fs::path dir_;
};

TEST_F(MpiCli, TheClassicSearchWritesTheSameFilesOnOneTwoAndThreeRanks) {
  const std::string args = "tune " + kCi + " --evaluations 60 --threads 1 --no-figure";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  for (int ranks : {1, 2, 3}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const Output o = RunInto(ranks, args, name);
    ASSERT_EQ(o.code, 0) << o.err;
    ExpectSameTuneFiles("single", name, ranks);
    // The other ranks wrote nothing: not even a lock or a staging directory.
    EXPECT_EQ(Listing(dir_ / name), Listing(dir_ / "single"));
  }
  // Rank 0 alone printed (one table, one "wrote" line).
  const Output o = Run(3, args + " --out '" + (dir_ / "printed").string() + "'");
  ASSERT_EQ(o.code, 0) << o.err;
  std::size_t wrote = 0;
  for (std::size_t at = o.out.find("wrote "); at != std::string::npos; at = o.out.find("wrote ", at + 1)) ++wrote;
  EXPECT_EQ(wrote, 1u) << o.out;
}

TEST_F(MpiCli, TheSurrogateSearchWritesTheSameFilesOnOneTwoAndThreeRanks) {
  const std::string args = "tune " + SurrogateStudy(60) + " --threads 1 --no-figure";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  const json summary = json::parse(ReadText(dir_ / "single" / "summary.json"));
  ASSERT_EQ(summary["controllers"][0]["search"], "surrogate");
  for (int ranks : {1, 2, 3}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const Output o = RunInto(ranks, args, name);
    ASSERT_EQ(o.code, 0) << o.err;
    ExpectSameTuneFiles("single", name, ranks);
  }
}

TEST_F(MpiCli, TheReproductionsTablesAreTheSameOnOneTwoAndThreeRanks) {
  const fs::path study = dir_ / "short.yaml";
  std::ofstream(study) << testing_util::kShortReproduceStudy;
  const std::string args = "reproduce " + study.string() + " --threads 1 --no-figures";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  // tables.json holds no timing or process count (those are run_info.json's),
  // so it is the same file, byte for byte.
  for (int ranks : {1, 2, 3}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const Output o = RunInto(ranks, args, name);
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_EQ(ReadText(dir_ / name / "tables.json"), ReadText(dir_ / "single" / "tables.json")) << name;
    EXPECT_EQ(json::parse(ReadText(dir_ / name / "run_info.json"))["ranks"], ranks);
  }
}

TEST_F(MpiCli, AStudyInterruptedOnTwoRanksResumesOnThreeOrOneToTheSameFiles) {
  const std::string args = "tune " + kCi + " --evaluations 60 --threads 1 --no-figure";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  const fs::path cut = dir_ / "cut";
  const Output first = Run(2, args + " --out '" + cut.string() + "' --stop-after 40 --json");
  ASSERT_EQ(first.code, 0) << first.err;
  const json j = json::parse(first.out);
  EXPECT_EQ(j["status"], "interrupted");
  long simulated = 0;
  for (const auto& c : j["controllers"]) simulated += c["simulated"].get<long>();
  // On several ranks the root counts the new evaluations as they arrive and
  // stops the round at the limit; rank 1 hears of it a message later, and
  // the evaluations it makes meanwhile (a few ms each) are kept, so the
  // count ends a little past the limit (in one process it is exact).
  EXPECT_GE(simulated, 40);
  EXPECT_LE(simulated, 40 + 10);
  EXPECT_EQ(DataRows(cut / "evaluations.csv"), simulated);
  fs::copy(cut, dir_ / "cut_copy", fs::copy_options::recursive);

  for (const auto& [ranks, name] : {std::pair{3, std::string("cut")}, std::pair{0, std::string("cut_copy")}}) {
    const Output rest = Run(ranks, args + " --out '" + (dir_ / name).string() + "' --resume --json");
    ASSERT_EQ(rest.code, 0) << rest.err;
    const json r = json::parse(rest.out);
    EXPECT_EQ(r["status"], "completed");
    EXPECT_EQ(r["preloaded_evaluations"].get<long>(), simulated);
    long replayed = 0;
    for (const auto& c : r["controllers"]) replayed += c["replayed"].get<long>();
    EXPECT_EQ(replayed, simulated);
    for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv"})
      EXPECT_EQ(ReadText(dir_ / name / f), ReadText(dir_ / "single" / f)) << f << " after resuming on " << ranks;
  }
}

// A robust study (studies/robust_ci.yaml: 4 plant samples per candidate,
// 80 evaluations per controller, and the nominal front searched and
// evaluated under the same samples): every candidate's batched run over the
// samples is one evaluation of a round's task, the nominal front's points
// under the samples are tasks too, so all of it is spread over the ranks.
const std::string kRobust = kSource + "/studies/robust_ci.yaml";
const std::vector<std::string> kRobustFiles = {
    "evaluations.csv",        "front_SMC.csv",         "front_SMC_Clegg.csv",         "knee.yaml",
    "evaluations_nominal.csv", "front_SMC_nominal.csv", "front_SMC_Clegg_nominal.csv", "plant_samples.csv"};

TEST_F(MpiCli, TheRobustSearchWritesTheSameFilesOnOneTwoAndThreeRanks) {
  const std::string args = "tune " + kRobust + " --threads 1 --no-figure";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  const json single = json::parse(ReadText(dir_ / "single" / "summary.json"));
  // The study is what it says: robust, with its nominal comparison.
  ASSERT_TRUE(single.contains("robust")) << single.dump(1).substr(0, 2000);
  for (int ranks : {1, 2, 3}) {
    const std::string name = "ranks" + std::to_string(ranks);
    const Output o = RunInto(ranks, args, name);
    ASSERT_EQ(o.code, 0) << o.err;
    for (const std::string& f : kRobustFiles) {
      const std::string x = ReadText(dir_ / "single" / f);
      EXPECT_FALSE(x.empty()) << f;
      EXPECT_EQ(x, ReadText(dir_ / name / f)) << f << " differs on " << ranks << " ranks";
    }
    const json j = json::parse(ReadText(dir_ / name / "summary.json"));
    EXPECT_EQ(Comparable(j).dump(1), Comparable(single).dump(1)) << "summary.json on " << ranks << " ranks";
    EXPECT_EQ(j["ranks"], ranks);
  }
}

TEST_F(MpiCli, ARobustStudyStoppedOnTwoRanksResumesOnThreeOrOneToTheSameFiles) {
  const std::string args = "tune " + kRobust + " --threads 1 --no-figure";
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  const fs::path cut = dir_ / "cut";
  const Output first = Run(2, args + " --out '" + cut.string() + "' --stop-after 50 --json");
  ASSERT_EQ(first.code, 0) << first.err;
  const json j = json::parse(first.out);
  EXPECT_EQ(j["status"], "interrupted");
  long simulated = 0;
  for (const auto& c : j["controllers"]) simulated += c["simulated"].get<long>();
  EXPECT_GE(simulated, 50);
  EXPECT_LE(simulated, 50 + 10);  // as for the plain study above
  EXPECT_EQ(DataRows(cut / "evaluations.csv"), simulated);
  fs::copy(cut, dir_ / "cut_copy", fs::copy_options::recursive);

  for (const auto& [ranks, name] : {std::pair{3, std::string("cut")}, std::pair{0, std::string("cut_copy")}}) {
    const Output rest = Run(ranks, args + " --out '" + (dir_ / name).string() + "' --resume --json");
    ASSERT_EQ(rest.code, 0) << rest.err;
    const json r = json::parse(rest.out);
    EXPECT_EQ(r["status"], "completed");
    EXPECT_EQ(r["preloaded_evaluations"].get<long>(), simulated);
    for (const std::string& f : kRobustFiles) {
      std::string text = ReadText(dir_ / name / f);
      // knee.yaml names its own path (the results directory) in a comment.
      if (f == "knee.yaml") {
        const std::string here = (dir_ / name).string(), there = (dir_ / "work").string();
        if (const std::size_t at = text.find(here); at != std::string::npos) text.replace(at, here.size(), there);
      }
      EXPECT_EQ(text, ReadText(dir_ / "single" / f)) << f << " after resuming on " << ranks;
    }
  }
}

// The budget of the signal tests: long enough (a few seconds) to be cut.
const std::string kLongArgs = "tune " + kCi + " --evaluations 300 --threads 1 --no-figure";
const long kLongRows = 2 * 300;  // evaluations of the whole study (two controllers)

TEST_F(MpiCli, CtrlCOnEveryRankEndsTheRunWith130AndTheInterruptedSetCommitted) {
  // What a terminal's Ctrl-C under srun, or `scancel --signal=INT`, does:
  // SIGINT to every rank.
  const fs::path out = dir_ / "cut";
  auto p = StartAndWaitForRows(2, kLongArgs + " --out '" + out.string() + "'", out, 30);
  const std::vector<pid_t> ranks = Ranks(p->pid(), 2);
  ASSERT_GT(ranks[0], 0);
  ASSERT_GT(ranks[1], 0);
  ASSERT_NO_FATAL_FAILURE(FreezeUnfinished(ranks, out, kLongRows));
  for (pid_t r : ranks) kill(r, SIGINT);  // pending until the ranks go on
  for (pid_t r : ranks) kill(r, SIGCONT);
  const int code = p->Wait(60);
  ASSERT_NE(code, -2) << "the run did not end within 60 s of Ctrl-C";
  EXPECT_EQ(code, 130) << ReadText(dir_ / "bg.err");
  const json j = json::parse(ReadText(out / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["ranks"], 2);

  ASSERT_EQ(RunInto(0, kLongArgs, "single").code, 0);
  const Output rest = Run(0, kLongArgs + " --out '" + out.string() + "' --resume");
  ASSERT_EQ(rest.code, 0) << rest.err;
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv"})
    EXPECT_EQ(ReadText(out / f), ReadText(dir_ / "single" / f)) << f;
}

TEST_F(MpiCli, ALostRankEndsTheRunWithExitCode1AndEveryEvaluationOnDiskForResume) {
  const fs::path out = dir_ / "cut";
  auto p = StartAndWaitForRows(2, kLongArgs + " --out '" + out.string() + "'", out, 30);
  const pid_t rank0 = testing_util::RankPid(p->pid(), 0);
  const pid_t rank1 = testing_util::RankPid(p->pid(), 1);
  ASSERT_GT(rank0, 0);
  ASSERT_GT(rank1, 0);
  ASSERT_NO_FATAL_FAILURE(FreezeUnfinished({rank0}, out, kLongRows));  // rank 0 cannot finish the study before rank 1 is gone
  kill(rank1, SIGKILL);
  kill(rank0, SIGCONT);
  const int code = p->Wait(60);
  ASSERT_NE(code, -2) << "the run hung after rank 1 was killed";
  // mpirun reports the killed rank (137 = 128 + SIGKILL); rank 0 ended by
  // itself with exit code 1 and said why.
  EXPECT_NE(code, 0);
  const std::string err = ReadText(dir_ / "bg.err");
  EXPECT_NE(err.find("rank 1 stopped answering"), std::string::npos) << err;
  EXPECT_NE(err.find("rank 0 ends the run with exit code 1"), std::string::npos) << err;
  // No final set was committed, and the live evaluations.csv holds whole rows.
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const std::string csv = ReadText(out / "evaluations.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  EXPECT_GE(DataRows(out / "evaluations.csv"), 30);

  ASSERT_EQ(RunInto(0, kLongArgs, "single").code, 0);
  const Output rest = Run(0, kLongArgs + " --out '" + out.string() + "' --resume --json");
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_EQ(json::parse(rest.out)["resume_rejected"], 0);
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv"})
    EXPECT_EQ(ReadText(out / f), ReadText(dir_ / "single" / f)) << f;
}

TEST_F(MpiCli, CtrlCToMpirunKeepsEveryEvaluationOnDisk) {
  // Open MPI 4.1's mpirun answers SIGINT at once with SIGCONT to the ranks,
  // then SIGTERM a second later (and SIGKILL a second after that), and exits
  // with 1 itself (seen with a rank that logs the signals it gets). In that
  // second the ranks go on: a quick machine finishes the study (summary
  // "completed"), a slower one is stopped by the SIGTERM and commits the
  // interrupted set, or is killed before it commits. Which one happens is
  // the machine's, not ours: an earlier version of this test expected the
  // interrupted set and failed on a fresh clone. What holds in every case
  // is checked: the study was unfinished when the Ctrl-C came (the ranks are
  // frozen while that is checked and the signal sent), evaluations.csv
  // holds whole rows, a committed summary is either outcome, and --resume
  // ends with the same files as one process.
  const std::string args = "tune " + kCi + " --threads 1 --no-figure";
  const fs::path out = dir_ / "cut";
  auto p = StartAndWaitForRows(2, args + " --out '" + out.string() + "'", out, 30);
  const std::vector<pid_t> ranks = Ranks(p->pid(), 2);
  ASSERT_GT(ranks[0], 0);
  ASSERT_GT(ranks[1], 0);
  ASSERT_NO_FATAL_FAILURE(FreezeUnfinished(ranks, out, 2 * 500));
  kill(p->pid(), SIGINT);
  for (pid_t r : ranks) kill(r, SIGCONT);  // what mpirun does itself, at once
  const int code = p->Wait(60);
  ASSERT_NE(code, -2) << "mpirun did not end within 60 s of Ctrl-C";
  const std::string csv = ReadText(out / "evaluations.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n') << "a torn row";
  if (fs::exists(out / "summary.json")) {
    const std::string status = json::parse(ReadText(out / "summary.json"))["status"];
    EXPECT_TRUE(status == "interrupted" || status == "completed") << status;
    if (status == "interrupted") {
      EXPECT_NE(code, 0);
    }
  }
  ASSERT_EQ(RunInto(0, args, "single").code, 0);
  const Output rest = Run(0, args + " --out '" + out.string() + "' --resume");
  ASSERT_EQ(rest.code, 0) << rest.err;
  for (const char* f : {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv"})
    EXPECT_EQ(ReadText(out / f), ReadText(dir_ / "single" / f)) << f;
}

TEST_F(MpiCli, OtherCommandsRunOnRankZeroAloneAndEveryRankExitsWithItsCode) {
  const fs::path study = dir_ / "short.yaml";
  const std::string text = testing_util::kShortReproduceStudy;
  std::ofstream(study) << text.substr(0, text.find("reproduce:"));
  const Output o = Run(2, "simulate " + study.string() + " --out '" + (dir_ / "sim").string() + "'");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("note: `simulate` runs on rank 0 alone"), std::string::npos) << o.err;
  EXPECT_TRUE(fs::exists(dir_ / "sim"));
  // Bad input: exit code 2 from rank 0, reported once.
  const Output bad = Run(3, "tune " + (dir_ / "missing.yaml").string());
  EXPECT_EQ(bad.code, 2) << bad.err;
  std::size_t errors = 0;
  for (std::size_t at = bad.err.find("error:"); at != std::string::npos; at = bad.err.find("error:", at + 1)) ++errors;
  EXPECT_EQ(errors, 1u) << bad.err;
}

}  // namespace
}  // namespace cleggtune
