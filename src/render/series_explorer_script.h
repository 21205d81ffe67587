// Private to render/: the script of the explorable time series
// (series_explorer.h).
#pragma once

#include <string>

namespace cleggtune::internal {

// Plain JavaScript (no library, no network): draws the fragment it sits in
// from the JSON element "<id>-data" as soon as it is parsed.
const std::string& SeriesScript();

}  // namespace cleggtune::internal
