// MCAP reader (https://mcap.dev/spec, format version 0): records are
// opcode (u8), length (u64 LE), content; the file is magic, Header, data
// section (Schema, Channel, Message, Chunk, MessageIndex, ... records),
// DataEnd, summary section (Schema, Channel, Statistics, ChunkIndex, ...),
// summary offsets, Footer (summary_start, summary_offset_start, crc), magic.
//
// With a summary (Footer.summary_start != 0) the reader takes the topics,
// counts and time span from it, reads only the chunks that hold a wanted
// channel (ChunkIndex.message_index_offsets) and the per-channel time spans
// from the MessageIndex records. Without one (a writer without indexes) it
// scans the file record by record. The file is read with pread, a record or
// chunk at a time, never whole.
//
// A file without its footer and end magic (a recorder that crashed or was
// killed) is read up to its last complete record, with a warning in
// BagInfo::warnings: the chunks before the cut are whole (their CRCs are
// checked), so the recording up to the crash is usable as it is.
//
// Hostile files: every offset and length is checked against the bytes the
// file (or the record, or the chunk) holds before it is used; chunk indexes
// may not overlap and MessageIndex records are read once each, so the work is
// bounded by the file's size; a chunk's uncompressed size is bounded before
// allocation (storage.h); ids are immutable (a Schema or Channel record that
// redefines an id differently is corrupt) and a topic has one message type;
// log times beyond INT64_MAX ns (year 2262) are refused.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <map>
#include <optional>
#include <set>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/printable.h"
#include "ident/bag/storage.h"

namespace cleggtune::bag {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kDataEnd = 0x0F,
};
constexpr std::uint64_t kRecordHeader = 9;  // opcode + length
// The smallest Chunk record: header, 3 x u64, u32 crc, compression (u32
// length), records (u64 length).
constexpr std::uint64_t kMinChunkRecord = kRecordHeader + 8 + 8 + 8 + 4 + 4 + 8;
constexpr std::uint64_t kMaxLogTime = static_cast<std::uint64_t>(INT64_MAX);
constexpr std::uint64_t kPollEvery = 4096;  // records between cancellation polls

const char* OpcodeName(std::uint8_t op) {
  switch (op) {
    case kHeader: return "Header";
    case kFooter: return "Footer";
    case kSchema: return "Schema";
    case kChannel: return "Channel";
    case kMessage: return "Message";
    case kChunk: return "Chunk";
    case kMessageIndex: return "MessageIndex";
    case kChunkIndex: return "ChunkIndex";
    case kStatistics: return "Statistics";
    case kDataEnd: return "DataEnd";
    default: return "record";
  }
}

// CRC-32 (IEEE 802.3, reflected 0xEDB88320), as MCAP uses for chunks.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

struct Channel {
  std::uint16_t schema_id = 0;
  std::string topic, message_encoding;
  int wanted = -1;  // index in visitor.topics
  bool Same(const Channel& o) const {
    return schema_id == o.schema_id && topic == o.topic && message_encoding == o.message_encoding;
  }
};
struct Schema {
  std::string name, encoding, data;
  bool Same(const Schema& o) const { return name == o.name && encoding == o.encoding && data == o.data; }
};
struct ChunkIndex {
  std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::string compression;
};

class McapReader {
 public:
  McapReader(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info,
             const std::vector<std::uint8_t>* contents)
      : path_(path), key_(key), visitor_(visitor), info_(info), contents_(contents) {
    if (contents_) {
      size_ = contents_->size();
    } else {
      file_.emplace(InputFile::Open(path, "bag"));
      size_ = file_->size();
    }
  }

  void Run() {
    if (size_ < 8) Fail(0, "the file has " + std::to_string(size_) + " bytes: not an MCAP file (no magic)");
    std::vector<std::uint8_t> head;
    ReadAt(0, 8, &head, "the magic");
    if (std::memcmp(head.data(), kMagic, 8) != 0) Fail(0, "not an MCAP file (the first 8 bytes are not the MCAP magic)");
    info_->storage = "mcap";
    info_->bytes += contents_ ? 0 : size_;  // (a decompressed file: its compressed size is counted)
    info_->files.push_back(path_);

    // The footer and the trailing magic, when the file is complete.
    std::uint64_t summary_start = 0;
    bool complete = false;
    if (size_ >= 8 + kRecordHeader + 20 + 8) {
      std::vector<std::uint8_t> tail;
      ReadAt(size_ - 8 - kRecordHeader - 20, kRecordHeader + 20 + 8, &tail, "the footer");
      if (std::memcmp(tail.data() + kRecordHeader + 20, kMagic, 8) == 0 && tail[0] == kFooter &&
          U64(tail.data() + 1) == 20) {
        complete = true;
        summary_start = U64(tail.data() + kRecordHeader);
      }
    }
    footer_offset_ = complete ? size_ - 8 - kRecordHeader - 20 : size_;
    if (complete && summary_start != 0) {
      if (summary_start < 8 || summary_start > footer_offset_) {
        Fail(size_ - 28, "the footer's summary_start " + std::to_string(summary_start) + " lies outside the file");
      }
      if (ReadSummary(summary_start)) {
        info_->summary = true;
        ReadIndexedChunks();
        Finish();
        return;
      }
    }
    Scan(complete);
    Finish();
  }

 private:
  [[noreturn]] void Fail(std::uint64_t offset, const std::string& why) const {
    throw ConfigError(path_, 0, key_, "byte offset " + std::to_string(offset) + ": " + why);
  }

  static std::uint16_t U16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
  static std::uint32_t U32(const std::uint8_t* p) {
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  }
  static std::uint64_t U64(const std::uint8_t* p) {
    return static_cast<std::uint64_t>(U32(p)) | (static_cast<std::uint64_t>(U32(p + 4)) << 32);
  }

  void ReadAt(std::uint64_t offset, std::uint64_t n, std::vector<std::uint8_t>* out, const char* what) {
    if (offset > size_ || n > size_ - offset) {
      Fail(offset, std::string(what) + " needs " + std::to_string(n) + " bytes but the file ends at byte " +
                       std::to_string(size_) + " (truncated)");
    }
    if (contents_) {
      out->assign(contents_->begin() + static_cast<std::ptrdiff_t>(offset),
                  contents_->begin() + static_cast<std::ptrdiff_t>(offset + n));
      return;
    }
    out->resize(n);
    std::uint64_t done = 0;
    while (done < n) {
      const ssize_t got = ::pread(file_->fd(), out->data() + done, n - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) Fail(offset + done, std::string("read error: ") + (got < 0 ? std::strerror(errno) : "end of file"));
      done += static_cast<std::uint64_t>(got);
    }
  }

  // Field parser over one record's content; `base` is the file offset (or
  // the offset inside a chunk, with `where` saying so) for messages.
  class Fields {
   public:
    Fields(const McapReader& r, const std::uint8_t* p, std::uint64_t n, std::uint64_t base, std::uint8_t op,
           std::string where = "")
        : r_(r), p_(p), n_(n), base_(base), op_(op), where_(std::move(where)) {}
    std::uint16_t U16() { return McapReader::U16(Take(2)); }
    std::uint32_t U32() { return McapReader::U32(Take(4)); }
    std::uint64_t U64() { return McapReader::U64(Take(8)); }
    std::string String() {
      const std::uint32_t len = U32();
      const std::uint8_t* s = Take(len);
      return std::string(reinterpret_cast<const char*>(s), len);
    }
    const std::uint8_t* Take(std::uint64_t k) {
      if (k > n_ - pos_) {
        r_.Fail(base_ + pos_, where_ + std::string(OpcodeName(op_)) + " record is shorter than its fields (needs " +
                                  std::to_string(k) + " more bytes, has " + std::to_string(n_ - pos_) + "): corrupt");
      }
      const std::uint8_t* s = p_ + pos_;
      pos_ += k;
      return s;
    }
    std::uint64_t left() const { return n_ - pos_; }
    std::uint64_t pos() const { return pos_; }
    // Fails at the start of this record's content.
    [[noreturn]] void Fail(const std::string& why) const { r_.Fail(base_, where_ + why); }

   private:
    const McapReader& r_;
    const std::uint8_t* p_;
    std::uint64_t n_, base_;
    std::uint8_t op_;
    std::string where_;
    std::uint64_t pos_ = 0;
  };

  std::string SchemaName(std::uint16_t id) const {
    const auto s = schemas_.find(id);
    return s == schemas_.end() ? "(schema " + std::to_string(id) + ")" : s->second.name;
  }

  // The same id again (the summary repeats the data section's records, and
  // chunks may repeat each other's) must say the same thing.
  void OnSchema(Fields& f) {
    const std::uint16_t id = f.U16();
    Schema s;
    s.name = f.String();
    s.encoding = f.String();
    s.data = f.String();
    const auto it = schemas_.find(id);
    if (it != schemas_.end()) {
      if (!it->second.Same(s)) {
        f.Fail("Schema record redefines schema id " + std::to_string(id) + " (" + Printable(it->second.name) +
               ") differently (" + Printable(s.name) + "): corrupt");
      }
      return;
    }
    schemas_.emplace(id, std::move(s));
  }

  void OnChannel(Fields& f) {
    const std::uint16_t id = f.U16();
    Channel c;
    c.schema_id = f.U16();
    c.topic = f.String();
    c.message_encoding = f.String();
    for (std::size_t i = 0; i < visitor_.topics.size(); ++i) {
      if (visitor_.topics[i] == c.topic) c.wanted = static_cast<int>(i);
    }
    const auto it = channels_.find(id);
    if (it != channels_.end()) {
      if (!it->second.Same(c)) {
        f.Fail("Channel record redefines channel id " + std::to_string(id) + " (topic " +
               Printable(it->second.topic) + ") differently (topic " + Printable(c.topic) + "): corrupt");
      }
      return;
    }
    // One topic, one message type: two channels of a topic with different
    // types would be decoded with one definition.
    const std::string type = SchemaName(c.schema_id);
    const auto seen = topic_types_.find(c.topic);
    if (seen != topic_types_.end() && (seen->second.first != type || seen->second.second != c.message_encoding)) {
      f.Fail("topic " + Printable(c.topic) + " has channels of two message types: " + Printable(seen->second.first) +
             " (" + Printable(seen->second.second) + ") and " + Printable(type) + " (" +
             Printable(c.message_encoding) + "), channel id " + std::to_string(id) + "; not read");
    }
    topic_types_.emplace(c.topic, std::make_pair(type, c.message_encoding));
    channels_.emplace(id, std::move(c));
  }

  std::int64_t LogTime(std::uint64_t t, std::uint64_t offset, const std::string& where) const {
    if (t > kMaxLogTime) {
      Fail(offset, where + "log time " + std::to_string(t) + " ns is beyond the year 2262 (INT64_MAX ns): corrupt");
    }
    return static_cast<std::int64_t>(t);
  }

  void OnMessage(Fields& f, std::uint64_t offset, const std::string& where) {
    const std::uint16_t channel = f.U16();
    f.U32();  // sequence
    const std::uint64_t log_time = f.U64();
    f.U64();  // publish time
    LogTime(log_time, offset, where);
    const auto it = channels_.find(channel);
    if (it == channels_.end()) Fail(offset, where + "message on channel " + std::to_string(channel) + " before its Channel record");
    Channel& c = it->second;
    if (!have_summary_counts_) {
      Count& n = counts_[c.topic];
      n.count++;
      n.first = n.count == 1 ? log_time : std::min(n.first, log_time);
      n.last = std::max(n.last, log_time);
      types_[c.topic] = c.schema_id;
    }
    ++messages_;
    if (c.wanted < 0) return;
    if (!announced_.count(c.wanted)) {
      announced_.insert(c.wanted);
      TopicSchema ts;
      const auto s = schemas_.find(c.schema_id);
      if (s != schemas_.end()) {
        ts.type = s->second.name;
        ts.encoding = s->second.encoding;
        ts.text = s->second.data;
      }
      ts.message_encoding = c.message_encoding;
      visitor_.on_topic(static_cast<std::size_t>(c.wanted), ts);
    }
    const std::uint64_t size = f.left();
    visitor_.on_message(static_cast<std::size_t>(c.wanted), static_cast<std::int64_t>(log_time), f.Take(size),
                        size, where + "message at byte offset " + std::to_string(offset));
  }

  // A chunk record's content at file offset `offset` (its opcode byte).
  void OnChunk(const std::uint8_t* p, std::uint64_t n, std::uint64_t offset) {
    Fields f(*this, p, n, offset + kRecordHeader, kChunk);
    f.U64();  // message start time
    f.U64();  // message end time
    const std::uint64_t uncompressed_size = f.U64();
    const std::uint32_t crc = f.U32();
    const std::string compression = f.String();
    const std::uint64_t records_size = f.U64();
    const std::uint8_t* records = f.Take(records_size);
    compressions_.insert(compression.empty() ? "none" : Printable(compression));
    ++chunks_;
    std::string error;
    if (!DecompressChunk(compression, records, records_size, uncompressed_size, &chunk_, &error)) {
      Fail(offset, "chunk (" + (compression.empty() ? std::string("uncompressed") : Printable(compression)) + "): " + error);
    }
    if (crc != 0 && Crc32(chunk_.data(), chunk_.size()) != crc) {
      Fail(offset, "chunk: the CRC of its uncompressed records does not match (corrupt)");
    }
    const std::string where = "in the chunk at byte offset " + std::to_string(offset) + ": ";
    std::uint64_t pos = 0, count = 0;
    const std::uint64_t size = chunk_.size();
    while (pos < size) {
      if (count++ % kPollEvery == 0) ThrowIfCancelled();
      if (size - pos < kRecordHeader) Fail(offset, where + "a record header is cut at uncompressed byte " + std::to_string(pos));
      const std::uint8_t op = chunk_[pos];
      const std::uint64_t len = U64(chunk_.data() + pos + 1);
      if (len > size - pos - kRecordHeader) {
        Fail(offset, where + OpcodeName(op) + " record at uncompressed byte " + std::to_string(pos) + " claims " +
                         std::to_string(len) + " bytes, the chunk has " + std::to_string(size - pos - kRecordHeader));
      }
      Fields inner(*this, chunk_.data() + pos + kRecordHeader, len, pos + kRecordHeader, op, where);
      if (op == kSchema) OnSchema(inner);
      else if (op == kChannel) OnChannel(inner);
      else if (op == kMessage) OnMessage(inner, offset, where.substr(0, where.size() - 2) + ", uncompressed byte " +
                                                        std::to_string(pos) + ": ");
      pos += kRecordHeader + len;
    }
  }

  void Progress(std::uint64_t done, std::uint64_t total) {
    ThrowIfCancelled();
    if (visitor_.progress) visitor_.progress({done, total, messages_});
  }

  // The end of an incomplete file (no footer and end magic): stop reading
  // at the record that the cut (or corruption) makes unreadable, and say so.
  void Recover(std::uint64_t pos, const std::string& why) {
    info_->warnings.push_back(
        Printable(path_) + ": byte offset " + std::to_string(pos) + ": " + why +
        "; the file has no MCAP footer and end magic (a recording that was not closed, e.g. a crashed or "
        "killed recorder): read the " + std::to_string(messages_) + " message(s) of the " + std::to_string(chunks_) +
        " complete chunk(s) and records before it; `mcap recover` writes a repaired copy");
  }

  // Linear scan of the whole file (`complete`: it ends with a footer and
  // the end magic; otherwise it is read up to its last complete record).
  void Scan(bool complete) {
    std::uint64_t pos = 8;
    std::vector<std::uint8_t> record;
    bool data_end = false;
    std::uint64_t next_progress = 0, records = 0;
    while (true) {
      if (records++ % kPollEvery == 0) ThrowIfCancelled();
      if (pos == size_) {
        if (!complete) return Recover(pos, "the file ends after its last complete record");
        Fail(pos, "the file ends without a Footer record");
      }
      if (size_ - pos < kRecordHeader) {
        if (!complete) return Recover(pos, "a record header is cut by the end of the file");
        Fail(pos, "a record header is cut by the end of the file (truncated)");
      }
      std::vector<std::uint8_t> header;
      ReadAt(pos, kRecordHeader, &header, "a record header");
      const std::uint8_t op = header[0];
      const std::uint64_t len = U64(header.data() + 1);
      if (len > size_ - pos - kRecordHeader) {
        if (!complete) {
          return Recover(pos, std::string("the ") + OpcodeName(op) + " record that claims " + std::to_string(len) +
                                  " bytes is cut by the end of the file at byte " + std::to_string(size_));
        }
        Fail(pos, std::string(OpcodeName(op)) + " record claims " + std::to_string(len) +
                      " bytes but the file ends at byte " + std::to_string(size_) + " (truncated)");
      }
      if (op == kFooter) {
        // (complete: the trailing magic was checked)
        if (!complete) return Recover(pos, "the file is cut inside or before its end magic after the Footer record");
        return;
      }
      if (op == kSchema || op == kChannel || op == kMessage || op == kChunk) {
        ReadAt(pos + kRecordHeader, len, &record, "a record");
        if (op == kChunk) {
          OnChunk(record.data(), len, pos);
        } else if (!(data_end && op == kMessage)) {
          Fields f(*this, record.data(), len, pos + kRecordHeader, op);
          if (op == kSchema) OnSchema(f);
          else if (op == kChannel) OnChannel(f);
          else OnMessage(f, pos, "");
        }
      }
      if (op == kDataEnd) data_end = true;
      pos += kRecordHeader + len;
      if (pos >= next_progress) {
        Progress(pos, size_);
        next_progress = pos + (4u << 20);
      }
    }
  }

  // The summary section; false when it has no chunk indexes to read by.
  bool ReadSummary(std::uint64_t start) {
    std::vector<std::uint8_t> summary;
    ReadAt(start, footer_offset_ - start, &summary, "the summary section");
    std::uint64_t pos = 0, records = 0;
    bool statistics = false;
    while (pos < summary.size()) {
      if (records++ % kPollEvery == 0) ThrowIfCancelled();
      if (summary.size() - pos < kRecordHeader) Fail(start + pos, "a summary record header is cut (corrupt)");
      const std::uint8_t op = summary[pos];
      const std::uint64_t len = U64(summary.data() + pos + 1);
      if (len > summary.size() - pos - kRecordHeader) {
        Fail(start + pos, std::string(OpcodeName(op)) + " record in the summary claims " + std::to_string(len) +
                              " bytes, more than the summary holds (corrupt)");
      }
      Fields f(*this, summary.data() + pos + kRecordHeader, len, start + pos + kRecordHeader, op);
      if (op == kSchema) {
        OnSchema(f);
      } else if (op == kChannel) {
        OnChannel(f);
      } else if (op == kChunkIndex) {
        ChunkIndex c;
        c.start_time = f.U64();
        c.end_time = f.U64();
        c.offset = f.U64();
        c.length = f.U64();
        if (c.offset < 8 || c.offset > start || c.length > start - c.offset || c.length < kMinChunkRecord) {
          Fail(start + pos, "ChunkIndex points at bytes " + std::to_string(c.offset) + " + " +
                                std::to_string(c.length) + ", not a Chunk record inside the data section (corrupt)");
        }
        const std::uint32_t map_bytes = f.U32();
        const std::uint8_t* map = f.Take(map_bytes);
        Fields m(*this, map, map_bytes, start + pos + kRecordHeader + f.pos() - map_bytes, op);
        while (m.left() > 0) {
          const std::uint16_t channel = m.U16();
          const std::uint64_t at = m.U64();
          // The MessageIndex records follow their chunk, before the summary.
          if (at < c.offset + c.length || at > start || start - at < kRecordHeader) {
            Fail(start + pos, "ChunkIndex of the chunk at byte offset " + std::to_string(c.offset) +
                                  " puts the MessageIndex of channel " + std::to_string(channel) + " at byte " +
                                  std::to_string(at) + ", outside the chunk's index records (corrupt)");
          }
          c.message_index_offsets[channel] = at;
        }
        f.U64();  // message index length
        c.compression = f.String();
        chunk_indexes_.push_back(std::move(c));
      } else if (op == kStatistics) {
        statistics = true;
        messages_ = f.U64();
        f.U16();  // schema count
        f.U32();  // channel count
        f.U32();  // attachment count
        f.U32();  // metadata count
        chunks_ = f.U32();
        start_time_ = f.U64();
        end_time_ = f.U64();
        LogTime(start_time_, start + pos, "Statistics record: ");
        LogTime(end_time_, start + pos, "Statistics record: ");
        const std::uint32_t map_bytes = f.U32();
        const std::uint8_t* map = f.Take(map_bytes);
        Fields m(*this, map, map_bytes, start + pos + kRecordHeader + f.pos() - map_bytes, op);
        while (m.left() > 0) {
          const std::uint16_t channel = m.U16();
          stat_counts_[channel] = m.U64();
        }
      }
      pos += kRecordHeader + len;
    }
    if (chunk_indexes_.empty()) {
      schemas_.clear();
      channels_.clear();
      topic_types_.clear();
      messages_ = 0;
      chunks_ = 0;
      return false;
    }
    std::sort(chunk_indexes_.begin(), chunk_indexes_.end(),
              [](const ChunkIndex& a, const ChunkIndex& b) { return a.offset < b.offset; });
    // Each chunk once: overlapping (or repeated) indexes would make us read
    // and deliver the same bytes again and again.
    for (std::size_t i = 1; i < chunk_indexes_.size(); ++i) {
      const ChunkIndex& a = chunk_indexes_[i - 1];
      const ChunkIndex& b = chunk_indexes_[i];
      if (b.offset < a.offset + a.length) {
        Fail(start, "the summary's ChunkIndex records list overlapping chunks (bytes " + std::to_string(a.offset) +
                        " + " + std::to_string(a.length) + " and " + std::to_string(b.offset) + " + " +
                        std::to_string(b.length) + "): corrupt");
      }
    }
    have_summary_counts_ = statistics;
    if (statistics) {
      for (const auto& [id, n] : stat_counts_) {
        const auto c = channels_.find(id);
        if (c == channels_.end()) continue;
        counts_[c->second.topic].count += n;
        types_[c->second.topic] = c->second.schema_id;
      }
    }
    return true;
  }

  void ReadIndexedChunks() {
    std::uint64_t total = 0, done = 0;
    std::vector<const ChunkIndex*> wanted;
    for (const ChunkIndex& c : chunk_indexes_) {
      bool any = c.message_index_offsets.empty();
      for (const auto& [id, offset] : c.message_index_offsets) {
        const auto ch = channels_.find(id);
        any = any || (ch != channels_.end() && ch->second.wanted >= 0);
      }
      // Without statistics every chunk is read to count the topics.
      if (!have_summary_counts_ || (any && !visitor_.topics.empty())) {
        wanted.push_back(&c);
        total += c.length;
      }
    }
    // Per-topic log-time spans from the message indexes (16 bytes per message).
    std::vector<std::uint8_t> record;
    if (have_summary_counts_) {
      std::set<std::uint64_t> read;  // each MessageIndex record once
      for (const ChunkIndex& c : chunk_indexes_) {
        compressions_.insert(c.compression.empty() ? "none" : Printable(c.compression));
        for (const auto& [id, offset] : c.message_index_offsets) {
          const auto ch = channels_.find(id);
          if (ch == channels_.end()) continue;
          if (!read.insert(offset).second) {
            Fail(offset, "two ChunkIndex entries point at this MessageIndex record (corrupt)");
          }
          ReadAt(offset, kRecordHeader, &record, "a MessageIndex record");
          const std::uint64_t len = U64(record.data() + 1);
          if (record[0] != kMessageIndex) Fail(offset, "the chunk index points at a " + std::string(OpcodeName(record[0])) +
                                                           " record, not a MessageIndex (corrupt)");
          ReadAt(offset + kRecordHeader, len, &record, "a MessageIndex record");
          Fields f(*this, record.data(), len, offset + kRecordHeader, kMessageIndex);
          f.U16();
          const std::uint32_t bytes = f.U32();
          Fields entries(*this, f.Take(bytes), bytes, offset + kRecordHeader + 6, kMessageIndex);
          Count& n = counts_[ch->second.topic];
          std::uint64_t k = 0;
          while (entries.left() > 0) {
            if (k++ % kPollEvery == 0) ThrowIfCancelled();
            const std::uint64_t t = entries.U64();
            LogTime(t, offset, "MessageIndex record: ");
            entries.U64();  // offset in the chunk
            n.first = n.seen ? std::min(n.first, t) : t;
            n.last = n.seen ? std::max(n.last, t) : t;
            n.seen = true;
          }
        }
      }
    }
    std::vector<std::uint8_t> chunk;
    const std::uint64_t messages = messages_;
    for (const ChunkIndex* c : wanted) {
      ReadAt(c->offset, c->length, &chunk, "a chunk");
      if (chunk[0] != kChunk || U64(chunk.data() + 1) != c->length - kRecordHeader) {
        Fail(c->offset, "the chunk index points at a " + std::string(OpcodeName(chunk[0])) +
                            " record of a different length, not its Chunk (corrupt)");
      }
      OnChunk(chunk.data() + kRecordHeader, c->length - kRecordHeader, c->offset);
      done += c->length;
      Progress(done, total);
    }
    if (have_summary_counts_) messages_ = messages;  // (OnMessage counted the wanted ones again)
  }

  void Finish() {
    // Topics that have a channel but no message are listed too (count 0),
    // as `ros2 bag info` lists them.
    for (const auto& [id, c] : channels_) {
      if (!counts_.count(c.topic)) {
        counts_[c.topic];
        types_[c.topic] = c.schema_id;
      }
    }
    info_->messages += messages_;
    info_->chunks += chunks_;
    std::string compression;
    for (const std::string& c : compressions_) compression += (compression.empty() ? "" : ", ") + c;
    info_->compression = compression;
    std::int64_t first = 0, last = 0;
    bool any = false;
    for (const auto& [topic, n] : counts_) {
      BagTopic t;
      t.name = topic;
      const auto s = schemas_.find(types_[topic]);
      t.type = s == schemas_.end() ? "" : s->second.name;
      for (const auto& [id, c] : channels_) {
        if (c.topic == topic) t.serialization_format = c.message_encoding;
      }
      t.count = n.count;
      if (n.count > 0 && (n.seen || !have_summary_counts_)) {
        t.first_ns = static_cast<std::int64_t>(n.first);
        t.last_ns = static_cast<std::int64_t>(n.last);
        first = any ? std::min(first, t.first_ns) : t.first_ns;
        last = any ? std::max(last, t.last_ns) : t.last_ns;
        any = true;
      }
      info_->topics.push_back(t);
    }
    if (have_summary_counts_) {
      first = static_cast<std::int64_t>(start_time_);
      last = static_cast<std::int64_t>(end_time_);
      any = messages_ > 0;
    }
    if (any) {
      info_->start_ns = info_->start_ns ? std::min(info_->start_ns, first) : first;
      info_->end_ns = std::max(info_->end_ns, last);
    }
  }

  struct Count {
    std::uint64_t count = 0, first = 0, last = 0;
    bool seen = false;
  };

  std::string path_, key_;
  const MessageVisitor& visitor_;
  BagInfo* info_;
  const std::vector<std::uint8_t>* contents_;
  std::optional<InputFile> file_;
  std::uint64_t size_ = 0, footer_offset_ = 0;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> stat_counts_;
  std::map<std::string, Count> counts_;
  std::map<std::string, std::uint16_t> types_;
  std::map<std::string, std::pair<std::string, std::string>> topic_types_;  // topic -> (type, encoding)
  std::set<int> announced_;
  std::set<std::string> compressions_;
  std::vector<std::uint8_t> chunk_;
  std::uint64_t messages_ = 0, chunks_ = 0, start_time_ = 0, end_time_ = 0;
  bool have_summary_counts_ = false;
};

}  // namespace

void ReadMcapFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info,
                  const std::vector<std::uint8_t>* contents) {
  McapReader(path, key, visitor, info, contents).Run();
}

}  // namespace cleggtune::bag
