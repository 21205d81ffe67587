#include "cleggtune/control/gain_value.h"

#include <cmath>
#include <sstream>
#include <variant>

namespace cleggtune {

bool AcceptsGainValue(const ControllerConfig& c, std::string_view key, double value, std::string* why) {
  const auto fail = [&](const std::string& reason) {
    if (why) *why = std::string(key) + " " + reason;
    return false;
  };
  const ControllerTypeInfo* t = FindControllerType(c.type);
  const ControllerKey* k = t ? t->FindKey(key) : nullptr;
  if (!k) return fail("is not a key of type " + c.type);
  std::ostringstream shown;
  shown.precision(17);
  shown << value;
  if (!std::isfinite(value)) return fail("must be a finite number, got " + shown.str());
  if (!k->spec.range.Contains(value)) return fail("must be " + k->spec.range.Describe() + ", got " + shown.str());
  if (std::holds_alternative<int ControllerConfig::*>(k->member) &&
      (value != std::floor(value) || std::fabs(value) > 2147483647.0))
    return fail("must be a whole number (an integer key), got " + shown.str());
  return true;
}

}  // namespace cleggtune
