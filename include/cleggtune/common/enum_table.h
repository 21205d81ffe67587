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
#include <type_traits>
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

// Whether E has a table (C++17: the header is part of the controller
// runtime, whose public headers stay within C++17).
template <typename E, typename = void>
struct HasEnumTableTrait : std::false_type {};
template <typename E>
struct HasEnumTableTrait<E, std::void_t<decltype(EnumTable<E>::kEntries)>> : std::true_type {};
template <typename E>
inline constexpr bool HasEnumTable = HasEnumTableTrait<E>::value;

template <typename E, std::enable_if_t<HasEnumTable<E>, int> = 0>
const char* ToString(E value) {
  for (const auto& entry : EnumTable<E>::kEntries)
    if (entry.value == value) return entry.name;
  return "?";
}

template <typename E, std::enable_if_t<HasEnumTable<E>, int> = 0>
bool ParseEnum(std::string_view name, E* value) {
  for (const auto& entry : EnumTable<E>::kEntries) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

template <typename E, std::enable_if_t<HasEnumTable<E>, int> = 0>
std::vector<std::string> EnumNames() {
  std::vector<std::string> names;
  for (const auto& entry : EnumTable<E>::kEntries) names.emplace_back(entry.name);
  return names;
}

template <typename E, std::enable_if_t<HasEnumTable<E>, int> = 0>
const char* EnumDoc(E value) {
  for (const auto& entry : EnumTable<E>::kEntries)
    if (entry.value == value) return entry.doc;
  return "";
}

}  // namespace cleggtune
