// A ROS 2 bag's command and odometry topics as an identification log.
#include <algorithm>
#include <numeric>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/printable.h"
#include "cleggtune/ident/bag.h"
#include "ident/bag/ros2_message.h"

namespace cleggtune {
namespace {

// Message order by stamp (stable: equal stamps keep the bag's order), and
// the repeated stamps dropped (the later message wins). Returns the kept
// indices.
std::vector<std::size_t> SortedUnique(const std::vector<std::int64_t>& stamps, std::size_t* duplicates) {
  std::vector<std::size_t> order(stamps.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return stamps[a] < stamps[b]; });
  std::vector<std::size_t> kept;
  kept.reserve(order.size());
  *duplicates = 0;
  for (std::size_t i : order) {
    if (!kept.empty() && stamps[kept.back()] == stamps[i]) {
      kept.back() = i;
      ++*duplicates;
    } else {
      kept.push_back(i);
    }
  }
  return kept;
}

bool OneOf(const std::string& type, const std::vector<std::pair<std::string, std::vector<std::string>>>& defaults) {
  const std::string t = bag::NormaliseTypeName(type);
  return std::any_of(defaults.begin(), defaults.end(),
                     [&](const auto& d) { return bag::NormaliseTypeName(d.first) == t; });
}

// Reading the two topics failed (`error`): when the command topic has a type
// only odometry has and the odometry topic a command's type, the cause is
// almost surely that the two were given the other way round; say so (the
// reader's own message, e.g. "has no default fields", names the symptom).
void ThrowIfSwapped(const std::string& path, const BagSeriesRequest& command, const BagSeriesRequest& odometry,
                    const std::string& key) {
  BagInfo info;
  try {
    info = ReadBagInfo(path, key);
  } catch (const ConfigError&) {
    return;  // the original error stands
  }
  const auto type_of = [&](const std::string& topic) -> std::string {
    for (const BagTopic& t : info.topics)
      if (t.name == topic) return t.type;
    return "";
  };
  const std::string c = type_of(command.topic), o = type_of(odometry.topic);
  if (c.empty() || o.empty()) return;
  if (OneOf(c, command.defaults) || !OneOf(c, odometry.defaults) || !OneOf(o, command.defaults)) return;
  throw ConfigError(path, 0, key + ".topics",
                    "command and odometry topics swapped? topics.command " + Printable(command.topic) + " is a " +
                        Printable(c) + " (a measurement type) and topics.odometry " + Printable(odometry.topic) +
                        " is a " + Printable(o) + " (a command type); give topics: {command: " +
                        Printable(odometry.topic) + ", odometry: " + Printable(command.topic) + "}");
}

}  // namespace

PlatformLog ReadBagLog(const std::string& path, const BagLogOptions& options, const std::string& key) {
  BagSeriesRequest command, odometry;
  command.topic = options.command_topic;
  command.fields = {options.fields[0], options.fields[1]};
  command.field_names = {"u_ref", "omega_ref"};
  command.defaults = {{"geometry_msgs/msg/Twist", {"linear.x", "angular.z"}},
                      {"geometry_msgs/msg/TwistStamped", {"twist.linear.x", "twist.angular.z"}}};
  odometry.topic = options.odometry_topic;
  odometry.fields = {options.fields[2], options.fields[3]};
  odometry.field_names = {"u", "omega"};
  odometry.defaults = {{"nav_msgs/msg/Odometry", {"twist.twist.linear.x", "twist.twist.angular.z"}},
                       {"geometry_msgs/msg/TwistWithCovarianceStamped", {"twist.twist.linear.x", "twist.twist.angular.z"}},
                       {"geometry_msgs/msg/TwistStamped", {"twist.linear.x", "twist.angular.z"}},
                       {"geometry_msgs/msg/Twist", {"linear.x", "angular.z"}}};
  for (BagSeriesRequest* r : {&command, &odometry}) {
    r->stamps = options.stamps;
    r->fields_key = key + ".fields";
    if (r->fields[0].empty() && r->fields[1].empty()) r->fields.clear();
  }
  command.topic_key = key + ".topics.command";
  odometry.topic_key = key + ".topics.odometry";
  BagProgressCallback progress;
  if (options.progress) {
    progress = [&](const BagReadProgress& p) { options.progress({p.bytes_done, p.bytes_total, p.messages}); };
  }
  BagInfo info;
  std::vector<BagSeries> series;
  try {
    series = ReadBagSeries(path, {command, odometry}, key, progress, &info);
  } catch (const ConfigError&) {
    ThrowIfSwapped(path, command, odometry, key);
    throw;
  }
  const BagSeries& c = series[0];
  const BagSeries& o = series[1];
  // A publisher that does not fill header.stamp gives every message the same
  // stamp (often 0), and so does a recorder whose log times are broken (all
  // 0): refuse rather than drop almost everything and fit nothing.
  for (std::size_t i = 0; i < 2; ++i) {
    const BagSeries& s = series[i];
    if (s.stamp_ns.size() < 3) continue;
    std::vector<std::int64_t> sorted = s.stamp_ns;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t distinct =
        static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
    if (2 * distinct < s.stamp_ns.size()) {
      const std::string what =
          s.header_stamps ? " distinct header stamps among " : " distinct log (receive) times among ";
      const std::string hint = s.header_stamps ? " (does its publisher fill header.stamp?); use `stamps: receive`"
                                               : " (the recorder's log times are broken: the first message, " +
                                                     s.first_where + ", has " + std::to_string(s.stamp_ns.front()) +
                                                     " ns); the bag cannot be used as a log";
      throw ConfigError(path, 0, key + (i == 0 ? ".topics.command" : ".topics.odometry"),
                        "topic " + Printable(s.topic) + ": only " + std::to_string(distinct) + what +
                            std::to_string(s.stamp_ns.size()) + " messages" + hint);
    }
  }

  PlatformLog log;
  log.source = path;
  log.notes = info.warnings;
  std::size_t dup_c = 0, dup_o = 0;
  const std::vector<std::size_t> ic = SortedUnique(c.stamp_ns, &dup_c);
  const std::vector<std::size_t> io = SortedUnique(o.stamp_ns, &dup_o);
  // Stamps relative to the first command, exact in integers, then doubles
  // (ns); FinishLogTimes converts them to s.
  const std::int64_t base = c.stamp_ns[ic.front()];
  for (std::size_t i : ic) {
    log.command.t.push_back(static_cast<double>(c.stamp_ns[i] - base));
    log.command.u_ref.push_back(c.values[0][i]);
    log.command.omega_ref.push_back(c.values[1][i]);
  }
  for (std::size_t i : io) {
    log.t.push_back(static_cast<double>(o.stamp_ns[i] - base));
    log.u.push_back(o.values[0][i]);
    log.omega.push_back(o.values[1][i]);
  }
  auto describe = [](const BagSeries& s) {
    return Printable(s.topic) + " (" + Printable(s.type) + ") " + s.fields[0] + ", " + s.fields[1] + " stamped by " +
           (s.header_stamps ? "header.stamp" : "the log (receive) time");
  };
  if (dup_c) log.notes.push_back(std::to_string(dup_c) + " command(s) with a repeated stamp dropped (the later kept)");
  if (dup_o) log.notes.push_back(std::to_string(dup_o) + " odometry message(s) with a repeated stamp dropped (the later kept)");
  if (log.t.size() < 2) {
    throw ConfigError(path, 0, key + ".topics.odometry",
                      "topic " + Printable(o.topic) + " has " + std::to_string(log.t.size()) + " message(s); at least 2 are needed");
  }
  FinishLogTimes(&log, static_cast<double>(base), TimeUnit::kNanoseconds, options.window, key);
  log.time.stamps = "commands: " + describe(c) + "; measurements: " + describe(o);
  log.time.reason = "bag stamps are nanoseconds";
  return log;
}

}  // namespace cleggtune
