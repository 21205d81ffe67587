// Progress lines of the long commands on stderr, with the rate and time left
// of common/progress.h. On a terminal a line overwrites the previous one (at
// most ~5 a second); otherwise (a log file, CI) each is a plain line, at most
// one a second, so that a long run does not flood the log.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "cli/command.h"

namespace cleggtune::cli {

class ProgressPrinter {
 public:
  ProgressPrinter()
      : start_(std::chrono::steady_clock::now()), interval_(isatty(STDERR_FILENO) ? 0.2 : 1.0) {}

  // Seconds since construction: the clock of the ProgressMeters.
  double Now() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Draws `line` unless one was drawn less than the interval ago; `force`
  // (the last line of a phase) always draws.
  void Print(const std::string& line, bool force = false) {
    if (StopsAt(line)) {
      // The test hook below: the line is shown, then the process stops.
      last_ = Now();
      pending_.clear();
      PrintProgress(line);
      ::raise(SIGSTOP);
      return;
    }
    const double t = Now();
    if (!force && last_ >= 0 && t - last_ < interval_) {
      pending_ = line;
      return;
    }
    last_ = t;
    pending_.clear();
    PrintProgress(line);
  }
  // Draws the last line that the interval held back, if any: the final
  // state of a phase is always shown.
  void Flush() {
    if (pending_.empty()) return;
    last_ = Now();
    PrintProgress(pending_);
    pending_.clear();
  }

 private:
  // A hook for the tests of interruptions: with CLEGGTUNE_STOP_ON_PROGRESS=TEXT
  // in the environment, the first progress line that contains TEXT is drawn
  // and the process then stops itself (SIGSTOP), so that a test can send its
  // signal at exactly that point of the work and let it go on (SIGCONT),
  // however loaded the machine. Unset (always, outside tests): no effect.
  static bool StopsAt(const std::string& line) {
    static const char* const text = std::getenv("CLEGGTUNE_STOP_ON_PROGRESS");
    static bool stopped = false;
    if (text == nullptr || *text == '\0' || stopped || line.find(text) == std::string::npos) return false;
    stopped = true;
    return true;
  }

  std::string pending_;
  std::chrono::steady_clock::time_point start_;
  double interval_;
  double last_ = -1.0;
};

}  // namespace cleggtune::cli
