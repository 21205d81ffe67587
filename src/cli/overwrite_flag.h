// --overwrite, the same flag on every command that writes a results
// directory: a directory holds the set of one kind of workflow (its manifest
// names the command that wrote it), and another command's run over it is
// refused (exit 2) unless --overwrite is given, which says here what it
// discards (OutputDirectory::OverwriteNote).
#pragma once

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cleggtune/common/output_directory.h"
#include "cli/command.h"

namespace cleggtune::cli {

inline constexpr const char* kOverwriteHelp =
    "Replace the results in the output directory even when another command wrote them (its files are "
    "replaced or removed; without this flag that is refused with exit code 2)";

inline CLI::Option* AddOverwriteFlag(CLI::App* sub, bool* overwrite, const std::string& more = "") {
  return sub->add_flag("--overwrite", *overwrite, std::string(kOverwriteHelp) + more);
}

// On stderr, before the run: what --overwrite will discard in `dir`.
inline void NoteOverwrite(bool overwrite, const std::string& dir, const std::string& command) {
  if (!overwrite) return;
  const std::string note = OutputDirectory::OverwriteNote(dir, command);
  if (!note.empty()) {
    EndProgress();
    std::cerr << "note: " << note << "\n";
  }
}

}  // namespace cleggtune::cli
