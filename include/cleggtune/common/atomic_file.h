// Atomic writes: the content goes to a temporary file in the same directory,
// is flushed, and is renamed over the target, so a crash never leaves a half
// written file that looks whole.
//
// Every output of cleggtune is written through WriteFileAtomic (or, for the
// evaluations appended while a study runs, opened with OpenForAppend), and
// both call CheckReplaceable first: cleggtune only ever replaces a regular
// file (or creates an absent one). A device, FIFO, socket, directory or
// symbolic link under a name we write is refused, so `--out /dev/null` or a
// symlink planted as `summary.json` can never destroy anything.
#pragma once

#include <cstdio>
#include <string>

#include "cleggtune/common/config_error.h"

namespace cleggtune {

// An output that cleggtune refuses to write (exit code 2, like bad input).
class UnsafeOutputError : public ConfigError {
 public:
  UnsafeOutputError(const std::string& path, const std::string& why);
};

// Throws UnsafeOutputError unless `path` is absent or a regular file (a
// symbolic link is refused whatever it points to: it is not followed).
void CheckReplaceable(const std::string& path);

// Throws UnsafeOutputError for a target that CheckReplaceable refuses,
// std::runtime_error with the path and errno text for I/O failures; the
// target is then untouched.
void WriteFileAtomic(const std::string& path, const std::string& content);

// The same for the entry `name` (one path component, no '/') of the directory
// open as `dir_fd`: nothing above it is resolved again, and a link under
// `name` is refused, never followed. `shown_path` names the target in errors.
void WriteFileAtomicAt(int dir_fd, const std::string& name, const std::string& content,
                       const std::string& shown_path);

// Opens `path` for appending (created if absent) after CheckReplaceable,
// without following a symbolic link (O_NOFOLLOW). The caller fcloses.
std::FILE* OpenForAppend(const std::string& path);

// Creates a directory and its parents (no error if it exists). Throws
// UnsafeOutputError when the path exists and is not a directory (a symbolic
// link to a directory is accepted: results are often linked to a bigger disk).
void EnsureDirectory(const std::string& path);

// True for the temporary names WriteFileAtomic uses (".<target>.tmp.<pid>.<n>"),
// with the writer's pid in *pid.
bool IsAtomicTemporaryName(const std::string& file_name, long* pid);

}  // namespace cleggtune
