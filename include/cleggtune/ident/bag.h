// ROS 2 bags as identification logs, read directly (no ROS installation):
//   - MCAP files (rosbag2's default storage since Iron): chunked, with
//     uncompressed, zstd or lz4 chunks; the summary section (statistics,
//     chunk and message indexes) is used when present, otherwise the file is
//     scanned record by record;
//   - rosbag2 SQLite3 storage (.db3);
//   - a bag directory: its metadata.yaml names the storage and the files.
// Messages are CDR (XCDR1, little or big endian) decoded with the message
// definitions the bag carries (MCAP schema encoding `ros2msg`; SQLite bags
// without definitions fall back to built-in definitions of the standard
// geometry_msgs / nav_msgs types), so any numeric field can be named by its
// path, e.g. `twist.twist.linear.x`.
//
// Bad input (a file that is not a bag, truncated or corrupt data, an unknown
// topic or field) throws ConfigError; for MCAP the message gives the byte
// offset where the file stops making sense. Every size the file declares is
// bounded by what the file can hold (or by the limits of ident/bag/storage.h),
// every walk over a definition is iterative or depth-limited, and every loop
// over input polls the cancellation flag (throws Cancelled). Strings from a
// bag are shown through Printable (common/printable.h) in messages and text.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

struct BagTopic {
  std::string name;  // "/cmd_vel"
  std::string type;  // "geometry_msgs/msg/Twist"
  std::string serialization_format;  // "cdr"
  std::uint64_t count = 0;
  // Log (receive) times of the first and last message, ns since the epoch;
  // 0 when the index does not tell (count 0).
  std::int64_t first_ns = 0, last_ns = 0;
  // Messages per second over the topic's own span ((count - 1) / span).
  double Rate() const;
};

struct BagInfo {
  std::string path;
  std::string storage;  // "mcap" | "sqlite3"
  std::vector<std::string> files;
  std::uint64_t bytes = 0;
  std::uint64_t messages = 0;
  std::int64_t start_ns = 0, end_ns = 0;  // log times, ns since the epoch
  std::string compression;                // MCAP chunk compression ("zstd", "lz4", "none"; ", " between kinds)
  std::uint64_t chunks = 0;
  bool summary = false;                   // MCAP: read from the summary section (else a scan)
  std::vector<BagTopic> topics;           // sorted by name
  // What was read with a caveat (e.g. an MCAP file a crashed recorder left
  // without its footer, read up to its last complete record): one sentence
  // each, for the user (bag-info prints them; a log keeps them as notes).
  std::vector<std::string> warnings;
  // "Topic: /odom | Type: nav_msgs/msg/Odometry | Count: 1000 | ..." lines,
  // for messages that list what the bag has.
  std::string TopicList() const;
};

// True when `path` is a directory or a file whose first bytes are the MCAP
// magic or the SQLite header (whatever its extension).
bool IsBag(const std::string& path);
// What `path` is as a bag, by content (whatever its extension): "directory",
// "mcap", "sqlite3", "zstd" (a file that rosbag2 compressed whole), or ""
// when it is none of these (or cannot be opened).
std::string DetectBagKind(const std::string& path);

struct BagReadProgress {
  std::uint64_t bytes_done = 0, bytes_total = 0;
  std::uint64_t messages = 0;
};
using BagProgressCallback = std::function<void(const BagReadProgress&)>;

// What the bag holds. `key` names the config entry in messages.
BagInfo ReadBagInfo(const std::string& path, const std::string& key = "",
                    const BagProgressCallback& progress = {});

// Time stamps of a topic's messages.
enum class BagStamps {
  kAuto,     // header.stamp where the type has a std_msgs/Header `header`, else the log time
  kHeader,   // header.stamp (an error for types without one)
  kReceive,  // the bag's log time (when the recorder received the message)
};

template <>
struct EnumTable<BagStamps> {
  static constexpr EnumEntry<BagStamps> kEntries[] = {
      {BagStamps::kAuto, "auto", "header.stamp where the message type has a std_msgs/Header, else the log time"},
      {BagStamps::kHeader, "header", "header.stamp (an error for types without one)"},
      {BagStamps::kReceive, "receive", "the bag's log time (when the recorder received the message)"},
  };
};

struct BagSeriesRequest {
  std::string topic;
  // Numeric field paths to read; when empty (or an entry is ""), `defaults`
  // is looked up by the topic's type (normalised, e.g. "geometry_msgs/Twist").
  std::vector<std::string> fields;
  std::vector<std::pair<std::string, std::vector<std::string>>> defaults;
  // Names of the fields for messages (e.g. {"u_ref", "omega_ref"}) and the
  // config key they live under (e.g. "logs[0].fields").
  std::vector<std::string> field_names;
  std::string fields_key;
  std::string topic_key;  // e.g. "logs[0].topics.command"
  BagStamps stamps = BagStamps::kAuto;
  // Elements of a numeric array chosen by name (sensor_msgs/JointState's
  // position by its `name` strings): when `names` is set, `fields` is
  // ignored and the values read are array_field[i] for the i at which
  // names_field holds each of `names`, looked up in every message (an
  // absent name is a ConfigError at names_key listing the names there).
  std::vector<std::string> names;
  std::string names_field = "name", array_field = "position", names_key;
};

struct BagSeries {
  std::string topic, type;
  std::vector<std::string> fields;  // the paths read
  bool header_stamps = false;       // stamps are header.stamp (else the log time)
  std::vector<std::int64_t> stamp_ns;  // in the order of the bag's log time
  std::vector<std::vector<double>> values;  // values[field][message]
  std::string first_where;  // where the first message is ("message at byte offset 1234", "messages row id 1")
};

// Reads the requested topics' fields and stamps in one pass. Throws
// ConfigError for an unknown topic (the message lists the bag's topics with
// types and counts), a field the type does not have (it lists the type's
// numeric fields), a type without defaults and without `fields`, and bad
// data. Polls the cancellation flag (throws Cancelled).
std::vector<BagSeries> ReadBagSeries(const std::string& path, const std::vector<BagSeriesRequest>& requests,
                                     const std::string& key = "", const BagProgressCallback& progress = {},
                                     BagInfo* info = nullptr);

// ---- a bag as an identification log ----------------------------------------

struct BagLogOptions {
  std::string command_topic = "/cmd_vel";
  std::string odometry_topic = "/odom";
  // Field paths of u_ref, omega_ref (command) and u, omega (odometry); ""
  // takes the type's default: Twist linear.x / angular.z, TwistStamped
  // twist.linear.x / twist.angular.z, Odometry and TwistWithCovariance-
  // Stamped twist.twist.linear.x / twist.twist.angular.z.
  std::array<std::string, 4> fields;
  BagStamps stamps = BagStamps::kAuto;
  std::optional<std::array<double, 2>> window;  // s from the first command
  LogProgressCallback progress;
};

// The bag's command and odometry topics as a log: stamps sorted (header
// stamps need not arrive in order), repeated stamps dropped (the later
// message kept; noted), times in s from the first command (see
// FinishLogTimes, with the unit ns). `key` is the config entry ("logs[0]");
// errors name `key`.topics.command, `key`.fields.u, ... .
PlatformLog ReadBagLog(const std::string& path, const BagLogOptions& options, const std::string& key = "log");

// `ros2 bag info`-style text and a JSON object of the same.
std::string FormatBagInfo(const BagInfo& info);
std::string BagInfoJson(const BagInfo& info);

}  // namespace cleggtune
