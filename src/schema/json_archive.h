// Private: a JSON archive over the key declarations of schema/schema.h, so
// that a struct with a Serialize is written to JSON from that one
// declaration instead of by hand (summary.json's `config`, ...).
//
//   nlohmann::json j = config::ToJson(keys);  // {"loss": "huber", ...}
//
// Each key becomes a member of the object (nlohmann::json keeps its members
// sorted by name, so the order of Visit does not show). Values as in the
// YAML the WriteArchive writes, as JSON: numbers (a NaN or an infinity is
// null), bools, strings, enums by their EnumTable name, lists, nested
// objects. An unset optional is null, or its spec's null_name ("auto",
// "equation_error"); an unset optional block is the block with its defaults
// (JSON has no "absent block": `fixed: {}` is what the reader takes an
// absent `fixed:` to mean). OmitDefault keys are left out when they hold
// their default, except blocks. Check rules are not evaluated (the struct
// was checked when it was read).
#pragma once

#include <cmath>
#include <functional>
#include <initializer_list>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/schema/schema.h"
#include "schema/archives.h"

namespace cleggtune::config {

class JsonArchive {
 public:
  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    if (spec.omit_default && !IsOptionalStruct<T>::value && IsDefaultValue(*value)) return;
    json_[name] = Value(*value, spec);
  }
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}

  const nlohmann::json& json() const { return json_; }

  template <typename T>
  static nlohmann::json Value(const T& value, const KeySpec& spec) {
    if constexpr (IsOptionalStruct<T>::value) {
      return Value(value.value_or(typename T::value_type{}), spec);
    } else if constexpr (IsStdOptional<T>::value) {
      if (value) return Value(*value, spec);
      return spec.null_name.empty() ? nlohmann::json(nullptr) : nlohmann::json(spec.null_name);
    } else if constexpr (std::is_same_v<T, bool> || std::is_integral_v<T> || std::is_same_v<T, std::string>) {
      return nlohmann::json(value);
    } else if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
    } else if constexpr (HasEnumTable<T>) {
      return nlohmann::json(ToString(value));
    } else if constexpr (HasShortForm<T>) {
      T copy = value;
      if (copy.IsShortForm()) return Value(*copy.ShortForm(), spec);
      JsonArchive inner;
      copy.Serialize(&inner);
      return inner.json_.is_null() ? nlohmann::json::object() : inner.json_;
    } else if constexpr (Serializable<T>) {
      T copy = value;  // (Serialize is not const: the readers write through it)
      JsonArchive inner;
      copy.Serialize(&inner);
      return inner.json_.is_null() ? nlohmann::json::object() : inner.json_;
    } else if constexpr (FixedLength<T>() > 0 || IsStdVector<T>::value) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& item : value) list.push_back(Value(item, spec));
      return list;
    } else {
      static_assert(sizeof(T) == 0, "JsonArchive: unsupported key type");
    }
  }

 private:
  nlohmann::json json_;
};

// The keys of `value` as one JSON object.
template <Serializable T>
nlohmann::json ToJson(const T& value) {
  return JsonArchive::Value(value, KeySpec{});
}

}  // namespace cleggtune::config
