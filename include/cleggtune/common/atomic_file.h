// Atomic writes: the content goes to a temporary file in the same directory,
// is flushed, and is renamed over the target, so a crash never leaves a half
// written file that looks whole.
#pragma once

#include <string>

namespace cleggtune {

// Throws std::runtime_error with the path and errno text on failure; the
// target is then untouched.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Creates a directory and its parents (no error if it exists).
void EnsureDirectory(const std::string& path);

}  // namespace cleggtune
