// Typo suggestions for names the user wrote (config keys, CLI options and
// commands, CSV headers): one rule, used by every reader and by the CLI.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace cleggtune {

// Levenshtein distance, ignoring case (so `kd` is 0 away from `kD`).
std::size_t EditDistance(const std::string& a, const std::string& b);
// The candidate closest to `word` when it is close enough to be a likely
// typo (distance <= max(1, length / 3)); nullopt otherwise.
std::optional<std::string> ClosestMatch(const std::string& word,
                                        const std::vector<std::string>& candidates);
// " (did you mean 'x'?)" or "".
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace cleggtune
