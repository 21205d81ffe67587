// Whether a value read from a file may be a controller key's value: the
// check pick (front rows) and sensitivity (gain steps) make before
// ControllerConfig::Set, which itself does not check.
#pragma once

#include <string>
#include <string_view>

#include "cleggtune/control/controller.h"

namespace cleggtune {

// Whether `key` of `c`'s type may take `value` by the type's spec: a key of
// the type, a finite number in the key's range, whole for an integer key.
// Otherwise false and the reason in `why` ("kD must be > 0, got -5").
// The rules between keys are ControllerConfig::IsValid's business.
bool AcceptsGainValue(const ControllerConfig& c, std::string_view key, double value, std::string* why);

}  // namespace cleggtune
