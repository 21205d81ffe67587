// Subcommand registry of the `cleggtune` binary. Each src/cli/*_command.cc
// registers itself at static-initialisation time, so adding a capability
// adds a file and touches no shared code:
//
//   namespace { int RunFoo(const FooArgs&); ... }
//   CLEGGTUNE_REGISTER_COMMAND(foo, [](CLI::App& app) -> cleggtune::cli::Action { ... });
//
// The setup function adds a subcommand to `app` (with its options bound to
// state it owns) and returns the action to run when that subcommand is chosen.
// Actions return the exit code; they may throw cleggtune::ConfigError or
// std::invalid_argument for bad user input (main() prints it and exits 2).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cleggtune::cli {

using Action = std::function<int()>;
using Setup = std::function<Action(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  Setup setup;
};

std::vector<CommandEntry>& CommandRegistry();

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, Setup setup) {
    CommandRegistry().push_back({name, std::move(setup)});
  }
};

// Progress lines on stderr that overwrite themselves on a terminal.
void PrintProgress(const std::string& line);
void EndProgress();

}  // namespace cleggtune::cli

#define CLEGGTUNE_REGISTER_COMMAND(name, setup) \
  static ::cleggtune::cli::CommandRegistrar cleggtune_register_##name(#name, setup)
