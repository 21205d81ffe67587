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
// (counts, log-time spans) and delivers the wanted topics' messages. With
// `contents` the file's bytes are those (a file that rosbag2 compressed
// whole, decompressed by DecompressFile); `path` then only names it.
void ReadMcapFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info,
                  const std::vector<std::uint8_t>* contents = nullptr);
void ReadSqliteFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info,
                    const std::vector<std::uint8_t>* contents = nullptr);

// Limits on what a bag may make us allocate. A chunk's declared uncompressed
// size is checked against them before anything is allocated: at most
// kMaxChunkBytes, and at most what its codec can physically expand the
// compressed bytes to (zstd: a 128 KiB block from a 4-byte RLE block; lz4:
// about 255 bytes per byte of a match run). A file compressed whole by
// rosbag2 (compression_mode: file) decompresses to at most
// kMaxDecompressedFileBytes.
inline constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;             // 1 GiB
inline constexpr std::uint64_t kMaxDecompressedFileBytes = 4ull << 30;  // 4 GiB
inline constexpr std::uint64_t kZstdMaxRatio = 32768;
inline constexpr std::uint64_t kLz4MaxRatio = 256;
inline constexpr std::uint64_t kCodecSlackBytes = 4096;  // frame headers, a tiny last block

// Decompression of MCAP chunks (chunk_compression.cc, the one file that
// uses libzstd and liblz4). Returns false with *error on failure, before
// allocating when the declared size exceeds the limits above.
bool DecompressChunk(const std::string& compression, const std::uint8_t* data, std::size_t size,
                     std::size_t uncompressed_size, std::vector<std::uint8_t>* out, std::string* error);

// A whole zstd-compressed file (rosbag2's `.mcap.zstd`, `.db3.zstd`),
// streamed, at most `max_bytes` out; polls the cancellation flag. Returns
// false with *error ("byte N of the compressed file: ...") on failure.
bool DecompressFile(int fd, std::uint64_t size, std::uint64_t max_bytes, std::vector<std::uint8_t>* out,
                    std::string* error);
inline constexpr std::uint8_t kZstdMagic[4] = {0x28, 0xB5, 0x2F, 0xFD};

}  // namespace cleggtune::bag
