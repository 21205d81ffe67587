// The reference of every config key, assembled from the declarations
// (`cleggtune keys`; docs/keys.md is its Markdown form).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/schema/schema.h"

namespace cleggtune::cli {

struct KeySection {
  std::string name;   // as given to `cleggtune keys NAME`
  std::string title;
  std::string intro;  // one paragraph
  std::vector<KeyDoc> rows;
  std::string outro;  // e.g. the controller types' default search spaces
};

std::vector<KeySection> KeyReference();
// The head of docs/keys.md.
std::string KeyReferencePreamble();
// " (did you mean 'x'?)" or "".
std::string SuggestionFor(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace cleggtune::cli
