// docs/distributed.md's sbatch script on a real, private, one-node Slurm
// cluster: munged, slurmctld and slurmd started by the test as root, with
// their key, sockets, state, spool, logs and ports under a temporary
// directory (never the system's /etc/slurm, /run/munge or default ports).
// The script is taken from the document itself, so the two cannot drift.
// The job is interrupted with `scancel --signal=INT` while the study is
// provably unfinished, the script resubmits itself (exit code 130), and the
// resubmitted job resumes the study to the same files as one process.
// Skipped, with the reason, when the cluster cannot be started here (not
// root, Slurm or munge not installed, no MPI, a daemon that fails).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mpi/mpi_util.h"
#include "test_util/cli_runner.h"
#include "test_util/process_state.h"

namespace cleggtune {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCommand;
using testing_util::PendingOrRunning;
using testing_util::ProcState;

const std::string kSource = CLEGGTUNE_SOURCE_DIR;

// The study the job runs (through the script's CLEGGTUNE_* variables): the CI
// study with a budget that takes a few seconds, so that there is a study to
// interrupt, and the tune options that both the job and the reference get.
const std::string kStudy = "studies/pareto_ci.yaml";
const std::string kTuneArgs = "--evaluations 300 --no-figure";
const std::vector<std::string> kTuneFiles = {"evaluations.csv", "front_SMC.csv", "front_SMC_Clegg.csv", "knee.yaml"};

// Hang guards only: every wait below ends as soon as what it waits for is
// observed (a row on disk, a job state, a process state).
constexpr double kGuardSeconds = 120;

bool WaitFor(const std::function<bool()>& done, double seconds = kGuardSeconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

long DataRows(const fs::path& csv) {
  std::ifstream in(csv);
  long lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return std::max(0L, lines - 1);
}

std::string Tail(const fs::path& file, std::size_t bytes = 1500) {
  const std::string text = ReadText(file);
  return "--- " + file.string() + " (last " + std::to_string(bytes) + " bytes):\n" +
         (text.size() > bytes ? text.substr(text.size() - bytes) : text) + "\n";
}

bool Gone(pid_t pid) {
  const char s = ProcState(pid);
  return s == 0 || s == 'Z' || s == 'X';  // a zombie nobody reaps has ended too
}

std::vector<std::string> Environment(pid_t pid) {
  std::ifstream env("/proc/" + std::to_string(pid) + "/environ", std::ios::binary);
  std::vector<std::string> vars;
  for (std::string var; std::getline(env, var, '\0');) vars.push_back(var);
  return vars;
}
bool Has(const std::vector<std::string>& vars, const std::string& var) {
  return std::find(vars.begin(), vars.end(), var) != vars.end();
}

std::vector<pid_t> AllPids() {
  std::vector<pid_t> pids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") == std::string::npos) pids.push_back(std::stoi(name));
  }
  return pids;
}


// A program on the PATH or in /usr/sbin (daemons), "" when there is none.
std::string Which(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = std::string(path ? path : "") + ":/usr/sbin:/sbin:/usr/bin";
  for (std::size_t at = 0; at <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', at), dirs.size());
    const fs::path p = fs::path(dirs.substr(at, end - at)) / name;
    if (end > at && access(p.c_str(), X_OK) == 0) return p.string();
    at = end + 1;
  }
  return "";
}

// Two free TCP ports on the loopback interface for slurmctld and slurmd.
std::vector<int> FreePorts(int n) {
  std::vector<int> fds, ports;
  for (int i = 0; i < n; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
      return {};
    fds.push_back(fd);
    ports.push_back(ntohs(a.sin_port));
  }
  for (int fd : fds) close(fd);
  return ports;
}

// The ```bash block of docs/distributed.md that holds the #SBATCH lines.
std::string SbatchScriptFromTheDocs() {
  const std::string doc = ReadText(kSource + "/docs/distributed.md");
  for (std::size_t at = doc.find("```bash\n"); at != std::string::npos; at = doc.find("```bash\n", at + 1)) {
    const std::size_t begin = at + 8, end = doc.find("\n```", begin);
    if (end == std::string::npos) break;
    const std::string block = doc.substr(begin, end - begin + 1);
    if (block.find("#SBATCH") != std::string::npos) return block;
  }
  return "";
}

class SlurmCluster : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cleggtune-slurm-" + std::to_string(getpid()));
    conf_ = dir_ / "slurm.conf";
    const std::string why = StartCluster();
    if (!why.empty()) {
      StopCluster();
      GTEST_SKIP() << why;
    }
  }

  void TearDown() override {
    StopCluster();
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  // "" once the cluster is up, otherwise why it cannot be (with the logs).
  std::string StartCluster() {
    if (geteuid() != 0) return "a private Slurm cluster needs root (slurmd runs jobs as their user)";
    if (const std::string why = testing_util::MpiUnavailable(); !why.empty()) return why;
    for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "srun", "squeue", "scancel", "scontrol", "sinfo"})
      if (Which(p).empty()) return std::string(p) + " not found (apt-get install slurm-wlm munge; scripts/setup does)";
    const std::vector<int> ports = FreePorts(2);
    if (ports.size() != 2) return "no free TCP port on 127.0.0.1";
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    const std::string node = std::string(host).substr(0, std::string(host).find('.'));

    fs::remove_all(dir_);
    for (const char* d : {"munge", "state", "spool", "tmp", "log", "submit/build"}) fs::create_directories(dir_ / d);
    // munged wants its key private and its socket's directory reachable.
    fs::permissions(dir_ / "munge", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                        fs::perms::others_read | fs::perms::others_exec);
    {
      std::ifstream random("/dev/urandom", std::ios::binary);
      std::string key(1024, '\0');
      random.read(key.data(), static_cast<std::streamsize>(key.size()));
      std::ofstream(dir_ / "munge/munge.key", std::ios::binary) << key;
      chmod((dir_ / "munge/munge.key").c_str(), 0400);
    }
    // The daemons, the clients and every job inherit SLURM_CONF: they all
    // talk to this cluster only (and TearDown finds them by it).
    setenv("SLURM_CONF", conf_.c_str(), 1);
    const std::string d = dir_.string();
    const Output munged = RunCommand(Which("munged") + " --force --key-file=" + d + "/munge/munge.key --socket=" + d +
                                         "/munge/munge.sock --pid-file=" + d + "/munge/munged.pid --log-file=" + d +
                                         "/log/munged.log --seed-file=" + d + "/munge/munged.seed",
                                     dir_);
    if (munged.code != 0 || !WaitFor([&] { return fs::exists(dir_ / "munge/munge.sock"); }, 30))
      return "munged did not start (exit code " + std::to_string(munged.code) + "): " + munged.err +
             Tail(dir_ / "log/munged.log");

    std::ofstream(conf_) << "ClusterName=cleggtest\n"
                         << "SlurmctldHost=" << node << "(127.0.0.1)\n"
                         << "SlurmctldPort=" << ports[0] << "\nSlurmdPort=" << ports[1] << "\n"
                         << "SlurmUser=root\nSlurmdUser=root\n"
                         << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << d << "/munge/munge.sock\n"
                         << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\nTmpFS=" << d
                         << "/tmp\n"
                         << "SlurmctldPidFile=" << d << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\n"
                         << "SlurmctldLogFile=" << d << "/log/slurmctld.log\nSlurmdLogFile=" << d << "/log/slurmd.log\n"
                         << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                         << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
                         << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
                         << "MpiDefault=none\nReturnToService=2\n"
                         // Finished jobs stay visible to scontrol (there is no accounting database).
                         << "MinJobAge=3600\n"
                         << "NodeName=" << node << " NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n"
                         << "PartitionName=one Nodes=" << node << " Default=YES MaxTime=INFINITE State=UP\n";
    const Output ctld = RunCommand(Which("slurmctld"), dir_);
    const Output slurmd = RunCommand(Which("slurmd"), dir_);
    const bool idle = ctld.code == 0 && slurmd.code == 0 &&
                      WaitFor([&] { return RunCommand("sinfo -h -o %t", dir_).out.rfind("idle", 0) == 0; }, 60);
    if (!idle)
      return "the Slurm daemons did not start (slurmctld exit code " + std::to_string(ctld.code) + ", slurmd " +
             std::to_string(slurmd.code) + "): " + ctld.err + slurmd.err + Tail(dir_ / "log/slurmctld.log") +
             Tail(dir_ / "log/slurmd.log");
    // `srun --mpi=list` names pmix even when the plugin cannot load the
    // library (it dlopens the unversioned libpmix.so, Debian's libpmix-dev).
    const Output pmix = RunCommand("srun --mpi=pmix -n 1 true", dir_);
    if (pmix.code != 0)
      return "srun --mpi=pmix does not work here (exit code " + std::to_string(pmix.code) +
             "; 'can not load PMIx library' wants apt-get install libpmix-dev): " + pmix.err +
             Tail(dir_ / "log/slurmd.log");
    return "";
  }

  // Cancels every job of the cluster, stops slurmd, slurmctld and munged by
  // their pid files and waits for them to exit, then kills whatever is left
  // that was started with this cluster's SLURM_CONF (job steps, ranks).
  // Safe to call at any point of StartCluster and more than once.
  void StopCluster() {
    if (dir_.empty() || !fs::exists(dir_)) return;
    const std::string mine = "SLURM_CONF=" + conf_.string();
    if (fs::exists(dir_ / "slurmctld.pid")) {
      std::string jobs = RunCommand("squeue -h -o %i", dir_).out;
      std::replace(jobs.begin(), jobs.end(), '\n', ' ');
      if (jobs.find_first_not_of(' ') != std::string::npos) {
        RunCommand("scancel --full --signal=KILL " + jobs, dir_);
        RunCommand("scancel " + jobs, dir_);
        WaitFor([&] { return RunCommand("squeue -h -o %i", dir_).out.empty(); }, 30);
      }
    }
    const auto stop = [&](pid_t pid) {
      kill(pid, SIGTERM);
      if (!WaitFor([&] { return Gone(pid); }, 30)) {
        kill(pid, SIGKILL);
        WaitFor([&] { return Gone(pid); }, 30);
      }
    };
    for (const char* file : {"slurmd.pid", "slurmctld.pid", "munge/munged.pid"}) {
      std::ifstream in(dir_ / file);
      pid_t pid = 0;
      // Only a live process of ours: a stale pid file may name another now.
      if (in >> pid && pid > 0 && !Gone(pid) && Has(Environment(pid), mine)) stop(pid);
      std::error_code ec;
      fs::remove(dir_ / file, ec);
    }
    for (pid_t pid : AllPids()) {
      if (pid != getpid() && !Gone(pid) && Has(Environment(pid), mine)) {
        kill(pid, SIGKILL);
        WaitFor([&] { return Gone(pid); }, 30);
      }
    }
    unsetenv("SLURM_CONF");
  }

  // The job's "JobState" or "ExitCode" (scontrol keeps finished jobs for
  // MinJobAge), "" when scontrol does not know the job.
  std::string JobField(const std::string& job, const std::string& field) {
    const std::string line = RunCommand("scontrol -o show job " + job, dir_).out;
    const std::size_t at = line.find(" " + field + "=");
    if (at == std::string::npos) return "";
    const std::size_t begin = at + field.size() + 2;
    return line.substr(begin, line.find_first_of(" \n", begin) - begin);
  }
  bool Finished(const std::string& job) {
    const std::string s = JobField(job, "JobState");
    return !s.empty() && s != "PENDING" && s != "RUNNING" && s != "COMPLETING" && s != "CONFIGURING" &&
           s != "SUSPENDED";
  }

  // The job's ranks (its cleggtune processes), by SLURM_PROCID.
  std::vector<pid_t> Ranks(const std::string& job, int ranks) {
    std::vector<pid_t> pids(ranks, -1);
    const std::string mine = "SLURM_CONF=" + conf_.string();
    for (pid_t pid : AllPids()) {
      if (ReadText("/proc/" + std::to_string(pid) + "/comm") != "cleggtune\n") continue;
      const std::vector<std::string> env = Environment(pid);
      if (!Has(env, mine) || !Has(env, "SLURM_JOB_ID=" + job)) continue;
      for (int r = 0; r < ranks; ++r)
        if (Has(env, "SLURM_PROCID=" + std::to_string(r))) pids[r] = pid;
    }
    return pids;
  }

  fs::path dir_, conf_;
};

// summary.json without the timing fields and the process count, and without
// the counters that say how this session got its evaluations (replayed from
// the interrupted job's evaluations.csv or computed now): those are checked
// on their own.
json Comparable(json j) {
  if (j.is_object()) {
    for (const char* k : {"wall_ms", "search_wall_ms", "surrogate_ms", "ranks", "preloaded_evaluations", "replayed",
                          "simulated", "simulated_samples"})
      j.erase(k);
    for (auto& [k, v] : j.items()) v = Comparable(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = Comparable(v);
  }
  return j;
}

TEST_F(SlurmCluster, TheDocumentedSbatchScriptSurvivesScancelAndResubmitsItselfToTheSameFilesAsOneProcess) {
  const fs::path submit = dir_ / "submit";
  // The submission directory looks like the repository (the script runs
  // build/cleggtune on studies/...), but the job writes only here.
  for (const auto& e : fs::directory_iterator(kSource))
    if (e.path().filename() != "build" && e.path().filename() != ".git")
      fs::create_symlink(e.path(), submit / e.path().filename());
  fs::create_symlink(CLEGGTUNE_CLI, submit / "build/cleggtune");
  const std::string script = SbatchScriptFromTheDocs();
  ASSERT_NE(script.find("#SBATCH"), std::string::npos) << "no sbatch script in docs/distributed.md";
  std::ofstream(submit / "tune.sbatch") << script;

  // One process, same study, same options, same results directory name.
  const std::string in_submit = "cd '" + submit.string() + "' && ";
  const Output ref = RunCommand(
      in_submit + "'" + CLEGGTUNE_CLI + "' tune " + kStudy + " --out out --threads 1 " + kTuneArgs + " > /dev/null",
      dir_);
  ASSERT_EQ(ref.code, 0) << ref.err;
  fs::rename(submit / "out", dir_ / "single");
  const long total = DataRows(dir_ / "single/evaluations.csv");
  ASSERT_GT(total, 100);

  // The script's #SBATCH lines ask for 4 nodes of 2 x 8 CPUs: sbatch's own
  // options make it one node with two single-threaded ranks.
  const Output sub =
      RunCommand(in_submit + "CLEGGTUNE_STUDY=" + kStudy + " CLEGGTUNE_OUT=out CLEGGTUNE_TUNE_ARGS='" + kTuneArgs +
                     "' sbatch --parsable --nodes=1 --ntasks-per-node=2 --cpus-per-task=1 tune.sbatch",
                 dir_);
  ASSERT_EQ(sub.code, 0) << sub.err;
  const std::string first = sub.out.substr(0, sub.out.find_first_of(";\n"));
  const fs::path out = submit / "out";
  const fs::path log1 = submit / ("tune-" + first + ".log");

  // Some rows on disk: both ranks are up and evaluating.
  ASSERT_TRUE(WaitFor([&] { return DataRows(out / "evaluations.csv") >= 30 || Finished(first); }))
      << "no evaluations from job " << first << Tail(log1) << Tail(dir_ / "log/slurmd.log");
  ASSERT_FALSE(Finished(first)) << "job " << first << " ended early" << Tail(log1);
  std::vector<pid_t> ranks;
  ASSERT_TRUE(WaitFor([&] {
    ranks = Ranks(first, 2);
    return ranks[0] > 0 && ranks[1] > 0;
  })) << "job "
      << first << "'s two ranks not found";

  // Stop both ranks through Slurm and wait until they are stopped: the study
  // cannot end before the INT arrives, however loaded the machine is.
  ASSERT_EQ(RunCommand("scancel --signal=STOP " + first, dir_).code, 0);
  for (pid_t r : ranks)
    ASSERT_TRUE(WaitFor([&] { return ProcState(r) == 'T'; }, 60)) << "rank " << r << " state " << ProcState(r);
  const long cut = DataRows(out / "evaluations.csv");
  ASSERT_LT(cut, total) << "the study ended before it was stopped";

  // What is under test: Ctrl-C to every rank through Slurm.
  const Output intr = RunCommand("scancel --signal=INT " + first, dir_);
  ASSERT_EQ(intr.code, 0) << intr.err;
  for (pid_t r : ranks) ASSERT_TRUE(WaitFor([&] { return PendingOrRunning(r, SIGINT); }, 60)) << "rank " << r;
  ASSERT_EQ(RunCommand("scancel --signal=CONT " + first, dir_).code, 0);

  // The first job ends with the ranks' 130 and has submitted its successor.
  ASSERT_TRUE(WaitFor([&] { return Finished(first); })) << "job " << first << " still running" << Tail(log1);
  EXPECT_EQ(JobField(first, "ExitCode"), "130:0") << Tail(log1);
  const std::string log = ReadText(log1);
  EXPECT_NE(log.find("interrupted: continue with"), std::string::npos) << log;
  const std::size_t at = log.find("Submitted batch job ");
  ASSERT_NE(at, std::string::npos) << "the script did not resubmit itself" << Tail(log1);
  const std::string second = log.substr(at + 20, log.find('\n', at) - at - 20);
  const fs::path log2 = submit / ("tune-" + second + ".log");

  ASSERT_TRUE(WaitFor([&] { return Finished(second); })) << "job " << second << " did not finish" << Tail(log2);
  EXPECT_EQ(JobField(second, "JobState"), "COMPLETED") << Tail(log2);
  EXPECT_EQ(JobField(second, "ExitCode"), "0:0") << Tail(log2);
  EXPECT_EQ(JobField(second, "NumTasks"), "2") << "the resubmission kept the job's shape";
  EXPECT_EQ(ReadText(log2).find("Submitted batch job"), std::string::npos) << "a finished study resubmitted";
  EXPECT_EQ(RunCommand("squeue -h -o %i", dir_).out, "") << "jobs left in the queue";
  // The jobs wrote their two logs and the results directory, nothing else.
  std::set<std::string> written;
  for (const auto& e : fs::directory_iterator(submit))
    if (!e.is_symlink()) written.insert(e.path().filename().string());
  EXPECT_EQ(written,
            (std::set<std::string>{"build", "out", "tune.sbatch", log1.filename().string(), log2.filename().string()}));

  // The finished study is one process's, byte for byte.
  for (const std::string& f : kTuneFiles) {
    const std::string x = ReadText(dir_ / "single" / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(ReadText(out / f), x) << f << " differs from one process's";
  }
  const json single = json::parse(ReadText(dir_ / "single/summary.json"));
  const json done = json::parse(ReadText(out / "summary.json"));
  EXPECT_EQ(Comparable(done).dump(1), Comparable(single).dump(1));
  EXPECT_EQ(done["ranks"], 2);
  EXPECT_EQ(done["status"], "completed");
  // The second job resumed from what the first left on disk (at least the
  // rows seen before the stop) and computed the rest.
  const long preloaded = done["preloaded_evaluations"].get<long>();
  EXPECT_GE(preloaded, cut);
  EXPECT_LT(preloaded, total);
  long replayed = 0;
  for (std::size_t c = 0; c < done["controllers"].size(); ++c) {
    const json& now = done["controllers"][c];
    replayed += now["replayed"].get<long>();
    EXPECT_EQ(now["replayed"].get<long>() + now["simulated"].get<long>(),
              single["controllers"][c]["simulated"].get<long>())
        << now["controller"];
  }
  EXPECT_EQ(replayed, preloaded);
}

}  // namespace
}  // namespace cleggtune
