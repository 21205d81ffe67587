// One table per enum serves printing, parsing and the list of choices in
// messages and documentation, so the three cannot drift apart.
//
//   enum class IntegratorMethod { kAdams, kBdf, kErk };
//   template <> struct EnumTable<IntegratorMethod> {
//     static constexpr EnumEntry<IntegratorMethod> kEntries[] = {
//         {IntegratorMethod::kAdams, "adams", "CVODE Adams-Moulton"}, ...};
//   };
//
//   ToString(IntegratorMethod::kErk)          -> "erk"
//   ParseEnum("bdf", &method)                 -> true
//   EnumNames<IntegratorMethod>()             -> {"adams", "bdf", "erk"}
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cleggtune {

template <typename E>
struct EnumEntry {
  E value;
  const char* name;
  const char* doc;  // one line, for `cleggtune keys` and the docs
};

// Specialised next to each enum; the primary template has no entries.
template <typename E>
struct EnumTable;

template <typename E>
concept HasEnumTable = requires { EnumTable<E>::kEntries; };

template <HasEnumTable E>
const char* ToString(E value) {
  for (const auto& entry : EnumTable<E>::kEntries)
    if (entry.value == value) return entry.name;
  return "?";
}

template <HasEnumTable E>
bool ParseEnum(std::string_view name, E* value) {
  for (const auto& entry : EnumTable<E>::kEntries) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

template <HasEnumTable E>
std::vector<std::string> EnumNames() {
  std::vector<std::string> names;
  for (const auto& entry : EnumTable<E>::kEntries) names.emplace_back(entry.name);
  return names;
}

template <HasEnumTable E>
const char* EnumDoc(E value) {
  for (const auto& entry : EnumTable<E>::kEntries)
    if (entry.value == value) return entry.doc;
  return "";
}

}  // namespace cleggtune
