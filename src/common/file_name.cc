#include "cleggtune/common/file_name.h"

namespace cleggtune {

std::string SafeFileName(const std::string& name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    s += ok ? c : '_';
  }
  return s.empty() ? "_" : s;
}

}  // namespace cleggtune
