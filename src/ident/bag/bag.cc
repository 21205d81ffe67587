// Bags as a whole (bag.h): the storage of a path (MCAP file, SQLite file,
// bag directory with metadata.yaml), decoding the wanted topics' fields, and
// the `bag-info` text.
#include "cleggtune/ident/bag.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/printable.h"
#include "ident/bag/ros2_message.h"
#include "ident/bag/storage.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

enum class Storage { kMcap, kSqlite, kUnknown };

struct Head {
  Storage storage = Storage::kUnknown;
  bool zstd = false;  // a zstd frame (rosbag2's file compression): the storage is inside
};

Head SniffBytes(const std::uint8_t* head, std::size_t n) {
  Head h;
  if (n >= 8 && std::memcmp(head, "\x89MCAP0\r\n", 8) == 0) h.storage = Storage::kMcap;
  else if (n >= 16 && std::memcmp(head, "SQLite format 3\0", 16) == 0) h.storage = Storage::kSqlite;
  else if (n >= 4 && std::memcmp(head, bag::kZstdMagic, 4) == 0) h.zstd = true;
  return h;
}

Head Sniff(const std::string& path) {
  InputFile f = InputFile::Open(path, "bag");
  std::uint8_t head[16] = {};
  const ssize_t n = ::pread(f.fd(), head, sizeof head, 0);
  return SniffBytes(head, n < 0 ? 0 : static_cast<std::size_t>(n));
}

struct StorageFile {
  std::string path;
  Storage storage = Storage::kUnknown;
  bool zstd = false;
};

struct BagLayout {
  std::vector<StorageFile> files;
  std::vector<BagTopic> metadata_topics;  // topics_with_message_count of metadata.yaml
};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// `relative` must name a file inside `dir` (no absolute path, no `..`, no
// link that leads out of it): metadata.yaml is input, and may be hostile.
std::string InsideBag(const std::string& dir, const std::string& relative, const std::string& meta,
                      const std::string& key) {
  auto refuse = [&](const std::string& why) -> std::string {
    throw ConfigError(meta, 0, key, "relative_file_paths entry '" + Printable(relative) + "' " + why +
                                        "; the storage files must be inside the bag directory");
  };
  if (relative.empty()) refuse("is empty");
  // (the path ends up in messages: no control characters in it)
  if (std::any_of(relative.begin(), relative.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    refuse("contains control characters");
  }
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) refuse("is an absolute path");
  for (const fs::path& part : rel) {
    if (part == "..") refuse("leaves the directory with '..'");
  }
  const fs::path joined = fs::path(dir) / rel;
  std::error_code ec;
  const fs::path base = fs::canonical(dir, ec);
  if (ec) throw ConfigError(dir, 0, key, "cannot resolve the bag directory: " + ec.message());
  const fs::path real = fs::weakly_canonical(joined, ec);
  if (ec) refuse("cannot be resolved (" + ec.message() + ")");
  const auto [b_end, r_end] = std::mismatch(base.begin(), base.end(), real.begin(), real.end());
  if (b_end != base.end() || r_end == real.end()) refuse("leads out of the directory through a link (to " + Printable(real.string()) + ")");
  return joined.string();
}

std::string Scalar(const YAML::Node& node) {
  return node && node.IsScalar() ? node.as<std::string>("") : std::string();
}

// The storage files of `path` in order, their storage, and (for a bag
// directory) the topics its metadata.yaml lists.
BagLayout StorageFiles(const std::string& path, const std::string& key) {
  std::error_code ec;
  BagLayout layout;
  if (fs::is_directory(path, ec)) {
    const std::string meta = (fs::path(path) / "metadata.yaml").string();
    if (!fs::exists(meta, ec)) {
      throw ConfigError(path, 0, key, "a directory given as a bag must hold the bag's metadata.yaml");
    }
    const std::string text = ReadConfigFile(meta, "bag metadata");
    try {
      const YAML::Node root = YAML::Load(text);
      const YAML::Node info = root.IsMap() ? root["rosbag2_bagfile_information"] : YAML::Node();
      if (!info || !info.IsMap()) {
        throw ConfigError(meta, 0, key, "not a rosbag2 metadata.yaml (no 'rosbag2_bagfile_information' map)");
      }
      const std::string storage = Scalar(info["storage_identifier"]);
      const std::string mode = Lower(Scalar(info["compression_mode"]));
      const std::string format = Scalar(info["compression_format"]);
      const bool file_compression = mode == "file";
      if (!mode.empty() && mode != "none" && !file_compression) {
        throw ConfigError(meta, 0, key, "compression_mode " + Printable(Scalar(info["compression_mode"])) +
                                            " (rosbag2 message compression) is not supported; decompress with "
                                            "`ros2 bag convert` or record with file compression or MCAP chunk "
                                            "compression");
      }
      if (file_compression && format != "zstd") {
        throw ConfigError(meta, 0, key, "compression_format '" + Printable(format) +
                                            "' of compression_mode FILE is not supported (only zstd)");
      }
      const Storage s = storage == "mcap" ? Storage::kMcap : storage == "sqlite3" ? Storage::kSqlite : Storage::kUnknown;
      if (s == Storage::kUnknown) {
        throw ConfigError(meta, 0, key, "storage_identifier '" + Printable(storage) + "' is not supported (mcap, sqlite3)");
      }
      const YAML::Node rel = info["relative_file_paths"];
      if (!rel || !rel.IsSequence() || rel.size() == 0) {
        throw ConfigError(meta, 0, key, "'relative_file_paths' lists no storage file");
      }
      std::set<std::string> seen;
      for (const YAML::Node& f : rel) {
        ThrowIfCancelled();
        const std::string name = Scalar(f);
        const std::string file = InsideBag(path, name, meta, key);
        if (!seen.insert(fs::path(name).lexically_normal().string()).second) {
          throw ConfigError(meta, 0, key, "relative_file_paths lists '" + Printable(name) + "' twice");
        }
        layout.files.push_back({file, s, file_compression});
      }
      const YAML::Node topics = info["topics_with_message_count"];
      if (topics && topics.IsSequence()) {
        for (const YAML::Node& t : topics) {
          const YAML::Node m = t.IsMap() ? t["topic_metadata"] : YAML::Node();
          if (!m || !m.IsMap() || Scalar(m["name"]).empty()) continue;
          layout.metadata_topics.push_back(
              BagTopic{Scalar(m["name"]), Scalar(m["type"]), Scalar(m["serialization_format"]), 0, 0, 0});
        }
      }
    } catch (const YAML::Exception& e) {
      throw ConfigError(meta, e.mark.line + 1, key, std::string("cannot parse: ") + Printable(e.msg));
    }
    return layout;
  }
  const Head h = Sniff(path);
  if (h.storage == Storage::kUnknown && !h.zstd) {
    throw ConfigError(path, 0, key, "neither an MCAP file nor an SQLite (rosbag2 .db3) file: its first bytes are "
                                    "neither magic");
  }
  layout.files.push_back({path, h.storage, h.zstd});
  return layout;
}

// A file that rosbag2 compressed whole: its bytes, decompressed (bounded by
// zstd's largest ratio and kMaxDecompressedFileBytes), and their storage.
std::vector<std::uint8_t> Decompressed(const StorageFile& file, const std::string& key, BagInfo* info,
                                       Storage* storage) {
  InputFile in = InputFile::Open(file.path, "bag");
  std::uint8_t magic[4] = {};
  if (::pread(in.fd(), magic, 4, 0) != 4 || std::memcmp(magic, bag::kZstdMagic, 4) != 0) {
    throw ConfigError(file.path, 0, key, "byte offset 0: not a zstd file (the metadata says compression_mode FILE, "
                                         "compression_format zstd)");
  }
  const std::uint64_t most =
      std::min<std::uint64_t>(bag::kMaxDecompressedFileBytes, in.size() * bag::kZstdMaxRatio + bag::kCodecSlackBytes);
  std::vector<std::uint8_t> bytes;
  std::string error;
  if (!bag::DecompressFile(in.fd(), in.size(), most, &bytes, &error)) {
    throw ConfigError(file.path, 0, key, "zstd file compression: " + error);
  }
  info->bytes += in.size();
  const Head h = SniffBytes(bytes.data(), bytes.size());
  if (h.storage == Storage::kUnknown || (file.storage != Storage::kUnknown && h.storage != file.storage)) {
    throw ConfigError(file.path, 0, key, "the decompressed file is not " +
                                             std::string(file.storage == Storage::kSqlite ? "an SQLite"
                                                         : file.storage == Storage::kMcap ? "an MCAP"
                                                                                          : "an MCAP or SQLite") +
                                             " file (its first bytes)");
  }
  *storage = h.storage;
  return bytes;
}

void ReadAll(const std::string& path, const std::string& key, const bag::MessageVisitor& visitor, BagInfo* info) {
  info->path = path;
  const BagLayout layout = StorageFiles(path, key);
  for (const StorageFile& file : layout.files) {
    std::vector<std::uint8_t> contents;
    Storage storage = file.storage;
    if (file.zstd) contents = Decompressed(file, key, info, &storage);
    const std::vector<std::uint8_t>* bytes = file.zstd ? &contents : nullptr;
    if (storage == Storage::kMcap) bag::ReadMcapFile(file.path, key, visitor, info, bytes);
    else bag::ReadSqliteFile(file.path, key, visitor, info, bytes);
  }
  // Topics the metadata lists and no file has a message of (as `ros2 bag
  // info` lists them), after the files' own.
  std::vector<BagTopic> all = std::move(info->topics);
  all.insert(all.end(), layout.metadata_topics.begin(), layout.metadata_topics.end());
  const std::size_t from_files = all.size() - layout.metadata_topics.size();
  // Topics of several files merge by name; one name, one type.
  std::vector<BagTopic> merged;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const BagTopic& t = all[i];
    const auto [at, added] = index.emplace(t.name, merged.size());
    if (added) {
      merged.push_back(t);
      continue;
    }
    if (i >= from_files) continue;  // (the metadata's entry of a topic a file has)
    BagTopic& m = merged[at->second];
    if (!t.type.empty() && !m.type.empty() && t.type != m.type) {
      throw ConfigError(path, 0, key, "topic " + Printable(t.name) + " has two message types in the bag's files, " +
                                          Printable(m.type) + " and " + Printable(t.type) + "; not read");
    }
    if (t.count > 0) {
      m.first_ns = m.count ? std::min(m.first_ns, t.first_ns) : t.first_ns;
      m.last_ns = std::max(m.last_ns, t.last_ns);
    }
    m.count += t.count;
  }
  std::sort(merged.begin(), merged.end(), [](const BagTopic& a, const BagTopic& b) { return a.name < b.name; });
  info->topics = std::move(merged);
}

std::string Seconds(std::int64_t ns) {
  std::ostringstream s;
  s << ns / 1000000000 << "." << std::setw(9) << std::setfill('0') << (ns % 1000000000);
  return s.str();
}

struct TopicDecoder {
  const BagSeriesRequest* request = nullptr;
  BagSeries* series = nullptr;
  bag::MsgSchema schema;
  std::unique_ptr<bag::CdrFieldReader> reader;
  std::vector<double> values;
  bool ready = false;
  std::vector<std::string> names;  // requests by name: the names the reader was built for
};

// For a request by name: the names of this message, and (when they are not
// those of the previous message) the reader of the elements at those names.
void SelectByName(const std::string& path, const std::string& key, const std::string& where, const std::uint8_t* data,
                  std::size_t size, TopicDecoder* d) {
  const BagSeriesRequest& r = *d->request;
  std::vector<std::string> names;
  std::string error;
  const std::string at = r.names_key.empty() ? key : r.names_key;
  if (!bag::ExtractStrings(d->schema, r.names_field, data, size, &names, &error)) {
    throw ConfigError(path, 0, at, where + ": topic " + Printable(r.topic) + " (" + Printable(d->series->type) +
                                       "): cannot read its " + r.names_field + " strings: " + error);
  }
  if (d->reader && names == d->names) return;
  std::vector<std::string> paths;
  for (const std::string& wanted : r.names) {
    const auto it = std::find(names.begin(), names.end(), wanted);
    if (it == names.end()) {
      std::string listed;
      for (const std::string& n : names) listed += (listed.empty() ? "'" : ", '") + Printable(n) + "'";
      throw ConfigError(path, 0, at, where + ": topic " + Printable(r.topic) + " has no " + r.names_field + " '" +
                                         Printable(wanted) + "'; its " + r.names_field + "s: " +
                                         (listed.empty() ? "none" : listed));
    }
    paths.push_back(r.array_field + "[" + std::to_string(it - names.begin()) + "]");
  }
  d->series->fields = paths;
  if (d->series->header_stamps) {
    paths.push_back("header.stamp.sec");
    paths.push_back("header.stamp.nanosec");
  }
  try {
    d->reader = std::make_unique<bag::CdrFieldReader>(d->schema, paths);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path, 0, at, "topic " + Printable(r.topic) + ": " + e.what());
  }
  d->values.resize(paths.size());
  d->names = std::move(names);
}

}  // namespace

double BagTopic::Rate() const {
  if (count < 2 || last_ns <= first_ns) return 0.0;
  return static_cast<double>(count - 1) / (1e-9 * static_cast<double>(last_ns - first_ns));
}

std::string BagInfo::TopicList() const {
  std::ostringstream s;
  constexpr std::size_t kListed = 20;  // (a bag may have 65535 topics: messages stay short)
  for (std::size_t i = 0; i < topics.size() && i < kListed; ++i) {
    const BagTopic& t = topics[i];
    s << "\n  Topic: " << Printable(t.name) << " | Type: " << Printable(t.type) << " | Count: " << t.count;
    if (t.Rate() > 0) s << " | Rate: " << std::setprecision(4) << t.Rate() << " Hz";
  }
  if (topics.size() > kListed) s << "\n  ... and " << topics.size() - kListed << " more topics";
  return s.str();
}

std::string DetectBagKind(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "directory";
  if (!fs::is_regular_file(path, ec)) return "";
  try {
    const Head h = Sniff(path);
    if (h.storage == Storage::kMcap) return "mcap";
    if (h.storage == Storage::kSqlite) return "sqlite3";
    return h.zstd ? "zstd" : "";
  } catch (const ConfigError&) {
    return "";
  }
}

bool IsBag(const std::string& path) { return !DetectBagKind(path).empty(); }

BagInfo ReadBagInfo(const std::string& path, const std::string& key, const BagProgressCallback& progress) {
  BagInfo info;
  bag::MessageVisitor visitor;
  visitor.progress = progress;
  ReadAll(path, key, visitor, &info);
  return info;
}

std::vector<BagSeries> ReadBagSeries(const std::string& path, const std::vector<BagSeriesRequest>& requests,
                                     const std::string& key, const BagProgressCallback& progress, BagInfo* info_out) {
  std::vector<BagSeries> series(requests.size());
  std::vector<TopicDecoder> decoders(requests.size());
  bag::MessageVisitor visitor;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    visitor.topics.push_back(requests[i].topic);
    decoders[i].request = &requests[i];
    decoders[i].series = &series[i];
    series[i].topic = requests[i].topic;
  }
  visitor.progress = progress;
  visitor.on_topic = [&](std::size_t i, const bag::TopicSchema& ts) {
    TopicDecoder& d = decoders[i];
    const BagSeriesRequest& r = *d.request;
    const std::string where = r.topic_key.empty() ? key : r.topic_key;
    if (d.ready) return;
    if (ts.message_encoding != "cdr") {
      throw ConfigError(path, 0, where, "topic " + Printable(r.topic) + " is encoded as '" +
                                            Printable(ts.message_encoding) + "'; only ROS 2 CDR is read");
    }
    std::string text = ts.text;
    if (text.empty()) text = bag::BuiltinDefinition(ts.type);
    if (text.empty()) {
      throw ConfigError(path, 0, where, "the bag carries no message definition of " + Printable(ts.type) + " (topic " +
                                            Printable(r.topic) + ") and it is not one of the built-in standard types");
    }
    if (!ts.text.empty() && ts.encoding != "ros2msg") {
      throw ConfigError(path, 0, where, "topic " + Printable(r.topic) + ": schema encoding '" + Printable(ts.encoding) +
                                            "' is not read (only ros2msg; record with the default rosbag2 settings)");
    }
    try {
      d.schema = bag::ParseRos2Msg(ts.type, text);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(path, 0, where, "the message definition of " + Printable(ts.type) + " (topic " +
                                            Printable(r.topic) + "): " + e.what());
    }
    if (!r.names.empty()) {
      // Chosen by name in each message (on_message builds the reader).
      bool header = false;
      if (r.stamps == BagStamps::kHeader || r.stamps == BagStamps::kAuto) header = d.schema.HasHeader();
      d.series->type = ts.type;
      d.series->header_stamps = header;
      d.series->values.assign(r.names.size(), {});
      d.ready = true;
      return;
    }
    // Fields not given ("" or none at all) come from the type's defaults.
    std::vector<std::string> fields = r.fields;
    const bool any_missing = fields.empty() || std::any_of(fields.begin(), fields.end(),
                                                           [](const std::string& f) { return f.empty(); });
    if (any_missing) {
      const std::string type = bag::NormaliseTypeName(ts.type);
      std::vector<std::string> defaults;
      for (const auto& [t, f] : r.defaults) {
        if (bag::NormaliseTypeName(t) == type) defaults = f;
      }
      if (fields.empty()) fields.assign(defaults.size(), "");
      bool ok = !defaults.empty() && defaults.size() == fields.size();
      for (std::size_t f = 0; ok && f < fields.size(); ++f) {
        if (fields[f].empty()) fields[f] = defaults[f];
      }
      if (!ok) {
        throw ConfigError(path, 0, r.fields_key.empty() ? where : r.fields_key,
                          "topic " + Printable(r.topic) + " is a " + Printable(ts.type) +
                              ", which has no default fields; name them (numeric fields: " +
                              d.schema.NumericPathListing() + ")");
      }
    }
    for (std::size_t f = 0; f < fields.size(); ++f) {
      try {
        bag::CdrFieldReader check(d.schema, {fields[f]});
      } catch (const std::invalid_argument& e) {
        const std::string field_key =
            r.fields_key.empty() ? where : r.fields_key + (f < r.field_names.size() ? "." + r.field_names[f] : "");
        throw ConfigError(path, 0, field_key, "topic " + Printable(r.topic) + ": " + e.what());
      }
    }
    bool header = false;
    if (r.stamps == BagStamps::kHeader || r.stamps == BagStamps::kAuto) header = d.schema.HasHeader();
    if (r.stamps == BagStamps::kHeader && !header) {
      throw ConfigError(path, 0, where, "stamps: header, but topic " + Printable(r.topic) + " (" + Printable(ts.type) +
                                            ") has no std_msgs/Header 'header' with stamp.sec (int32) and "
                                            "stamp.nanosec (uint32); use stamps: receive");
    }
    std::vector<std::string> paths = fields;
    if (header) {
      paths.push_back("header.stamp.sec");
      paths.push_back("header.stamp.nanosec");
    }
    try {
      d.reader = std::make_unique<bag::CdrFieldReader>(d.schema, paths);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(path, 0, where, "topic " + Printable(r.topic) + ": " + e.what());
    }
    d.values.resize(paths.size());
    d.series->type = ts.type;
    d.series->fields = fields;
    d.series->header_stamps = header;
    d.series->values.assign(fields.size(), {});
    d.ready = true;
  };
  visitor.on_message = [&](std::size_t i, std::int64_t log_ns, const std::uint8_t* data, std::size_t size,
                           const std::string& where) {
    TopicDecoder& d = decoders[i];
    std::string error;
    if (!d.request->names.empty()) SelectByName(path, key, where, data, size, &d);
    if (!d.reader->Extract(data, size, d.values.data(), &error)) {
      throw ConfigError(path, 0, key, where + ": topic " + Printable(d.request->topic) + " (" +
                                          Printable(d.series->type) + "): cannot decode the CDR message: " + error);
    }
    if (d.series->stamp_ns.empty()) d.series->first_where = where;
    const std::size_t nf = d.series->fields.size();
    for (std::size_t f = 0; f < nf; ++f) d.series->values[f].push_back(d.values[f]);
    std::int64_t stamp = log_ns;
    if (d.series->header_stamps) {
      // (HasHeader: sec is an int32, nanosec a uint32, so both convert exactly)
      const double sec = d.values[nf], nanosec = d.values[nf + 1];
      if (sec < 0 || nanosec >= 1e9) {
        const BagSeriesRequest& r = *d.request;
        throw ConfigError(path, 0, r.topic_key.empty() ? key : r.topic_key,
                          where + ": topic " + Printable(r.topic) + ": header.stamp sec " +
                              std::to_string(static_cast<std::int64_t>(sec)) + " nanosec " +
                              std::to_string(static_cast<std::int64_t>(nanosec)) +
                              " is not a time (sec must be >= 0, nanosec < 1000000000)");
      }
      stamp = static_cast<std::int64_t>(sec) * 1000000000 + static_cast<std::int64_t>(nanosec);
    }
    d.series->stamp_ns.push_back(stamp);
  };
  BagInfo info;
  ReadAll(path, key, visitor, &info);
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const BagSeriesRequest& r = requests[i];
    const bool known = std::any_of(info.topics.begin(), info.topics.end(),
                                   [&](const BagTopic& t) { return t.name == r.topic; });
    if (!known) {
      throw ConfigError(path, 0, r.topic_key.empty() ? key : r.topic_key,
                        "the bag has no topic '" + Printable(r.topic) + "'; its topics:" + info.TopicList());
    }
    if (series[i].stamp_ns.empty()) {
      throw ConfigError(path, 0, r.topic_key.empty() ? key : r.topic_key,
                        "topic '" + Printable(r.topic) + "' has no messages in the bag; its topics:" + info.TopicList());
    }
  }
  if (info_out) *info_out = std::move(info);
  return series;
}

namespace {
// (end - start) in s: exact in integers (stamps of 1.7e18 ns have a
// resolution of 256 ns as doubles), without signed overflow whatever the
// stamps.
double DurationS(const BagInfo& info) {
  std::int64_t ns = 0;
  if (__builtin_sub_overflow(info.end_ns, info.start_ns, &ns)) {
    return 1e-9 * (static_cast<double>(info.end_ns) - static_cast<double>(info.start_ns));
  }
  return 1e-9 * static_cast<double>(ns);
}
}  // namespace

// Every string from the bag goes through Printable: a topic named
// "\x1b]0;..." must not retitle the terminal.
std::string FormatBagInfo(const BagInfo& info) {
  std::ostringstream s;
  const double duration = DurationS(info);
  s << "Files:             ";
  for (std::size_t i = 0; i < info.files.size(); ++i) s << (i ? "\n                   " : "") << Printable(info.files[i]);
  s << "\nBag size:          " << std::fixed << std::setprecision(1) << static_cast<double>(info.bytes) / 1024.0
    << " KiB\nStorage id:        " << info.storage;
  if (info.storage == "mcap") {
    s << " (" << info.chunks << " chunk" << (info.chunks == 1 ? "" : "s") << ", compression "
      << (info.compression.empty() ? "none" : Printable(info.compression)) << ", "
      << (info.summary ? "summary and indexes" : "no summary: scanned") << ")";
  }
  s << "\nDuration:          " << std::setprecision(9) << duration << " s"
    << "\nStart:             " << Seconds(info.start_ns) << " s (since the epoch)"
    << "\nEnd:               " << Seconds(info.end_ns) << " s (since the epoch)"
    << "\nMessages:          " << info.messages << "\nTopic information:";
  std::size_t name_w = 0, type_w = 0;
  std::vector<std::pair<std::string, std::string>> shown;
  for (const BagTopic& t : info.topics) {
    shown.emplace_back(Printable(t.name), Printable(t.type));
    name_w = std::max(name_w, shown.back().first.size());
    type_w = std::max(type_w, shown.back().second.size());
  }
  for (std::size_t i = 0; i < info.topics.size(); ++i) {
    const BagTopic& t = info.topics[i];
    s << (i == 0 ? " " : "\n                   ") << "Topic: " << std::left << std::setw(static_cast<int>(name_w))
      << shown[i].first << " | Type: " << std::setw(static_cast<int>(type_w)) << shown[i].second << std::right
      << " | Count: " << t.count << " | Rate: " << std::setprecision(2) << t.Rate()
      << " Hz | Serialization Format: " << Printable(t.serialization_format);
  }
  s << "\n";
  return s.str();
}

std::string BagInfoJson(const BagInfo& info) {
  nlohmann::json j;
  j["path"] = info.path;
  j["files"] = info.files;
  j["storage"] = info.storage;
  j["bytes"] = info.bytes;
  j["messages"] = info.messages;
  j["start_ns"] = info.start_ns;
  j["end_ns"] = info.end_ns;
  j["duration_s"] = DurationS(info);
  if (info.storage == "mcap") {
    j["chunks"] = info.chunks;
    j["compression"] = info.compression;
    j["summary"] = info.summary;
  }
  j["topics"] = nlohmann::json::array();
  for (const BagTopic& t : info.topics) {
    j["topics"].push_back({{"name", t.name},
                           {"type", t.type},
                           {"count", t.count},
                           {"first_ns", t.first_ns},
                           {"last_ns", t.last_ns},
                           {"rate_hz", t.Rate()},
                           {"serialization_format", t.serialization_format}});
  }
  j["warnings"] = info.warnings;
  // JSON escapes control characters itself; bytes that are not UTF-8 become
  // U+FFFD instead of an exception.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace cleggtune
