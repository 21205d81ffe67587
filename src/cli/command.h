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

#include <cmath>
#include <cstdlib>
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

// Option checks shared by the subcommands: `--out ""` is an error (it once
// did nothing, silently), and a number must be finite (`--seconds nan` was
// accepted and ignored).
inline const CLI::Validator& NonEmptyPath() {
  static const CLI::Validator v(
      [](std::string& value) -> std::string {
        return value.empty() ? std::string("must not be empty (give a path)") : std::string();
      },
      "PATH");
  return v;
}
inline const CLI::Validator& FinitePositive() {
  static const CLI::Validator v(
      [](std::string& value) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || !std::isfinite(x) || !(x > 0))
          return "must be a finite number > 0, got '" + value + "'";
        return std::string();
      },
      "POSITIVE");
  return v;
}

// Progress lines on stderr that overwrite themselves on a terminal.
void PrintProgress(const std::string& line);
void EndProgress();

}  // namespace cleggtune::cli

#define CLEGGTUNE_REGISTER_COMMAND(name, setup) \
  static ::cleggtune::cli::CommandRegistrar cleggtune_register_##name(#name, setup)
