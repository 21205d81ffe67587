// Private to report/: the script of the explorable front (front_explorer.h).
#pragma once

namespace cleggtune::internal {

// Plain JavaScript (no library, no network): draws the fragment it sits in
// from the JSON element "<id>-data" as soon as it is parsed.
extern const char* const kExplorerScript;

}  // namespace cleggtune::internal
