// Private: reading back the files of a results directory (pick, compare).
//
// A results directory is cleggtune's own output, but it can be edited or
// planted: every file is opened inside it (a symbolic link that leads out
// of it is refused: study.yaml -> /etc/shadow prints nothing of the
// target), has a size cap, is read with the CSV line and cell caps, and a
// value of the wrong type in summary.json is a ConfigError naming the file
// and the key (never a bare nlohmann exception).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "cleggtune/common/csv.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/recipe.h"

namespace cleggtune::tuning {

// A summary.json is a few MB at most.
inline constexpr std::uintmax_t kMaxResultsJsonBytes = 256u << 20;

// DIR/name as a CSV table (kMaxResultsCsvBytes, the CSV caps).
CsvTable ReadResultsCsv(const std::string& dir, const std::string& name, const std::string& kind);

// DIR/study.yaml: the resolved study `tune` wrote. It names no other file
// (a `scenario:` or a plant include there is refused), so that nothing
// outside the directory is read on its behalf.
StudyConfig LoadResultsStudy(const std::string& dir);

// DIR/recipe.yaml: resolved too (an `include:` there is refused).
TuningRecipe LoadResultsRecipe(const std::string& dir);

// DIR/name parsed as JSON; a parse error is a ConfigError with the file.
nlohmann::json ReadResultsJson(const std::string& dir, const std::string& name);

// `value` (the member `key` of `file`, e.g. "robust.samples") as a string, a
// finite number or an int; ConfigError(file, 0, key, "expected ..., got ...")
// otherwise.
std::string JsonString(const nlohmann::json& value, const std::string& file, const std::string& key);
double JsonNumber(const nlohmann::json& value, const std::string& file, const std::string& key);
int JsonInt(const nlohmann::json& value, const std::string& file, const std::string& key);
// The member `key` of the object `object`, or nullptr when absent; `object`
// must be an object (ConfigError naming `where` otherwise).
const nlohmann::json* JsonMember(const nlohmann::json& object, const std::string& key, const std::string& file,
                                 const std::string& where);

// Two distinct metric names (`objectives: [IAE, TVu]`); ConfigError(file,
// line, key) for a list of another length, an unknown or repeated name.
std::array<std::string, 2> CheckObjectives(const std::vector<std::string>& names, const std::string& file, int line,
                                           const std::string& key);

}  // namespace cleggtune::tuning
