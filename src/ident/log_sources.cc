// The table of log sources (cleggtune/ident/log_source.h). An entry names a
// kind of file, recognises it, gives the options (hence the config keys,
// src/ident/log_source_keys.h) its reader takes, the words messages and
// progress lines use, and its reader.
#include "cleggtune/ident/log_source.h"

#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {
namespace {

PlatformLog ReadCsvSource(const LogSource& s, const LogProgressCallback& progress) {
  LogReadOptions options = *s.Options<LogReadOptions>();
  options.window = s.window;
  options.progress = progress;
  return ReadPlatformLog(s.path, options, s.key);
}

// Every kind of bag has the same keys and one reader (ident/bag/bag_log.cc),
// which finds the storage again by content.
PlatformLog ReadBagSource(const LogSource& s, const LogProgressCallback& progress) {
  BagLogOptions options = *s.Options<BagLogOptions>();
  options.window = s.window;
  options.progress = progress;
  return ReadBagLog(s.path, options, s.key);
}

LogSourceType BagSource(std::string name, bool (*recognise)(const std::string&)) {
  LogSourceType t;
  t.name = std::move(name);
  t.recognise = recognise;
  t.defaults = BagLogOptions{};
  t.keys_for = "ROS 2 bags";
  t.is_what =
      "is a ROS 2 bag (name its topics: {command: ..., odometry: ...}, and optionally fields and stamps; bag "
      "stamps are nanoseconds)";
  t.noun = "a bag";
  t.records = "messages";
  t.read = ReadBagSource;
  return t;
}

std::vector<LogSourceType> MakeTable() {
  std::vector<LogSourceType> table;
  // MCAP files, rosbag2's default storage (by the magic "\x89MCAP0\r\n").
  table.push_back(BagSource("mcap", [](const std::string& p) { return DetectBagKind(p) == "mcap"; }));
  // rosbag2's SQLite3 storage, a .db3 (by the header "SQLite format 3").
  table.push_back(BagSource("sqlite3", [](const std::string& p) { return DetectBagKind(p) == "sqlite3"; }));
  // A storage file that rosbag2 compressed whole (a zstd frame).
  table.push_back(BagSource("zstd", [](const std::string& p) { return DetectBagKind(p) == "zstd"; }));
  // A bag directory: metadata.yaml names the storage and its files.
  table.push_back(BagSource("directory", [](const std::string& p) { return DetectBagKind(p) == "directory"; }));
  // Anything else is read as a CSV log (a missing file, too: its reader says so).
  LogSourceType csv;
  csv.name = "csv";
  csv.recognise = [](const std::string&) { return true; };
  csv.defaults = LogReadOptions{};
  csv.keys_for = "CSV logs";
  csv.is_what = "is read as a CSV log (map its columns with `columns:`)";
  csv.noun = "a CSV log";
  csv.records = "rows";
  csv.read = ReadCsvSource;
  table.push_back(std::move(csv));
  return table;
}

}  // namespace

const std::vector<LogSourceType>& LogSourceTypes() {
  static const std::vector<LogSourceType> table = MakeTable();
  return table;
}

const LogSourceType& RecogniseLogSource(const std::string& path) {
  for (const LogSourceType& type : LogSourceTypes()) {
    if (type.recognise(path)) return type;
  }
  return DefaultLogSource();
}

const LogSourceType& DefaultLogSource() { return LogSourceTypes().back(); }

namespace {

std::string Seconds(double s) {
  std::ostringstream text;
  text << std::setprecision(6) << s;
  return text.str();
}

}  // namespace

// A window is the part of the log the user says the experiment is: one that
// reaches past the log's end (by more than one measurement interval) was
// written for another log or another unit, and a fit of what is left is not
// what was asked. An error, not a clip: the fix (the right log, or the
// window the log has) is the user's to choose.
PlatformLog ReadLogSource(const LogSource& source, const LogProgressCallback& progress) {
  PlatformLog log = source.type->read(source, progress);
  if (source.window) {
    const auto [t0, t1] = *source.window;
    const auto [first, last] = log.time.span;
    if (t1 > last + log.time.median_interval) {
      throw ConfigError(source.window_file, source.window_line, source.key + ".window",
                        "window [" + Seconds(t0) + ", " + Seconds(t1) + "] s reaches past the end of the log " +
                            source.path + ": its measurements span [" + Seconds(first) + ", " + Seconds(last) +
                            "] s from the first command; give a window inside that span (or leave `window` out "
                            "to use the whole log)");
    }
  }
  return log;
}

}  // namespace cleggtune
