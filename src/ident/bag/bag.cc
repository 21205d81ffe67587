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
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "ident/bag/ros2_message.h"
#include "ident/bag/storage.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

enum class Storage { kMcap, kSqlite, kUnknown };

Storage Sniff(const std::string& path) {
  InputFile f = InputFile::Open(path, "bag");
  char head[16] = {};
  const ssize_t n = ::pread(f.fd(), head, sizeof head, 0);
  if (n >= 8 && std::memcmp(head, "\x89MCAP0\r\n", 8) == 0) return Storage::kMcap;
  if (n >= 16 && std::memcmp(head, "SQLite format 3\0", 16) == 0) return Storage::kSqlite;
  return Storage::kUnknown;
}

// The storage files of `path` in order, and their storage.
std::vector<std::pair<std::string, Storage>> StorageFiles(const std::string& path, const std::string& key) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const std::string meta = (fs::path(path) / "metadata.yaml").string();
    if (!fs::exists(meta, ec)) {
      throw ConfigError(path, 0, key, "a directory given as a bag must hold the bag's metadata.yaml");
    }
    const std::string text = ReadConfigFile(meta, "bag metadata");
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(meta, e.mark.line + 1, key, std::string("cannot parse: ") + e.msg);
    }
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) {
      throw ConfigError(meta, 0, key, "not a rosbag2 metadata.yaml (no 'rosbag2_bagfile_information' map)");
    }
    const std::string storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>("") : "";
    const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>("") : "";
    if (!mode.empty() && mode != "NONE") {
      throw ConfigError(meta, 0, key, "compression_mode " + mode + " (rosbag2 file or message compression) is not "
                                          "supported; decompress with `ros2 bag convert` or record to MCAP with chunk "
                                          "compression");
    }
    std::vector<std::pair<std::string, Storage>> files;
    const YAML::Node rel = info["relative_file_paths"];
    if (!rel || !rel.IsSequence() || rel.size() == 0) {
      throw ConfigError(meta, 0, key, "'relative_file_paths' lists no storage file");
    }
    for (const YAML::Node& f : rel) {
      const std::string file = (fs::path(path) / f.as<std::string>("")).string();
      Storage s = storage == "mcap" ? Storage::kMcap : storage == "sqlite3" ? Storage::kSqlite : Storage::kUnknown;
      if (s == Storage::kUnknown) {
        throw ConfigError(meta, 0, key, "storage_identifier '" + storage + "' is not supported (mcap, sqlite3)");
      }
      files.emplace_back(file, s);
    }
    return files;
  }
  const Storage s = Sniff(path);
  if (s == Storage::kUnknown) {
    throw ConfigError(path, 0, key, "neither an MCAP file nor an SQLite (rosbag2 .db3) file: its first bytes are "
                                    "neither magic");
  }
  return {{path, s}};
}

void ReadAll(const std::string& path, const std::string& key, const bag::MessageVisitor& visitor, BagInfo* info) {
  info->path = path;
  for (const auto& [file, storage] : StorageFiles(path, key)) {
    if (storage == Storage::kMcap) bag::ReadMcapFile(file, key, visitor, info);
    else bag::ReadSqliteFile(file, key, visitor, info);
  }
  // Topics of several files merge by name.
  std::vector<BagTopic> merged;
  for (const BagTopic& t : info->topics) {
    auto it = std::find_if(merged.begin(), merged.end(), [&](const BagTopic& m) { return m.name == t.name; });
    if (it == merged.end()) {
      merged.push_back(t);
    } else {
      if (t.count > 0) {
        it->first_ns = it->count ? std::min(it->first_ns, t.first_ns) : t.first_ns;
        it->last_ns = std::max(it->last_ns, t.last_ns);
      }
      it->count += t.count;
    }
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
};

}  // namespace

double BagTopic::Rate() const {
  if (count < 2 || last_ns <= first_ns) return 0.0;
  return static_cast<double>(count - 1) / (1e-9 * static_cast<double>(last_ns - first_ns));
}

std::string BagInfo::TopicList() const {
  std::ostringstream s;
  for (const BagTopic& t : topics) {
    s << "\n  Topic: " << t.name << " | Type: " << t.type << " | Count: " << t.count;
    if (t.Rate() > 0) s << " | Rate: " << std::setprecision(4) << t.Rate() << " Hz";
  }
  return s.str();
}

bool IsBag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    return Sniff(path) != Storage::kUnknown;
  } catch (const ConfigError&) {
    return false;
  }
}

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
      throw ConfigError(path, 0, where, "topic " + r.topic + " is encoded as '" + ts.message_encoding +
                                            "'; only ROS 2 CDR is read");
    }
    std::string text = ts.text;
    if (text.empty()) text = bag::BuiltinDefinition(ts.type);
    if (text.empty()) {
      throw ConfigError(path, 0, where, "the bag carries no message definition of " + ts.type + " (topic " + r.topic +
                                            ") and it is not one of the built-in standard types");
    }
    if (!ts.text.empty() && ts.encoding != "ros2msg") {
      throw ConfigError(path, 0, where, "topic " + r.topic + ": schema encoding '" + ts.encoding +
                                            "' is not read (only ros2msg; record with the default rosbag2 settings)");
    }
    try {
      d.schema = bag::ParseRos2Msg(ts.type, text);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(path, 0, where, "the message definition of " + ts.type + " (topic " + r.topic + "): " + e.what());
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
        std::string list;
        for (const std::string& p : d.schema.NumericPaths()) list += (list.empty() ? "" : ", ") + p;
        throw ConfigError(path, 0, r.fields_key.empty() ? where : r.fields_key,
                          "topic " + r.topic + " is a " + ts.type + ", which has no default fields; name them (" +
                              "numeric fields: " + list + ")");
      }
    }
    for (std::size_t f = 0; f < fields.size(); ++f) {
      try {
        bag::CdrFieldReader check(d.schema, {fields[f]});
      } catch (const std::invalid_argument& e) {
        const std::string field_key =
            r.fields_key.empty() ? where : r.fields_key + (f < r.field_names.size() ? "." + r.field_names[f] : "");
        throw ConfigError(path, 0, field_key, "topic " + r.topic + ": " + e.what());
      }
    }
    bool header = false;
    if (r.stamps == BagStamps::kHeader || r.stamps == BagStamps::kAuto) header = d.schema.HasHeader();
    if (r.stamps == BagStamps::kHeader && !header) {
      throw ConfigError(path, 0, where, "stamps: header, but topic " + r.topic + " (" + ts.type +
                                            ") has no std_msgs/Header 'header'; use stamps: receive");
    }
    std::vector<std::string> paths = fields;
    if (header) {
      paths.push_back("header.stamp.sec");
      paths.push_back("header.stamp.nanosec");
    }
    d.reader = std::make_unique<bag::CdrFieldReader>(d.schema, paths);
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
    if (!d.reader->Extract(data, size, d.values.data(), &error)) {
      throw ConfigError(path, 0, key, where + ": topic " + d.request->topic + " (" + d.series->type +
                                          "): cannot decode the CDR message: " + error);
    }
    const std::size_t nf = d.series->fields.size();
    for (std::size_t f = 0; f < nf; ++f) d.series->values[f].push_back(d.values[f]);
    std::int64_t stamp = log_ns;
    if (d.series->header_stamps) {
      stamp = static_cast<std::int64_t>(d.values[nf]) * 1000000000 + static_cast<std::int64_t>(d.values[nf + 1]);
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
                        "the bag has no topic '" + r.topic + "'; its topics:" + info.TopicList());
    }
    if (series[i].stamp_ns.empty()) {
      throw ConfigError(path, 0, r.topic_key.empty() ? key : r.topic_key,
                        "topic '" + r.topic + "' has no messages in the bag; its topics:" + info.TopicList());
    }
  }
  if (info_out) *info_out = std::move(info);
  return series;
}

std::string FormatBagInfo(const BagInfo& info) {
  std::ostringstream s;
  const double duration = 1e-9 * static_cast<double>(info.end_ns - info.start_ns);
  s << "Files:             ";
  for (std::size_t i = 0; i < info.files.size(); ++i) s << (i ? "\n                   " : "") << info.files[i];
  s << "\nBag size:          " << std::fixed << std::setprecision(1) << static_cast<double>(info.bytes) / 1024.0
    << " KiB\nStorage id:        " << info.storage;
  if (info.storage == "mcap") {
    s << " (" << info.chunks << " chunk" << (info.chunks == 1 ? "" : "s") << ", compression "
      << (info.compression.empty() ? "none" : info.compression) << ", "
      << (info.summary ? "summary and indexes" : "no summary: scanned") << ")";
  }
  s << "\nDuration:          " << std::setprecision(9) << duration << " s"
    << "\nStart:             " << Seconds(info.start_ns) << " s (since the epoch)"
    << "\nEnd:               " << Seconds(info.end_ns) << " s (since the epoch)"
    << "\nMessages:          " << info.messages << "\nTopic information:";
  std::size_t name_w = 0, type_w = 0;
  for (const BagTopic& t : info.topics) {
    name_w = std::max(name_w, t.name.size());
    type_w = std::max(type_w, t.type.size());
  }
  for (const BagTopic& t : info.topics) {
    s << (&t == &info.topics.front() ? " " : "\n                   ") << "Topic: " << std::left << std::setw(name_w)
      << t.name << " | Type: " << std::setw(type_w) << t.type << std::right << " | Count: " << t.count
      << " | Rate: " << std::setprecision(2) << t.Rate() << " Hz | Serialization Format: " << t.serialization_format;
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
  j["duration_s"] = 1e-9 * static_cast<double>(info.end_ns - info.start_ns);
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
  return j.dump(2) + "\n";
}

}  // namespace cleggtune
