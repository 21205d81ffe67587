// The archives that walk a struct's one key declaration (schema/schema.h):
//
//   NameArchive      the key names of one map (for unknown-key checks)
//   ReadArchive      strict YAML reading into the struct (ConfigError with
//                    file:line, the dotted key, what was found and allowed)
//   WriteArchive     YAML text that ReadArchive reads back (every key written)
//   ValidateArchive  range and rule checks of a struct built in code (IsValid)
//   DocArchive       one KeyDoc row per key (cleggtune keys, docs)
//   JsonArchive      the keys as one JSON object (schema/json_archive.h)
//
// Private to the library (yaml-cpp stays out of public headers). A struct's
// Serialize is declared in its public header and defined in its .cc, which
// includes this file and schema/json_archive.h and instantiates it for every
// archive:
//
//   template <typename Archive>
//   void SimulationOptions::Serialize(Archive* a) { a->Visit(...); ... }
//   CLEGGTUNE_SERIALIZE(SimulationOptions)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/enum_table.h"
#include "cleggtune/schema/schema.h"
#include "schema/yaml_reader.h"

namespace cleggtune::config {

class NameArchive;
class DiscriminatorArchive;
class ReadArchive;
class WriteArchive;
class FlowArchive;
class ValidateArchive;
class DocArchive;
class JsonArchive;  // schema/json_archive.h

template <typename T>
struct IsStdVector : std::false_type {};
template <typename T, typename A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};

template <typename T>
struct IsStdOptional : std::false_type {};
template <typename T>
struct IsStdOptional<std::optional<T>> : std::true_type {};

template <typename T>
struct IsStdArrayOfDouble : std::false_type {};
template <std::size_t N>
struct IsStdArrayOfDouble<std::array<double, N>> : std::true_type {};

template <typename T>
struct IsEigenVector : std::false_type {};
template <int N>
struct IsEigenVector<Eigen::Matrix<double, N, 1>> : std::true_type {};

template <typename T>
concept Serializable = requires(T t, NameArchive* a) { t.Serialize(a); };

// A map key that also takes a shorter form that is not a map (a list, or
// null): `limits: [..5]` or `limits: {wheel_speed: ..}`. The struct names
// the member the short form reads into, and says when it is written that way
// (what it holds beyond the short form is unset):
//   std::optional<Input>* ShortForm();
//   bool IsShortForm() const;
template <typename T>
concept HasShortForm = Serializable<T> && requires(T t, const T c) {
  t.ShortForm();
  { c.IsShortForm() } -> std::convertible_to<bool>;
};

// std::vector of enums with an EnumTable (a list of choices).
template <typename T>
struct IsVectorOfEnums : std::false_type {};
template <typename T, typename A>
struct IsVectorOfEnums<std::vector<T, A>> : std::bool_constant<HasEnumTable<T>> {};

// std::vector of structs with a Serialize (a list of maps).
template <typename T>
struct IsVectorOfStructs : std::false_type {};
template <typename T, typename A>
struct IsVectorOfStructs<std::vector<T, A>> : std::bool_constant<Serializable<T>> {};

// std::optional of a struct with a Serialize (an optional block).
template <typename T>
struct IsOptionalStruct : std::false_type {};
template <typename T>
struct IsOptionalStruct<std::optional<T>> : std::bool_constant<Serializable<T>> {};

template <typename T>
constexpr std::size_t FixedLength() {
  if constexpr (IsStdArrayOfDouble<T>::value) return std::tuple_size<T>::value;
  else if constexpr (IsEigenVector<T>::value) return static_cast<std::size_t>(T::RowsAtCompileTime);
  else return 0;
}

// std::vector of fixed-length number lists (rows: `points: [[0, 1, 2, 3], ...]`).
template <typename T>
struct IsVectorOfRows : std::false_type {};
template <typename T, typename A>
struct IsVectorOfRows<std::vector<T, A>> : std::bool_constant<(FixedLength<T>() > 0)> {};

// "number", "list of 6 numbers", ... for messages and docs.
template <typename T>
std::string TypeName(const KeySpec& spec) {
  if constexpr (IsStdOptional<T>::value) {
    return TypeName<typename T::value_type>(spec) + " or null";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "bool";
  } else if constexpr (std::is_same_v<T, double>) {
    return "number";
  } else if constexpr (std::is_integral_v<T>) {
    return "integer";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return spec.choices.empty() ? "string" : "choice";
  } else if constexpr (HasEnumTable<T>) {
    return "choice";
  } else if constexpr (FixedLength<T>() > 0) {
    return "list of " + std::to_string(FixedLength<T>()) + " numbers";
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return spec.length ? "list of " + std::to_string(spec.length) + " numbers" : "list of numbers";
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return "list of strings";
  } else if constexpr (IsVectorOfEnums<T>::value) {
    return "list of choices";
  } else if constexpr (IsVectorOfRows<T>::value) {
    return "list of lists of " + std::to_string(FixedLength<typename T::value_type>()) + " numbers";
  } else if constexpr (IsStdVector<T>::value) {
    return "list of maps";
  } else if constexpr (HasShortForm<T>) {
    return TypeName<std::remove_pointer_t<decltype(std::declval<T&>().ShortForm())>>(spec) + ", or a map";
  } else {
    return "map";
  }
}

// ---------------------------------------------------------------------------
class NameArchive {
 public:
  template <typename T>
  void Visit(const char* name, T*, const KeySpec& = {}) {
    names.emplace_back(name);
  }
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}
  std::vector<std::string> names;
};

template <Serializable T>
std::vector<std::string> KeyNames(T& value) {
  NameArchive names;
  value.Serialize(&names);
  return names.names;
}

// ---------------------------------------------------------------------------
// Reads the one key that decides the others (ReadArchive::ReadStruct).
class DiscriminatorArchive {
 public:
  DiscriminatorArchive(const yaml::ConfigNode& map, const void* target) : map_(map), target_(target) {}
  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {});
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}

 private:
  yaml::ConfigNode map_;
  const void* target_;
};

// ---------------------------------------------------------------------------
class ReadArchive {
 public:
  explicit ReadArchive(const yaml::ConfigNode& map) : map_(map) {}
  const yaml::ConfigNode& node() const { return map_; }

  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    const yaml::ConfigNode child = map_[name];
    if (!child.IsPresent()) {
      if (spec.required) map_.Fail(std::string("missing key '") + name + "'");
      return;
    }
    ReadValue(child, value, spec);
  }

  // A rule between keys: a non-empty message is reported at the first of
  // `keys` written in this file (else the first present, else the map).
  void Check(std::initializer_list<const char*> keys, const std::function<std::string()>& rule) {
    const std::string message = rule();
    if (message.empty()) return;
    const char* chosen = nullptr;
    for (const char* key : keys) {
      const yaml::ConfigNode n = At(key);
      if (n.IsPresent() && n.file() == map_.file()) {
        chosen = key;
        break;
      }
    }
    if (!chosen) {
      for (const char* key : keys) {
        if (At(key).IsPresent()) {
          chosen = key;
          break;
        }
      }
    }
    if (chosen) At(chosen).Fail(message);
    map_.Fail(message);
  }

  // "key" or "key[i]" of this map.
  yaml::ConfigNode At(const std::string& key) const {
    const std::size_t bracket = key.find('[');
    if (bracket == std::string::npos) return map_[key];
    const std::size_t index = static_cast<std::size_t>(std::stoul(key.substr(bracket + 1)));
    return map_[key.substr(0, bracket)][index];
  }

  template <typename T>
  static void ReadValue(const yaml::ConfigNode& node, T* value, const KeySpec& spec) {
    if constexpr (IsStdOptional<T>::value) {
      if (node.IsNull()) {
        value->reset();
      } else if (!spec.null_name.empty() && node.IsScalar()) {
        using V = typename T::value_type;
        if constexpr (std::is_arithmetic_v<V> || std::is_same_v<V, std::string>) {
          // A scalar key (`loss_scale: auto | 0.01`): the word, or a value.
          if (node.AsString() == spec.null_name) {
            value->reset();
          } else {
            V v{};
            ReadValue(node, &v, spec);
            *value = std::move(v);
          }
        } else {
          node.AsChoice({spec.null_name});  // the word, or an error naming it
          value->reset();
        }
      } else {
        using Item = typename T::value_type;
        Item v{};
        if constexpr (IsEigenVector<Item>::value) v.setZero();  // Eigen leaves {} uninitialised
        if (value->has_value()) v = **value;
        ReadValue(node, &v, spec);
        *value = std::move(v);
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      *value = node.AsBool();
    } else if constexpr (std::is_same_v<T, double>) {
      *value = node.AsDouble(spec.range);
    } else if constexpr (std::is_same_v<T, int>) {
      *value = node.AsInt(spec.range);
    } else if constexpr (std::is_same_v<T, long>) {
      *value = node.AsLong(spec.range);
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      *value = node.AsUint64();
    } else if constexpr (std::is_same_v<T, std::string>) {
      *value = spec.choices.empty() ? node.AsString() : node.AsChoice(spec.choices);
    } else if constexpr (HasEnumTable<T>) {
      ParseEnum(node.AsChoice(EnumNames<T>()), value);
    } else if constexpr (FixedLength<T>() > 0) {
      const std::vector<double> v = node.AsDoubles(FixedLength<T>(), spec.range);
      for (std::size_t i = 0; i < v.size(); ++i) (*value)[static_cast<Eigen::Index>(i)] = v[i];
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      *value = node.AsDoubles(spec.length ? spec.length : yaml::ConfigNode::kAnyLength, spec.range);
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      *value = node.AsStrings();
      if (!spec.choices.empty()) {
        for (std::size_t i = 0; i < value->size(); ++i) node[i].AsChoice(spec.choices);
      }
    } else if constexpr (IsVectorOfEnums<T>::value) {
      using Item = typename T::value_type;
      value->clear();
      if (node.IsNull()) return;
      for (const yaml::ConfigNode& item : node.Items()) {
        Item v{};
        ParseEnum(item.AsChoice(EnumNames<Item>()), &v);
        value->push_back(v);
      }
    } else if constexpr (IsVectorOfRows<T>::value) {
      using Item = typename T::value_type;
      value->clear();
      if (node.IsNull()) return;
      for (const yaml::ConfigNode& item : node.Items()) {
        const std::vector<double> v = item.AsDoubles(FixedLength<Item>(), spec.range);
        Item row{};
        for (std::size_t i = 0; i < v.size(); ++i) row[i] = v[i];
        value->push_back(row);
      }
    } else if constexpr (IsStdVector<T>::value) {
      using Item = typename T::value_type;
      value->clear();
      if (node.IsNull()) return;  // `key:` with nothing: an empty list
      for (const yaml::ConfigNode& item : node.Items()) {
        Item v{};
        ReadStruct(item, &v);
        value->push_back(std::move(v));
      }
    } else {
      static_assert(Serializable<T>, "Visit: unsupported key type");
      if constexpr (HasShortForm<T>) {
        if (!node.IsMap()) {
          ReadValue(node, value->ShortForm(), spec);
          return;
        }
      }
      ReadStruct(node, value, spec.also_allowed);
    }
  }

  // A nested map: absent or null keeps the defaults (and their rules).
  // A struct whose keys depend on one of them (a controller's `type`) names
  // it with Discriminator(): that key is read first. ExplainUnknownKey, when
  // the struct has it, words the error for a key that belongs elsewhere.
  template <Serializable T>
  static void ReadStruct(const yaml::ConfigNode& node, T* value,
                         const std::vector<std::string>& extra_keys = {}) {
    if (node.IsPresent() && !node.IsNull()) {
      node.ExpectMap();
      if constexpr (requires(T t) { t.Discriminator(); }) {
        DiscriminatorArchive first(node, value->Discriminator());
        value->Serialize(&first);
      }
      std::vector<std::string> allowed = KeyNames(*value);
      allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
      if constexpr (requires(const T t, const std::string& k) { t.ExplainUnknownKey(k); }) {
        for (const std::string& key : node.Keys()) {
          if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
          if (const std::string why = value->ExplainUnknownKey(key); !why.empty()) node[key].Fail(why);
        }
      }
      node.CheckKeys(allowed);
    }
    ReadArchive archive(node);
    value->Serialize(&archive);
  }

 private:
  yaml::ConfigNode map_;
};

template <typename T>
void DiscriminatorArchive::Visit(const char* name, T* value, const KeySpec& spec) {
  if (static_cast<const void*>(value) != target_) return;
  const yaml::ConfigNode child = map_[name];
  if (child.IsPresent()) ReadArchive::ReadValue(child, value, spec);
}

// ---------------------------------------------------------------------------
// YAML text: nested maps in block style, two spaces per level (or one flow
// map when the key's spec says Flow()), lists of maps as "- {...}" flow items,
// numbers in their shortest round-trip form, strings quoted when needed,
// units as trailing comments.

// Whether a scalar or number list equals its type's zero value, or an
// optional is unset (the default of keys declared OmitDefault); maps and
// lists of maps never are.
template <typename T>
bool IsDefaultValue(const T& value) {
  if constexpr (IsStdOptional<T>::value) {
    return !value.has_value();
  } else if constexpr (IsEigenVector<T>::value) {
    return value == T::Zero();
  } else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::string> ||
                       IsStdArrayOfDouble<T>::value || std::is_same_v<T, std::vector<double>> ||
                       std::is_same_v<T, std::vector<std::string>>) {
    return value == T{};
  } else if constexpr (IsVectorOfRows<T>::value) {
    return value.empty();
  } else {
    return false;
  }
}

template <Serializable T>
std::string FlowMapText(T& value);

template <typename T>
std::string ScalarText(const T& value) {
  if constexpr (HasShortForm<T>) {
    T copy = value;
    if (copy.IsShortForm()) return ScalarText(*copy.ShortForm());
    return FlowMapText(copy);
  } else if constexpr (IsStdOptional<T>::value) {
    return value ? ScalarText(*value) : std::string("null");
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_same_v<T, double>) {
    return yaml::FormatNumber(value);
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return yaml::QuoteString(value);
  } else if constexpr (HasEnumTable<T>) {
    return ToString(value);
  } else if constexpr (FixedLength<T>() > 0 || std::is_same_v<T, std::vector<double>>) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(value.size()); ++i)
      s += (i ? ", " : "") + yaml::FormatNumber(value[i]);
    return s + "]";
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    std::string s = "[";
    for (std::size_t i = 0; i < value.size(); ++i) s += (i ? ", " : "") + yaml::QuoteString(value[i]);
    return s + "]";
  } else if constexpr (Serializable<T>) {
    T copy = value;
    return FlowMapText(copy);
  } else if constexpr (IsStdVector<T>::value) {
    std::string s = "[";
    bool first = true;
    for (const auto& item : value) {
      s += (first ? "" : ", ") + ScalarText(item);
      first = false;
    }
    return s + "]";
  } else {
    static_assert(sizeof(T) == 0, "ScalarText: unsupported key type");
  }
}

// ScalarText, with an unset optional written as its spec's null_name.
template <typename T>
std::string ValueText(const T& value, const KeySpec& spec) {
  if constexpr (IsStdOptional<T>::value) {
    if (!value && !spec.null_name.empty()) return spec.null_name;
  }
  return ScalarText(value);
}

// A map on one line: {a: 1, b: [2, 3], c: {d: 4}}.
class FlowArchive {
 public:
  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    if (spec.omit_default && IsDefaultValue(*value)) return;
    text += (text.empty() ? "" : ", ") + std::string(name) + ": " + ValueText(*value, spec);
  }
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}
  std::string text;
};

template <Serializable T>
std::string FlowMapText(T& value) {
  FlowArchive flow;
  value.Serialize(&flow);
  return "{" + flow.text + "}";
}

class WriteArchive {
 public:
  explicit WriteArchive(int indent = 0) : indent_(indent) {}

  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    if (spec.omit_default && IsDefaultValue(*value)) return;
    if constexpr (IsOptionalStruct<T>::value) {
      // An optional block: null when unset, else written as the block itself.
      if (!value->has_value()) Line(name, "null", spec);
      else Visit(name, &**value, spec);
    } else if constexpr (HasShortForm<T>) {
      if (value->IsShortForm()) {
        Line(name, ValueText(*value->ShortForm(), spec), spec);
      } else {
        out_ << Pad() << name << ":" << Comment(spec) << "\n";
        WriteArchive inner(indent_ + 2);
        value->Serialize(&inner);
        out_ << inner.str();
      }
    } else if constexpr (Serializable<T>) {
      if (spec.flow) {
        Line(name, FlowMapText(*value), spec);
      } else {
        out_ << Pad() << name << ":" << Comment(spec) << "\n";
        WriteArchive inner(indent_ + 2);
        value->Serialize(&inner);
        out_ << inner.str();
      }
    } else if constexpr (IsVectorOfStructs<T>::value) {
      if (value->empty()) {
        Line(name, "[]", spec);
      } else {
        out_ << Pad() << name << ":" << Comment(spec) << "\n";
        for (auto& item : *value) out_ << Pad() << "  - " << FlowMapText(item) << "\n";
      }
    } else {
      Line(name, ValueText(*value, spec), spec);
    }
  }
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}

  std::string str() const { return out_.str(); }

 private:
  void Line(const char* name, const std::string& value, const KeySpec& spec) {
    out_ << Pad() << name << ": " << value << Comment(spec) << "\n";
  }
  static std::string Comment(const KeySpec& spec) { return spec.unit.empty() ? "" : "  # " + spec.unit; }
  std::string Pad() const { return std::string(static_cast<std::size_t>(indent_), ' '); }

  int indent_;
  std::ostringstream out_;
};

template <Serializable T>
std::string WriteYaml(T& value) {
  WriteArchive archive;
  value.Serialize(&archive);
  return archive.str();
}

// ---------------------------------------------------------------------------
// Checks of a struct built in code: every numeric key against its range,
// every rule. Messages are "path = value must be ...".
class ValidateArchive {
 public:
  explicit ValidateArchive(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    const std::string path = yaml::JoinKey(prefix_, name);
    CheckValue(path, *value, spec);
  }
  void Check(std::initializer_list<const char*> keys, const std::function<std::string()>& rule) {
    const std::string message = rule();
    if (message.empty()) return;
    const std::string key = keys.size() ? yaml::JoinKey(prefix_, *keys.begin()) : prefix_;
    errors_.push_back(key + ": " + message);
  }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  template <typename T>
  void CheckValue(const std::string& path, T& value, const KeySpec& spec) {
    if constexpr (IsStdOptional<T>::value) {
      if (value) CheckValue(path, *value, spec);
    } else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, long>) {
      const double v = static_cast<double>(value);
      if (!spec.range.Contains(v) || !std::isfinite(v))
        errors_.push_back(path + " = " + yaml::FormatNumber(v) + " must be " +
                          (spec.range.IsAny() ? std::string("finite") : spec.range.Describe()));
    } else if constexpr (FixedLength<T>() > 0 || std::is_same_v<T, std::vector<double>>) {
      for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(value.size()); ++i)
        CheckValue(path + "[" + std::to_string(i) + "]", value[i], spec);
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), value) == spec.choices.end())
        errors_.push_back(path + " = '" + value + "' must be one of the allowed values");
    } else if constexpr (Serializable<T>) {
      ValidateArchive inner(path);
      value.Serialize(&inner);
      errors_.insert(errors_.end(), inner.errors_.begin(), inner.errors_.end());
    } else if constexpr (IsVectorOfStructs<T>::value) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        ValidateArchive inner(path + "[" + std::to_string(i) + "]");
        value[i].Serialize(&inner);
        errors_.insert(errors_.end(), inner.errors_.begin(), inner.errors_.end());
      }
    }
  }

  std::string prefix_;
  std::vector<std::string> errors_;
};

// IsValid from the declaration: false with the first problems joined by "; ".
template <Serializable T>
bool ValidateStruct(const T& value, const std::string& prefix, std::string* error) {
  T copy = value;
  ValidateArchive archive(prefix);
  copy.Serialize(&archive);
  if (archive.errors().empty()) return true;
  if (error) {
    std::string joined;
    for (const std::string& e : archive.errors()) joined += (joined.empty() ? "" : "; ") + e;
    *error = joined;
  }
  return false;
}

// ---------------------------------------------------------------------------
// One KeyDoc row per key, depth first; the defaults are the values of the
// struct the archive walks (a default-constructed one for `cleggtune keys`).
class DocArchive {
 public:
  explicit DocArchive(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <typename T>
  void Visit(const char* name, T* value, const KeySpec& spec = {}) {
    const std::string path = yaml::JoinKey(prefix_, name);
    KeyDoc row;
    row.path = path;
    row.type = TypeName<T>(spec);
    row.unit = spec.unit;
    row.doc = spec.doc;
    row.allowed = Allowed<T>(spec);
    if constexpr (IsOptionalStruct<T>::value) {
      // An optional block (null by default): its keys with the block's defaults.
      row.default_value = ScalarText(*value);
      rows_.push_back(row);
      typename T::value_type block = value->value_or(typename T::value_type{});
      DocArchive inner(path);
      block.Serialize(&inner);
      rows_.insert(rows_.end(), inner.rows_.begin(), inner.rows_.end());
    } else if constexpr (Serializable<T>) {
      if constexpr (HasShortForm<T>) row.default_value = ValueText(*value->ShortForm(), spec);
      rows_.push_back(row);
      DocArchive inner(path);
      value->Serialize(&inner);
      rows_.insert(rows_.end(), inner.rows_.begin(), inner.rows_.end());
    } else if constexpr (IsVectorOfStructs<T>::value) {
      row.default_value = spec.required ? "(required)" : ScalarText(*value);
      rows_.push_back(row);
      typename T::value_type item{};
      DocArchive inner(path + "[]");
      item.Serialize(&inner);
      rows_.insert(rows_.end(), inner.rows_.begin(), inner.rows_.end());
    } else {
      row.default_value = spec.required ? "(required)" : ValueText(*value, spec);  // (no default)
      rows_.push_back(row);
      // An optional map documents its keys too.
      if constexpr (IsStdOptional<T>::value) {
        if constexpr (Serializable<typename T::value_type>) {
          typename T::value_type inner_value{};
          if (value->has_value()) inner_value = **value;
          DocArchive inner(path);
          inner_value.Serialize(&inner);
          rows_.insert(rows_.end(), inner.rows_.begin(), inner.rows_.end());
        }
      }
    }
  }
  void Check(std::initializer_list<const char*>, const std::function<std::string()>&) {}
  const std::vector<KeyDoc>& rows() const { return rows_; }

 private:
  template <typename T>
  static std::string Allowed(const KeySpec& spec) {
    using U = std::conditional_t<IsStdOptional<T>::value, typename IsStdOptionalValue<T>::type, T>;
    if constexpr (HasEnumTable<U>) {
      std::string s;
      for (const std::string& n : EnumNames<U>()) s += (s.empty() ? "" : " | ") + n;
      return s;
    } else if constexpr (std::is_same_v<U, std::string> || std::is_same_v<U, std::vector<std::string>>) {
      std::string s;
      for (const std::string& n : spec.choices) s += (s.empty() ? "" : " | ") + n;
      return s;
    } else {
      return spec.range.Describe();
    }
  }
  template <typename T>
  struct IsStdOptionalValue {
    using type = T;
  };
  template <typename T>
  struct IsStdOptionalValue<std::optional<T>> {
    using type = T;
  };

  std::string prefix_;
  std::vector<KeyDoc> rows_;
};

template <Serializable T>
std::vector<KeyDoc> DocumentStruct(T value, const std::string& prefix = "") {
  DocArchive archive(prefix);
  value.Serialize(&archive);
  return archive.rows();
}

}  // namespace cleggtune::config

// Instantiates T::Serialize for every archive (in T's .cc, which includes
// schema/json_archive.h as well: JsonArchive must be complete there).
#define CLEGGTUNE_SERIALIZE(T)                                              \
  template void T::Serialize(::cleggtune::config::NameArchive*);            \
  template void T::Serialize(::cleggtune::config::ReadArchive*);            \
  template void T::Serialize(::cleggtune::config::DiscriminatorArchive*);   \
  template void T::Serialize(::cleggtune::config::WriteArchive*);           \
  template void T::Serialize(::cleggtune::config::FlowArchive*);            \
  template void T::Serialize(::cleggtune::config::ValidateArchive*);        \
  template void T::Serialize(::cleggtune::config::DocArchive*);             \
  template void T::Serialize(::cleggtune::config::JsonArchive*)
