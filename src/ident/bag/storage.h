// Private to the bag reader: the storage back ends (mcap_reader.cc,
// sqlite_bag.cc) hand raw CDR messages to bag.cc, which decodes them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cleggtune/ident/bag.h"

namespace cleggtune::bag {

struct TopicSchema {
  std::string type;             // as the bag names it, e.g. "nav_msgs/msg/Odometry"
  std::string encoding;         // schema encoding: "ros2msg" (or "" when the bag has none)
  std::string text;             // the definition
  std::string message_encoding; // "cdr"
};

struct MessageVisitor {
  // The topics wanted (names); messages of other topics are not delivered.
  std::vector<std::string> topics;
  // Called once per wanted topic before its first message.
  std::function<void(std::size_t topic, const TopicSchema& schema)> on_topic;
  // `where` locates the message for errors ("byte 1234" / "row 17").
  std::function<void(std::size_t topic, std::int64_t log_ns, const std::uint8_t* data, std::size_t size,
                     const std::string& where)>
      on_message;
  BagProgressCallback progress;
};

// Read `path` (one storage file). Fills `info` with every topic of the file
// (counts, log-time spans) and delivers the wanted topics' messages.
void ReadMcapFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info);
void ReadSqliteFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info);

// Decompression of MCAP chunks (chunk_compression.cc, the one file that
// uses libzstd and liblz4). Returns false with *error on failure.
bool DecompressChunk(const std::string& compression, const std::uint8_t* data, std::size_t size,
                     std::size_t uncompressed_size, std::vector<std::uint8_t>* out, std::string* error);

}  // namespace cleggtune::bag
