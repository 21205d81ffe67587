// The checks of names that study files give and that reach file names,
// CSV cells and terminal output: one place, used by every study reader.
#pragma once

#include <string>

namespace cleggtune {

// Why `name` cannot name a study's results (results/<name>/), "" when it
// can: it must be one path component (not empty, ".", "..", no '/' or
// '\\') without control characters. The check of every study file's
// `name:` (simulate, tune, identify, excite).
std::string StudyNameProblem(const std::string& name);
// Why a controller name (or another name that reaches file names, CSV cells
// and terminal output) cannot be used: a control character (NUL, newline).
std::string PrintableNameProblem(const std::string& name);

}  // namespace cleggtune
