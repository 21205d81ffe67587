// Private: the identify study's keys as JSON, from their one declaration
// (ident/identify_study_keys.cc), for summary.json's `config`.
#pragma once

#include <nlohmann/json.hpp>

#include "cleggtune/ident/ident_study.h"

namespace cleggtune::internal {

// {"name", "logs": [{"path" (absolute), the keys of the log's kind,
// "window"}], "identification": {...every key...}}.
nlohmann::json IdentifyConfigJson(const IdentifyStudy& study);

}  // namespace cleggtune::internal
