// Private: what the excite and identify study files share. Both are
// declared once (schema/schema.h): proxies list each file's keys in their
// layout, and the strict reader, config.yaml's writer and `cleggtune keys`
// walk them (schema/archives.h). Keys: docs/identification.md.
//
// Rules between keys are written with three helpers that report where the
// files' messages always have: Rule (at a key, written or not), MapRule (at
// the map) and CheckRange (a range that depends on another key, checked
// once both are read, with the reader's own wording).
#pragma once

#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <system_error>
#include <type_traits>

#include "cleggtune/schema/schema.h"
#include "cleggtune/ident/platform_log.h"
#include "schema/archives.h"
#include "schema/yaml_reader.h"

namespace cleggtune::internal {

template <typename Archive>
inline constexpr bool kReads = std::is_same_v<Archive, config::ReadArchive>;
// Keys that apply to one kind of log only are listed (and documented) for
// both; the reader and writer visit those of the log's kind.
template <typename Archive>
inline constexpr bool kAllKeys = std::is_same_v<Archive, config::NameArchive> || std::is_same_v<Archive, config::DocArchive>;
template <typename Archive>
inline constexpr bool kWrites = std::is_same_v<Archive, config::WriteArchive> || std::is_same_v<Archive, config::FlowArchive>;

// A rule reported at `key` of this map (a reader fails there even when the
// key is not written: the message then has the map's line and the key's path).
template <typename Archive>
void Rule(Archive* a, const std::string& key, const std::function<std::string()>& rule) {
  if constexpr (kReads<Archive>) {
    if (const std::string message = rule(); !message.empty()) a->At(key).Fail(message);
  } else {
    a->Check({key.c_str()}, rule);
  }
}

// A rule about the map as a whole.
template <typename Archive>
void MapRule(Archive* a, const std::function<std::string()>& rule) {
  if constexpr (kReads<Archive>) {
    if (const std::string message = rule(); !message.empty()) a->node().Fail(message);
  } else {
    a->Check({}, rule);
  }
}

// `value` (of `key`, "key" or "key[i]") in `range`, a range that depends on
// keys read after it: a reader checks the key as written ("must be >= 2
// sample_time (0.04), got 0.010"); an absent key keeps its default.
template <typename Archive, typename T>
void CheckRange(Archive* a, const std::string& key, T value, const Range& range) {
  if constexpr (kReads<Archive>) {
    if (const yaml::ConfigNode n = a->At(key); n.IsPresent()) {
      if constexpr (std::is_integral_v<T>) n.AsInt(range);
      else n.AsDouble(range);
    }
  } else {
    a->Check({key.c_str()}, [&]() -> std::string {
      return range.Contains(static_cast<double>(value))
                 ? ""
                 : "must be " + range.Describe() + ", got " + yaml::FormatNumber(static_cast<double>(value));
    });
  }
}

// A key the study files never took as null (for them null is not "unset").
template <typename Archive>
void RefuseNull(Archive* a, const char* key, const char* expected) {
  if constexpr (kReads<Archive>) {
    if (const yaml::ConfigNode n = a->At(key); n.IsNull()) n.Fail(std::string("expected ") + expected + ", got null");
  }
}

// Keys a map accepts and ignores, in their place among its keys (for the
// list of allowed keys in messages).
template <typename Archive>
void AcceptKeys(Archive* a, std::initializer_list<const char*> names) {
  if constexpr (std::is_same_v<Archive, config::NameArchive>) {
    for (const char* n : names) a->names.emplace_back(n);
  }
}

inline std::string Relative(const std::string& path, const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  const fs::path base = fs::absolute(directory.empty() ? "." : directory, ec);
  const fs::path rel = target.lexically_relative(base);
  return rel.empty() ? path : rel.generic_string();
}

// ---- both files --------------------------------------------------------------

// `columns:` of a CSV log. For the excite file (`for_writing`) the names
// must be ones the CSV writer writes so that the reader reads them back,
// and there is no t_command.
struct ColumnsKeys {
  LogColumns* c = nullptr;
  bool for_writing = false;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("t", &c->t, Key().Doc("time stamps of the measurements (and of the commands, unless t_command)"));
    a->Visit("u_ref", &c->u_ref, Key().Doc("commanded linear velocity u_r (m/s)"));
    a->Visit("omega_ref", &c->omega_ref, Key().Doc("commanded angular velocity omega_r (rad/s)"));
    a->Visit("u", &c->u, Key().Doc("measured linear velocity u (m/s)"));
    a->Visit("omega", &c->omega, Key().Doc("measured angular velocity omega (rad/s)"));
    if (!for_writing) {
      a->Visit("t_command", &c->t_command,
               Key().OmitDefault().Doc("time stamps of the commands, for a CSV with a time column per topic (empty: t)"));
    }
    static constexpr const char* kKeys[6] = {"t", "u_ref", "omega_ref", "u", "omega", "t_command"};
    const std::string* names[6] = {&c->t, &c->u_ref, &c->omega_ref, &c->u, &c->omega, &c->t_command};
    const int count = c->t_command.empty() ? 5 : 6;
    for (int i = 0; i < count; ++i) {
      const std::string& name = *names[i];
      Rule(a, kKeys[i], [&]() -> std::string { return name.empty() ? "column names must not be empty" : ""; });
      if (for_writing) {
        Rule(a, kKeys[i], [&]() -> std::string {
          const std::string problem = ColumnNameProblem(name);
          return problem.empty() ? ""
                                 : "column name '" + name + "' " + problem +
                                       "; the log could not be read back as written (use letters, digits, '.', '_', '/')";
        });
      }
      for (int j = 0; j < i; ++j) {
        MapRule(a, [&, j]() -> std::string {
          return name == *names[j] ? "two quantities map to the same column '" + name + "'" : "";
        });
      }
    }
  }
};

}  // namespace cleggtune::internal
