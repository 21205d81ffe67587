// The one binary. Parses the command line, runs the chosen subcommand, and is
// the only place that turns errors into exit codes: bad user input -> 2.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <unistd.h>

#include "cleggtune/common/config_error.h"
#include "cli/command.h"

namespace cleggtune::cli {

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
  using namespace cleggtune::cli;
  CLI::App app{"cleggtune: sliding-mode control with a Clegg integrator for mobile manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("cleggtune ") + CLEGGTUNE_VERSION);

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
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    for (auto& [sub, action] : actions) {
      if (sub->parsed()) return action();
    }
    std::cerr << "error: no subcommand\n";
    return 2;
  } catch (const cleggtune::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
