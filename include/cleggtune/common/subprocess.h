// Child processes (gnuplot), run so that Ctrl-C reaches them and us. A
// terminal's Ctrl-C signals its foreground process group; the child is
// started in ours (posix_spawnp, no shell), with SIGINT, SIGTERM and SIGQUIT
// at their default dispositions, so that it ends with us, while our handler
// sets the cancellation flag (std::system, which the figures used before,
// ignores SIGINT and SIGQUIT in the caller while the child runs: a Ctrl-C
// was lost). Waiting polls the flag: a Ctrl-C, or a SIGTERM sent to us
// alone, stops a child that would not end by itself.
#pragma once

#include <string>
#include <vector>

namespace cleggtune {

struct ChildOptions {
  // stdout and stderr of the child go to this file (created or truncated);
  // empty: to /dev/null. Ignored when `captured` is set.
  std::string output_path;
  // When set, the child's stdout is read into it (stderr goes to /dev/null).
  std::string* captured = nullptr;
};

struct ChildResult {
  bool exited = false;  // ended by exit(): exit_code is its code
  int exit_code = -1;
  int signal = 0;       // ended by this signal (not SIGINT/SIGTERM/SIGQUIT: those throw)
};

// The full path of the first executable file `name` on PATH (the directories
// of $PATH in order, as execvp searches them), or "" when there is none. A
// name with a '/' is checked as given. Runs no shell and no child.
std::string FindExecutable(const std::string& name);

// Runs argv (argv[0] searched on PATH), stdin from /dev/null, to its end.
// Throws Cancelled (common/cancellation.h) when the flag is set before it
// starts or while it runs (the child is then sent SIGTERM and reaped first),
// or when it died of SIGINT, SIGTERM or SIGQUIT (the flag is then set, so
// that the rest of the workflow stops too). Throws std::runtime_error naming
// argv[0] when it cannot be started (not found: errno ENOENT). The child is
// always reaped before this returns or throws: none is left behind.
ChildResult RunChild(const std::vector<std::string>& argv, const ChildOptions& options = {});

}  // namespace cleggtune
