// File names derived from user-given names (controllers, studies).
#pragma once

#include <string>

namespace cleggtune {

// File-name-safe version of a name: letters, digits, '-', '_' and '.' are
// kept, every other byte becomes '_' ("SMC+Clegg" -> "SMC_Clegg"); "" -> "_".
// Two names can map to the same file name (A/B and A_B): studies refuse that.
std::string SafeFileName(const std::string& name);

}  // namespace cleggtune
