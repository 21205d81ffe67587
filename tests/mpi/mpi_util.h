// Shared by the tests that run cleggtune (or this test program) under
// mpirun: finding the launcher, its options for this machine, and starting
// a process in the background with its output in files.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/exec/mpi_session.h"

extern char** environ;

namespace cleggtune::testing_util {

// "" when the tests cannot run: no mpirun on the PATH, or a build without MPI.
inline std::string MpiUnavailable() {
  if (!DistributedSession::Available()) return "this build has no MPI (CMake did not find MPI::MPI_CXX)";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) return "mpirun is not on the PATH (apt-get install openmpi-bin)";
  return "";
}

// `mpirun -n K` with what this machine needs: two cores hold three ranks
// only with --oversubscribe, and root may launch only with --allow-run-as-root.
inline std::string Mpirun(int ranks) {
  std::string cmd = "mpirun --oversubscribe -n " + std::to_string(ranks);
  if (geteuid() == 0) cmd += " --allow-run-as-root";
  return cmd;
}

// A process started with /bin/sh -c COMMAND, stdout and stderr into files.
class Background {
 public:
  Background(const std::string& command, const std::filesystem::path& out, const std::filesystem::path& err) {
    const std::string full = "exec " + command + " > '" + out.string() + "' 2> '" + err.string() + "'";
    const char* argv[] = {"/bin/sh", "-c", full.c_str(), nullptr};
    if (posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) pid_ = -1;
  }
  pid_t pid() const { return pid_; }
  // The exit code (-1: killed by a signal), or -2 when it did not end within
  // `seconds` (it is then killed).
  int Wait(double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        return -2;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  pid_t pid_ = -1;
};

// The children of `parent` whose environment says OMPI_COMM_WORLD_RANK=rank.
inline pid_t RankPid(pid_t parent, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...
    const std::size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream env(entry.path() / "environ", std::ios::binary);
    std::string var;
    while (std::getline(env, var, '\0')) {
      if (var == want) return static_cast<pid_t>(std::stol(name));
    }
  }
  return -1;
}

}  // namespace cleggtune::testing_util
