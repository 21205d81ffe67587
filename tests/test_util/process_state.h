// What /proc says of a process, for the tests that freeze processes (SIGSTOP)
// and signal them at a point of their work that is observable, not timed.
#pragma once

#include <sys/types.h>

#include <fstream>
#include <string>

namespace cleggtune::testing_util {

// /proc/PID/stat's state letter ('R', 'S', 'T', 'Z', ...), 0 when PID is gone.
inline char ProcState(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return 0;
  const std::size_t close = line.rfind(')');
  return close == std::string::npos || close + 2 >= line.size() ? 0 : line[close + 2];
}

// Whether `signal` is pending for PID (thread or process-wide), or PID is no
// longer stopped (someone sent it SIGCONT) or gone.
inline bool PendingOrRunning(pid_t pid, int signal) {
  if (ProcState(pid) != 'T') return true;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  const unsigned long long bit = 1ULL << (signal - 1);
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("SigPnd:", 0) == 0 || line.rfind("ShdPnd:", 0) == 0) {
      if (std::stoull(line.substr(7), nullptr, 16) & bit) return true;
    }
  }
  return false;
}

}  // namespace cleggtune::testing_util
