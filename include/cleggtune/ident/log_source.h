// The log sources an identification study reads, as one table: each kind of
// file (a CSV log, an MCAP bag, a SQLite .db3 bag, a bag file that rosbag2
// compressed whole, a bag directory) with its name, how it is recognised,
// its config keys (the alternative of LogOptions it takes), how it is read
// into a PlatformLog, and how it is described in messages and progress.
//
// The study's reader, config.yaml's writer, `cleggtune keys`, summary.json
// and the CLI iterate over this table; none of them names a kind. A new
// source is an entry in src/ident/log_sources.cc and its reader (and, if it
// has keys of its own, its options in LogOptions and their keys in
// src/ident/log_source_keys.h).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

// The options of a log as its reader takes them, one alternative per set of
// config keys: a CSV log's columns and time unit (LogReadOptions), a bag's
// topics, fields and stamps (BagLogOptions). The window and the progress
// callback are set from the LogSource when it is read.
using LogOptions = std::variant<LogReadOptions, BagLogOptions>;

struct LogSource;

struct LogSourceType {
  std::string name;  // "csv", "mcap", "sqlite3", "zstd", "directory"
  // True when `path` is of this kind (by content, a directory, ...). The
  // table is tried in order; its last entry (CSV) takes every path.
  bool (*recognise)(const std::string& path) = nullptr;
  // The alternative of LogOptions (hence the config keys), with its defaults.
  LogOptions defaults;
  // In "'columns' is for <keys_for>; ..." when a key of this kind is given
  // for a file of another kind.
  std::string keys_for;
  // What a file of this kind is, after its path in those messages: "is read
  // as a CSV log (map its columns with `columns:`)".
  std::string is_what;
  // "a bag": "no such file or directory: P (a bag, as 'topics' says)".
  std::string noun;
  // What the reader counts in progress lines: "rows", "messages".
  std::string records;
  // Reads `source` (its options, window and key) into a log; throws what the
  // reader throws (ConfigError on bad input, Cancelled on Ctrl-C).
  PlatformLog (*read)(const LogSource& source, const LogProgressCallback& progress) = nullptr;
};

// The table, in the order kinds are tried.
const std::vector<LogSourceType>& LogSourceTypes();
// The first entry that recognises `path` (CSV when none does).
const LogSourceType& RecogniseLogSource(const std::string& path);
// The entry a log without a path takes (CSV).
const LogSourceType& DefaultLogSource();

// One entry of a study's `logs:`.
struct LogSource {
  std::string path;  // resolved against the study file
  std::string key;   // "logs[0]", for messages
  // What the file is (RecogniseLogSource), an entry of LogSourceTypes().
  const LogSourceType* type = &DefaultLogSource();
  // Its reader's options (the alternative of `type->defaults`).
  LogOptions options = DefaultLogSource().defaults;
  // [t0, t1] in s from the first command (every kind).
  std::optional<std::array<double, 2>> window;
  // Where the window is written (the study file and line), for the error of
  // a window that reaches past the log.
  std::string window_file;
  int window_line = 0;

  // The options as `T` (nullptr when the log is of another kind).
  template <typename T>
  const T* Options() const { return std::get_if<T>(&options); }
  template <typename T>
  T* Options() { return std::get_if<T>(&options); }
};

// Reads the log with its type's reader.
PlatformLog ReadLogSource(const LogSource& source, const LogProgressCallback& progress = {});

}  // namespace cleggtune
