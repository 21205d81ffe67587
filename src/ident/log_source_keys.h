// Private: the keys of one entry of an identify study's `logs:`. The path
// decides the kind (the table of cleggtune/ident/log_source.h), the kind
// decides which keys apply: the keys of its LogOptions alternative, declared
// here once per alternative (OptionsKeys<T>). Keys of another kind are an
// error that names both kinds; `cleggtune keys` lists every kind's keys.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/log_source.h"
#include "cleggtune/ident/platform_log.h"
#include "schema/archives.h"
#include "ident/study_keys.h"

namespace cleggtune::internal {

// The keys of the options of one kind of log, visited in the entry's map.
template <typename Options>
struct OptionsKeys;

// ---- CSV logs -------------------------------------------------------------------

template <>
struct OptionsKeys<LogReadOptions> {
  LogReadOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    ColumnsKeys columns{&o->columns, /*for_writing=*/false};
    a->Visit("columns", &columns, Key().Flow().Doc("CSV logs: the header names of the quantities (any order)"));
    a->Visit("time_unit", &o->time_unit, Key().Doc("CSV logs: the unit of the time stamps"));
  }
};

// ---- bags -----------------------------------------------------------------------

struct TopicsKeys {
  BagLogOptions* b = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("command", &b->command_topic, Key().Doc("the commands u_ref, omega_ref (Twist or TwistStamped)"));
    a->Visit("odometry", &b->odometry_topic,
             Key().Doc("the measured u, omega (Odometry, TwistStamped, TwistWithCovarianceStamped, Twist)"));
    MapRule(a, [&]() -> std::string {
      return b->command_topic == b->odometry_topic ? "command and odometry must be different topics" : "";
    });
  }
};

// Why `path` is not a field path (name.name[3].name: names of letters,
// digits and '_', array indices of at most 9 digits), "" when it is. The
// bag reader looks the names up in the message type; this checks the form
// where the file and line are known (an index beyond 64 bits once ended in
// a bare "stoll" and exit 1).
std::string FieldPathProblem(const std::string& path);

// `fields:` of a bag; an unset field takes the message type's default.
struct FieldsValues {
  std::array<std::optional<std::string>, 4> field;
  template <typename Archive>
  void Serialize(Archive* a) {
    static constexpr const char* kNames[4] = {"u_ref", "omega_ref", "u", "omega"};
    static constexpr const char* kDocs[4] = {"field path of u_ref in the command messages (default linear.x or twist.linear.x)",
                                             "field path of omega_ref (default angular.z or twist.angular.z)",
                                             "field path of u in the odometry messages (default twist.twist.linear.x ...)",
                                             "field path of omega (default twist.twist.angular.z ...)"};
    for (std::size_t i = 0; i < 4; ++i) {
      RefuseNull(a, kNames[i], "a string");
      a->Visit(kNames[i], &field[i], Key().OmitDefault().Doc(kDocs[i]));
      Rule(a, kNames[i], [&, i]() -> std::string { return field[i] ? FieldPathProblem(*field[i]) : ""; });
    }
  }
};

template <>
struct OptionsKeys<BagLogOptions> {
  BagLogOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    BagLogOptions& b = *o;
    TopicsKeys topics{&b};
    a->Visit("topics", &topics, Key().Flow().Doc("bags: the command and odometry topics"));
    std::optional<FieldsValues> fields;
    for (std::size_t i = 0; i < 4; ++i) {
      if (b.fields[i].empty()) continue;
      if (!fields) fields.emplace();
      fields->field[i] = b.fields[i];
    }
    a->Visit("fields", &fields, Key().OmitDefault().Flow().Doc("bags: the numeric fields read (default: by message type)"));
    for (std::size_t i = 0; i < 4; ++i) b.fields[i] = fields ? fields->field[i].value_or("") : "";
    a->Visit("stamps", &b.stamps, Key().Doc("bags: the messages' time stamps (bag stamps are nanoseconds)"));
  }
};

// ---- one entry --------------------------------------------------------------------

template <typename Archive, typename Options>
void VisitOptionsKeys(Archive* a, Options* options) {
  OptionsKeys<Options> keys{options};
  keys.Serialize(a);
}

template <typename Variant>
struct TupleOf;
template <typename... T>
struct TupleOf<std::variant<T...>> {
  using type = std::tuple<T...>;
};

// The key names of one alternative of LogOptions, in their order.
inline std::vector<std::string> OptionsKeyNames(const LogOptions& options) {
  return std::visit(
      [](const auto& o) {
        auto copy = o;
        config::NameArchive names;
        VisitOptionsKeys(&names, &copy);
        return names.names;
      },
      options);
}

// A key of another kind of log (in the table's order, each kind's keys
// once): a missing path that such a key says is of that kind is missing
// (a mistyped bag path is not a CSV log); else the key is refused.
template <typename Archive>
void RefuseOtherKindsKeys(Archive* a, const LogSource& s) {
  std::vector<std::size_t> seen{s.options.index()};
  for (const LogSourceType& other : LogSourceTypes()) {
    const std::size_t index = other.defaults.index();
    if (std::find(seen.begin(), seen.end(), index) != seen.end()) continue;
    seen.push_back(index);
    for (const std::string& key : OptionsKeyNames(other.defaults)) {
      if (!a->node().Has(key)) continue;
      std::error_code ec;
      if (!std::filesystem::exists(s.path, ec)) {
        a->At("path").Fail("no such file or directory: " + s.path + " (" + other.noun + ", as '" + key + "' says)");
      }
      a->At(key).Fail("'" + key + "' is for " + other.keys_for + "; " + s.path + " " + s.type->is_what);
    }
  }
}

// One entry of `logs:` in its map form.
struct LogKeys {
  LogSource s;
  std::string path;  // as written (reading) or to write
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("path", &path,
             Key().Required().Doc("a CSV log, or a ROS 2 bag (MCAP, .db3 or a bag directory, recognised by content); relative to the study file"));
    if constexpr (kReads<Archive>) {
      s.path = a->At("path").ResolvePath(path);
      // What the file is decides which keys apply (a .db3 is never read as CSV).
      s.type = &RecogniseLogSource(s.path);
      s.options = s.type->defaults;
      RefuseOtherKindsKeys(a, s);
    }
    if constexpr (kAllKeys<Archive>) {
      // Every kind's keys, once, in the order of LogOptions, with their defaults.
      typename TupleOf<LogOptions>::type defaults;
      std::apply([&](auto&... o) { (VisitOptionsKeys(a, &o), ...); }, defaults);
    } else {
      std::visit([&](auto& o) { VisitOptionsKeys(a, &o); }, s.options);
    }
    a->Visit("window", &s.window,
             Key().Unit("s").OmitDefault().Doc("[t0, t1] in s from the first command: only this part of the log is used"));
    if (s.window) {
      if constexpr (kReads<Archive>) {
        s.window_file = a->At("window").file();
        s.window_line = a->At("window").line();
      }
      CheckRange(a, "window[0]", (*s.window)[0], Range::NonNegative());
      Rule(a, "window[1]", [&]() -> std::string {
        return (*s.window)[1] > (*s.window)[0] ? "" : "the window's end must be greater than its start";
      });
    }
  }
};

}  // namespace cleggtune::internal
