#include "cleggtune/model/parameters.h"

#include <cmath>
#include <sstream>

namespace cleggtune {

const char* ToString(PlatformMode mode) {
  switch (mode) {
    case PlatformMode::kDynamic: return "dynamic";
    case PlatformMode::kKinematic: return "kinematic";
    case PlatformMode::kCompensated: return "compensated";
  }
  return "?";
}

bool ParsePlatformMode(const std::string& name, PlatformMode* mode) {
  if (name == "dynamic") *mode = PlatformMode::kDynamic;
  else if (name == "kinematic") *mode = PlatformMode::kKinematic;
  else if (name == "compensated") *mode = PlatformMode::kCompensated;
  else return false;
  return true;
}

bool ManipulatorParameters::IsValid(std::string* error) const {
  std::ostringstream why;
  const std::pair<const char*, double> lengths[] = {
      {"l1", l1}, {"l2", l2}, {"l3", l3}, {"lm", lm}, {"a", a}, {"b", b}};
  for (const auto& [name, value] : lengths) {
    if (!std::isfinite(value)) why << "plant." << name << " = " << value << " is not finite; ";
  }
  if (!(l2 > 0)) why << "plant.l2 = " << l2 << " must be > 0; ";
  if (!(l3 > 0)) why << "plant.l3 = " << l3 << " must be > 0; ";
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(B[i])) why << "plant.B[" << i << "] = " << B[i] << " is not finite; ";
  }
  // B1 and B2 are the inertia-like terms that divide eq. 9.
  if (!(B[0] > 0)) why << "plant.B[0] (B1) = " << B[0] << " must be > 0; ";
  if (!(B[1] > 0)) why << "plant.B[1] (B2) = " << B[1] << " must be > 0; ";
  if (!(velocity_loop_gain > 0) || !std::isfinite(velocity_loop_gain))
    why << "plant.velocity_loop_gain = " << velocity_loop_gain << " must be > 0; ";
  std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}

}  // namespace cleggtune
