// The one binary. Parses the command line, runs the chosen subcommand, and is
// the only place that turns errors into exit codes: bad user input -> 2.
// Under an MPI launcher (docs/distributed.md) every rank runs this; `tune`
// and `reproduce` spread their work over the ranks, every other command runs
// on rank 0 alone, and all ranks exit with rank 0's code.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <signal.h>
#include <unistd.h>

#include <new>
#include <set>
#include <string>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/exec/mpi_session.h"
#include "cleggtune/exec/task_executor.h"
#include "cleggtune/common/versions.h"
#include "cli/command.h"
#include "cli/suggest.h"

namespace cleggtune::cli {
namespace {

volatile sig_atomic_t g_signal = 0;

// The first Ctrl-C (or SIGTERM) asks every long loop to stop: the command
// ends within about a second with exit code 130 (143), leaving no half
// written file under a final name. A second one ends the process at once.
extern "C" void OnStopSignal(int signal) {
  if (g_signal != 0) _exit(128 + signal);
  g_signal = signal;
  cleggtune::RequestCancellation();
}

void InstallStopHandlers() {
  struct sigaction action = {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// "cleggtune 0.1.0" and, on the next line, what it was built with.
std::string VersionText() {
  const auto versions = cleggtune::ComponentVersions();
  std::string text = versions.front().first + " " + versions.front().second + "\nbuilt with";
  for (std::size_t i = 1; i < versions.size(); ++i)
    text += (i > 1 ? ", " : " ") + versions[i].first + " " + versions[i].second;
  return text + ", CLI11 " CLI11_VERSION;
}

int CancelledExitCode() { return 128 + (g_signal != 0 ? static_cast<int>(g_signal) : SIGINT); }

// The commands whose work the ranks of an MPI run share.
const std::set<std::string> kDistributedCommands = {"tune", "reproduce"};

int RunMain(int argc, char** argv, cleggtune::DistributedSession* session, std::string* error);

}  // namespace

std::vector<CommandEntry>& CommandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

void PrintProgress(const std::string& line) {
  if (isatty(STDERR_FILENO)) {
    std::cerr << "\r\033[K" << line << std::flush;
  } else {
    std::cerr << line << "\n";
  }
}

void EndProgress() {
  if (isatty(STDERR_FILENO)) std::cerr << "\n";
}

}  // namespace cleggtune::cli

int main(int argc, char** argv) {
  std::unique_ptr<cleggtune::DistributedSession> session;
  try {
    session = cleggtune::DistributedSession::Start(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << "error: cannot start MPI: " << e.what() << "\n";
    return 1;
  }
  std::string error;
  int code = cleggtune::cli::RunMain(argc, argv, session.get(), &error);
  cleggtune::SetProcessExecutor(nullptr);
  if (session) code = session->Finish(code, error);
  return code;
}

namespace cleggtune::cli {
namespace {

int RunMain(int argc, char** argv, cleggtune::DistributedSession* session, std::string* error) {
  CLI::App app{"cleggtune: sliding-mode control with a Clegg integrator for mobile manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", VersionText());

  auto& registry = CommandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, Action>> actions;
  for (auto& entry : registry) {
    const std::size_t before = app.get_subcommands({}).size();
    Action action = entry.setup(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) actions.emplace_back(subs.back(), std::move(action));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A misspelt command or option: say what it most likely was.
    if (dynamic_cast<const CLI::ExtrasError*>(&e) || dynamic_cast<const CLI::RequiredError*>(&e)) {
      if (const std::string message = UnknownWordMessage(app, argc, argv); !message.empty()) {
        std::cerr << "error: " << message << "\n";
        return 2;
      }
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  InstallStopHandlers();
  try {
    for (auto& [sub, action] : actions) {
      if (sub->parsed()) {
        if (session && session->ranks() > 1) {
          if (kDistributedCommands.count(sub->get_name())) {
            cleggtune::SetProcessExecutor(&session->executor());
          } else if (session->rank() != 0) {
            return 0;  // rank 0 runs it; this rank waits for its exit code
          } else {
            std::cerr << "note: `" << sub->get_name() << "` runs on rank 0 alone (only tune and reproduce use "
                      << "the " << session->ranks() << " ranks)\n";
          }
        }
        const int code = action();
        // A command that finished its work although Ctrl-C came (after its
        // last check, just before its commit) still says so.
        if (code == 0 && cleggtune::CancellationRequested()) {
          EndProgress();
          std::cerr << "interrupted: after the command had finished (its results are whole)\n";
          *error = "interrupted";
          return CancelledExitCode();
        }
        return code;
      }
    }
    std::cerr << "error: no subcommand\n";
    return 2;
  } catch (const cleggtune::Cancelled&) {
    EndProgress();
    std::cerr << "interrupted: stopped before writing results; nothing was replaced\n";
    *error = "interrupted";
    return CancelledExitCode();
  } catch (const std::bad_alloc&) {
    EndProgress();
    std::cerr << "error: out of memory (std::bad_alloc); the study asks for more memory than this "
                 "machine has: reduce its duration, sample count or log sizes\n";
    *error = "out of memory";
    return 1;
  } catch (const cleggtune::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    *error = e.what();
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    *error = e.what();
    return 2;
  } catch (const cleggtune::RootEnded& e) {
    return e.exit_code();  // another rank: rank 0 has ended the run
  } catch (const cleggtune::RankLost& e) {
    // Not an interruption even if the launcher's SIGTERM came with it.
    EndProgress();
    std::cerr << "error: " << e.what() << "; the run ended (what was on disk is kept: continue with --resume)\n";
    *error = e.what();
    return 1;
  } catch (const std::exception& e) {
    *error = e.what();
    if (cleggtune::CancellationRequested()) {
      EndProgress();
      std::cerr << "interrupted: " << e.what() << "\n";
      return CancelledExitCode();
    }
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace
}  // namespace cleggtune::cli
