// Shell completion generated from the command line parser itself, so that
// it lists exactly the commands and options this binary has: a new option
// is completed as soon as it is added, and no hand-written list can drift.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace cleggtune::cli {

// A bash completion script for `app` (the root: its subcommands and each
// one's options). Completes the command, then per command its options,
// the choices of options and positionals that have a fixed set ("{a,b}"
// in CLI11's type name), nothing for numbers, and file names otherwise.
std::string BashCompletionScript(CLI::App& app, const std::string& program = "cleggtune");

}  // namespace cleggtune::cli
