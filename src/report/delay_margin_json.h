// Private (report/): the "delay_margin" object of simulate --delay-margin,
// pick and tables.json (docs/json.md), spelt once.
#pragma once

#include <nlohmann/json.hpp>

#include "cleggtune/analysis/delay_margin.h"

namespace cleggtune {

nlohmann::json DelayMarginJson(const DelayMargin& margin);

}  // namespace cleggtune
