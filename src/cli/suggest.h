// What a mistyped command line most likely meant: `cleggtune simualte`
// -> "unknown command 'simualte' (did you mean 'simulate'?)", `cleggtune
// simulate --jsn` -> "unknown option '--jsn' for 'simulate' (did you mean
// '--json'?)". The edit distance is the config reader's (schema/yaml_reader.h),
// so the CLI and the YAML files suggest alike.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace cleggtune::cli {

// The message for the first unknown command or option of argv (one line,
// without "error: "), or "" when every word is known (then CLI11's own
// message stands: a missing value, a failed check, ...).
std::string UnknownWordMessage(CLI::App& app, int argc, const char* const* argv);

}  // namespace cleggtune::cli
