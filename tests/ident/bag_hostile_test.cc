// Hostile bags: inputs built byte by byte here (MCAP records, SQLite tables,
// ros2msg texts, bag directories) that once crashed, hung or exhausted
// memory, each asserting the ConfigError (file, what is wrong, byte offset or
// row) that replaces the failure; and the recovery of files a crashed
// recorder left, rosbag2's file compression, and cancellation of the loops.
#include <sqlite3.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <zstd.h>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/printable.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/ident_study.h"
#include "ident/bag/ros2_message.h"
#include "ident/bag/storage.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string ParseError(const std::string& root, const std::string& text) {
  try {
    bag::ParseRos2Msg(root, text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// ---- MCAP written record by record -----------------------------------------

std::string U16(std::uint16_t v) { return std::string{static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)}; }
std::string U32(std::uint32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}
std::string U64(std::uint64_t v) {
  std::string s;
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
  return s;
}
std::string Str(const std::string& s) { return U32(static_cast<std::uint32_t>(s.size())) + s; }
std::string Record(std::uint8_t op, const std::string& content) {
  return std::string(1, static_cast<char>(op)) + U64(content.size()) + content;
}

const std::string kMagic = std::string("\x89MCAP0\r\n", 8);
const std::string kTwistDef =
    "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";

std::string SchemaRecord(std::uint16_t id, const std::string& name, const std::string& data = kTwistDef) {
  return Record(0x03, U16(id) + Str(name) + Str("ros2msg") + Str(data));
}
std::string ChannelRecord(std::uint16_t id, std::uint16_t schema, const std::string& topic) {
  return Record(0x04, U16(id) + U16(schema) + Str(topic) + Str("cdr") + U32(0));
}
std::string TwistCdr(double vx, double wz) {
  std::string s("\x00\x01\x00\x00", 4);
  const double v[6] = {vx, 0, 0, 0, 0, wz};
  for (double x : v) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, 8);
    s += U64(bits);
  }
  return s;
}
std::string MessageRecord(std::uint16_t channel, std::uint64_t log_time, const std::string& data) {
  return Record(0x05, U16(channel) + U32(0) + U64(log_time) + U64(log_time) + data);
}
std::string ChunkRecord(const std::string& records, const std::string& compression = "",
                        std::uint64_t uncompressed = UINT64_MAX, const std::string& compressed = "") {
  const std::string body = compression.empty() ? records : compressed;
  return Record(0x06, U64(0) + U64(0) + U64(uncompressed == UINT64_MAX ? records.size() : uncompressed) + U32(0) +
                          Str(compression) + U64(body.size()) + body);
}
std::string ChunkIndexRecord(std::uint64_t offset, std::uint64_t length,
                             const std::map<std::uint16_t, std::uint64_t>& indexes = {}) {
  std::string map;
  for (const auto& [c, o] : indexes) map += U16(c) + U64(o);
  return Record(0x08, U64(0) + U64(0) + U64(offset) + U64(length) + Str(map) + U64(0) + Str("") + U64(length) +
                          U64(length));
}
std::string StatisticsRecord(std::uint64_t messages, std::uint64_t start, std::uint64_t end,
                             const std::map<std::uint16_t, std::uint64_t>& counts) {
  std::string map;
  for (const auto& [c, n] : counts) map += U16(c) + U64(n);
  return Record(0x0B, U64(messages) + U16(1) + U32(1) + U32(0) + U32(0) + U32(1) + U64(start) + U64(end) + Str(map));
}

struct McapFile {
  std::string bytes = kMagic + Record(0x01, Str("ros2") + Str("test"));
  std::uint64_t Add(const std::string& record) {
    const std::uint64_t at = bytes.size();
    bytes += record;
    return at;
  }
  // DataEnd, the summary records, the footer and the end magic.
  std::string Finish(const std::string& summary = "") {
    std::string out = bytes + Record(0x0F, U32(0));
    const std::uint64_t summary_start = summary.empty() ? 0 : out.size();
    out += summary;
    out += Record(0x02, U64(summary_start) + U64(0) + U32(0));
    return out + kMagic;
  }
};

// Ten Twist commands on /cmd_vel, messages outside chunks, no summary.
std::string PlainCommands(std::uint64_t t0 = 1700000000000000000ull, std::uint64_t step = 10000000) {
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  for (int i = 0; i < 10; ++i) f.Add(MessageRecord(1, t0 + i * step, TwistCdr(0.1 * i, -0.1 * i)));
  return f.Finish();
}

class BagHostile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_util::FreshTestDirectory("cleggtune-baghostile"); }
  void TearDown() override {
    ResetCancellation();
    fs::remove_all(dir_);
  }
  std::string File(const std::string& name, const std::string& bytes) {
    WriteBytes(dir_ / name, bytes);
    return (dir_ / name).string();
  }
  fs::path dir_;
};

BagSeriesRequest Command() {
  BagSeriesRequest r;
  r.topic = "/cmd_vel";
  r.fields = {"linear.x", "angular.z"};
  r.topic_key = "logs[0].topics.command";
  return r;
}

// The valid file first, so that every error below is the hostile part's.
TEST_F(BagHostile, TheHandWrittenMcapIsReadAsWritten) {
  const std::string path = File("ok.mcap", PlainCommands());
  const std::vector<BagSeries> s = ReadBagSeries(path, {Command()});
  ASSERT_EQ(s[0].stamp_ns.size(), 10u);
  EXPECT_EQ(s[0].values[0][3], 0.1 * 3);
  EXPECT_EQ(s[0].stamp_ns[9], 1700000000090000000);
}

// chunk_length 0..48 (shorter than any Chunk record) used to read chunk[0]
// of an empty buffer; and lengths that leave the data section.
TEST_F(BagHostile, ChunkIndexesThatDoNotFitAChunkAreErrorsWithTheirOffset) {
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  const std::uint64_t chunk_at = f.Add(ChunkRecord(MessageRecord(1, 1000, TwistCdr(1, 2))));
  for (std::uint64_t length : std::initializer_list<std::uint64_t>{0, 1, 8, 9, 48, 1ull << 40, UINT64_MAX}) {
    SCOPED_TRACE(length);
    const std::string bytes = f.Finish(ChunkIndexRecord(chunk_at, length));
    const std::string path = File("index.mcap", bytes);
    const std::string e = ErrorOf([&] { ReadBagSeries(path, {Command()}); });
    EXPECT_CONTAINS(e, path + ": byte offset ");
    EXPECT_CONTAINS(e, "ChunkIndex points at bytes " + std::to_string(chunk_at) + " + " + std::to_string(length));
  }
  // An offset inside the file but not at the chunk: the record there is checked.
  const std::string bytes = f.Finish(ChunkIndexRecord(chunk_at - 9, 60));
  const std::string e = ErrorOf([&] { ReadBagInfo(File("shifted.mcap", bytes)); });
  EXPECT_CONTAINS(e, "byte offset " + std::to_string(chunk_at - 9) + ": the chunk index points at a ");
}

// One chunk listed 20 001 times used to be read (and delivered) 20 001 times.
TEST_F(BagHostile, ASummaryThatListsAChunkTwiceIsRefused) {
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  const std::string chunk = ChunkRecord(MessageRecord(1, 1000, TwistCdr(1, 2)));
  const std::uint64_t at = f.Add(chunk);
  std::string summary;
  for (int i = 0; i < 3; ++i) summary += ChunkIndexRecord(at, chunk.size());
  const std::string path = File("twice.mcap", f.Finish(summary));
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagSeries(path, {Command()}); }),
                  "the summary's ChunkIndex records list overlapping chunks (bytes " + std::to_string(at));
  // Two chunk indexes that share one MessageIndex record.
  McapFile g;
  g.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  g.Add(ChannelRecord(1, 1, "/cmd_vel"));
  const std::uint64_t a = g.Add(chunk);
  const std::uint64_t b = g.Add(chunk);
  const std::uint64_t index = g.Add(Record(0x07, U16(1) + Str(U64(1000) + U64(0))));
  const std::string shared = g.Finish(SchemaRecord(1, "geometry_msgs/msg/Twist") + ChannelRecord(1, 1, "/cmd_vel") +
                                      StatisticsRecord(2, 1000, 1000, {{1, 2}}) +
                                      ChunkIndexRecord(a, chunk.size(), {{1, index}}) +
                                      ChunkIndexRecord(b, chunk.size(), {{1, index}}));
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(File("shared.mcap", shared)); }),
                  "byte offset " + std::to_string(index) + ": two ChunkIndex entries point at this MessageIndex");
}

// A 200-byte file whose chunk declares 4 GiB (or 100 MiB from 5 bytes of
// zstd) fails before allocating: the declared size is bounded by the global
// cap and by what the codec can make of the compressed bytes.
TEST_F(BagHostile, DeclaredUncompressedSizesAreBoundedBeforeAllocation) {
  for (const std::string codec : {"zstd", "lz4"}) {
    SCOPED_TRACE(codec);
    for (std::uint64_t declared : std::initializer_list<std::uint64_t>{4ull << 30, 100ull << 20}) {
      McapFile f;
      f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
      f.Add(ChannelRecord(1, 1, "/cmd_vel"));
      const std::uint64_t at = f.Add(ChunkRecord("", codec, declared, std::string(5, '\0')));
      const std::string path = File("big.mcap", f.Finish());
      const std::string e = ErrorOf([&] { ReadBagInfo(path); });
      EXPECT_CONTAINS(e, path + ": byte offset " + std::to_string(at) + ": chunk (" + codec + "): the chunk declares " +
                             std::to_string(declared) + " uncompressed bytes, more than ");
    }
  }
  // A zstd frame that declares a different size than its chunk record.
  const std::string records = MessageRecord(1, 1000, TwistCdr(1, 2));
  std::string z(ZSTD_compressBound(records.size()), '\0');
  z.resize(ZSTD_compress(z.data(), z.size(), records.data(), records.size(), 3));
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  f.Add(ChunkRecord(records, "zstd", records.size() + 1000, z));
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(File("liar.mcap", f.Finish())); }),
                  "the zstd frame declares " + std::to_string(records.size()) + " bytes, the chunk record says " +
                      std::to_string(records.size() + 1000));
  // Through the CLI: exit 2 (not 1, "out of memory").
  McapFile g;
  g.Add(ChunkRecord("", "zstd", 1ull << 62, std::string(5, '\0')));
  const auto o = testing_util::RunCli("bag-info '" + File("huge.mcap", g.Finish()) + "'", dir_);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_CONTAINS(o.err, "huge.mcap: byte offset ");
}

// Two message types under one topic would be decoded with one definition.
TEST_F(BagHostile, ATopicWithTwoMessageTypesOrARedefinedIdIsRefused) {
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(SchemaRecord(2, "geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  const std::uint64_t second = f.Add(ChannelRecord(2, 2, "/cmd_vel"));
  const std::string path = File("two.mcap", f.Finish());
  const std::string e = ErrorOf([&] { ReadBagInfo(path); });
  EXPECT_CONTAINS(e, "byte offset " + std::to_string(second + 9) + ": topic /cmd_vel has channels of two message "
                     "types: geometry_msgs/msg/Twist (cdr) and geometry_msgs/msg/Vector3 (cdr)");
  McapFile g;
  g.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  const std::uint64_t redefined = g.Add(SchemaRecord(1, "geometry_msgs/msg/Vector3"));
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(File("redef.mcap", g.Finish())); }),
                  "byte offset " + std::to_string(redefined + 9) + ": Schema record redefines schema id 1");
  // Across the files of a bag directory, and in an SQLite bag's topics table.
  sqlite3* db = nullptr;
  const std::string db_path = (dir_ / "two.db3").string();
  ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);"
                         "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, data BLOB);"
                         "INSERT INTO topics VALUES (1, '/cmd_vel', 'geometry_msgs/msg/Twist', 'cdr');"
                         "INSERT INTO topics VALUES (2, '/cmd_vel', 'geometry_msgs/msg/TwistStamped', 'cdr');",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(db_path); }),
                  "two.db3: table topics, id 2: topic /cmd_vel has two message types, geometry_msgs/msg/Twist and "
                  "geometry_msgs/msg/TwistStamped");
}

// Log times above INT64_MAX ns used to wrap to negative stamps (and signed
// overflow in the differences); all-zero log times ended in "Ceres failed".
TEST_F(BagHostile, StampsThatAreNoTimeAreErrorsNamingTheFileTopicAndRecord) {
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, "/cmd_vel"));
  f.Add(MessageRecord(1, 1000, TwistCdr(1, 2)));
  const std::uint64_t bad = f.Add(MessageRecord(1, 0x8000000000000000ull, TwistCdr(1, 2)));
  const std::string path = File("future.mcap", f.Finish());
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(path); }),
                  "future.mcap: byte offset " + std::to_string(bad) + ": log time 9223372036854775808 ns is beyond");

  // All-zero log times: a clear refusal before any fitting.
  McapFile z;
  z.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  z.Add(ChannelRecord(1, 1, "/cmd_vel"));
  z.Add(ChannelRecord(2, 1, "/odom"));
  const std::uint64_t first = z.bytes.size();
  for (int i = 0; i < 20; ++i) {
    z.Add(MessageRecord(1, 0, TwistCdr(i, 0)));
    z.Add(MessageRecord(2, 0, TwistCdr(i, 0)));
  }
  const std::string zeros = File("zeros.mcap", z.Finish());
  const std::string e = ErrorOf([&] { ReadBagLog(zeros, {}, "logs[0]"); });
  EXPECT_CONTAINS(e, zeros + ": logs[0].topics.command: topic /cmd_vel: only 1 distinct log (receive) times among 20 "
                             "messages");
  EXPECT_CONTAINS(e, "the first message, message at byte offset " + std::to_string(first) + ", has 0 ns");

  // Header stamps: nanosec >= 1e9 is no time; a Header without a stamp is
  // no header (stamps: header names the file and key).
  const std::string header_def =
      "std_msgs/Header header\ngeometry_msgs/Twist twist\n"
      "================================================================================\n"
      "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
      "================================================================================\n"
      "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
      "================================================================================\n"
      "MSG: geometry_msgs/Twist\n" + kTwistDef;
  std::string stamped("\x00\x01\x00\x00", 4);
  stamped += U32(5) + U32(2000000000u) + U32(1) + std::string(4, '\0') + TwistCdr(1, 2).substr(4);
  McapFile h;
  h.Add(SchemaRecord(1, "geometry_msgs/msg/TwistStamped", header_def));
  h.Add(ChannelRecord(1, 1, "/cmd_vel"));
  const std::uint64_t msg = h.Add(MessageRecord(1, 1000, stamped));
  BagSeriesRequest r;
  r.topic = "/cmd_vel";
  r.fields = {"twist.linear.x"};
  r.topic_key = "logs[0].topics.command";
  const std::string stamped_path = File("stamped.mcap", h.Finish());
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagSeries(stamped_path, {r}); }),
                  "stamped.mcap: logs[0].topics.command: message at byte offset " + std::to_string(msg) +
                      ": topic /cmd_vel: header.stamp sec 5 nanosec 2000000000 is not a time");
  McapFile n;
  n.Add(SchemaRecord(1, "geometry_msgs/msg/TwistStamped",
                     "std_msgs/Header header\nuint8 k\n=====\nMSG: std_msgs/Header\nstring frame_id\n"));
  n.Add(ChannelRecord(1, 1, "/cmd_vel"));
  n.Add(MessageRecord(1, 1000, std::string("\x00\x01\x00\x00\x01\x00\x00\x00\x00\x07", 10)));
  r.fields = {"k"};
  r.stamps = BagStamps::kHeader;
  const std::string nostamp = File("nostamp.mcap", n.Finish());
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagSeries(nostamp, {r}); }),
                  "nostamp.mcap: logs[0].topics.command: stamps: header, but topic /cmd_vel "
                  "(geometry_msgs/msg/TwistStamped) has no std_msgs/Header 'header' with stamp.sec");
}

// TEXT, REAL, NULL and negative stamps in a .db3 were read as 0 or truncated.
TEST_F(BagHostile, Db3StampsMustBeIntegerNanoseconds) {
  const std::string blob = "X'00010000" + std::string(96, '0') + "'";  // a Twist of zeros
  for (const std::string stamp : {"'12:00'", "NULL", "1700000000.5", "-5"}) {
    SCOPED_TRACE(stamp);
    const std::string path = (dir_ / "stamp.db3").string();
    fs::remove(path);
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    const std::string sql =
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, data BLOB);"
        "INSERT INTO topics VALUES (1, '/cmd_vel', 'geometry_msgs/msg/Twist', 'cdr');"
        "INSERT INTO messages VALUES (1, 1, 1000, " + blob + ");"
        "INSERT INTO messages VALUES (2, 1, " + stamp + ", " + blob + ");";
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
    const std::string e = ErrorOf([&] { ReadBagSeries(path, {Command()}, "logs[0]"); });
    EXPECT_CONTAINS(e, path + ": logs[0]: messages row id 2: timestamp ");
    EXPECT_CONTAINS(e, "is not an INTEGER of ns since the epoch >= 0");
  }
}

// A generated column makes data that no file holds: zeroblob(900000) in a
// 20 kB file is refused before the ordered read (whose sort would have held
// 900 MB), and
// zeroblob(5e6) is beyond the length limit (no value longer than the file,
// or 1 MiB).
TEST_F(BagHostile, Db3MessagesMayNotHoldMoreBytesThanTheFile) {
  for (const std::string size : {"900000", "5000000"}) {
    SCOPED_TRACE(size);
    const std::string path = (dir_ / "zero.db3").string();
    fs::remove(path);
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    const std::string sql =
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, "
        "data BLOB GENERATED ALWAYS AS (zeroblob(" + size + ")) VIRTUAL);"
        "INSERT INTO topics VALUES (1, '/cmd_vel', 'geometry_msgs/msg/Twist', 'cdr');"
        "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 1000) "
        "INSERT INTO messages(topic_id, timestamp) SELECT 1, i FROM n;";
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
    const std::string e = ErrorOf([&] { ReadBagSeries(path, {Command()}); });
    EXPECT_CONTAINS(e, path + ": ");
    if (size == "900000") {
      EXPECT_CONTAINS(e, "table messages: the data of the 1000 messages of the topics read hold 900000000 bytes, "
                         "more than the file's ");
    } else {
      EXPECT_CONTAINS(e, "string or blob too big");
    }
  }
}

TEST(Ros2MsgHostile, TypeNamesThatDoNotNormaliseToOneNameAreRefused) {
  EXPECT_CONTAINS(ParseError("p/A", "geometry_msgs/a/msg/Vector3 v\n"),
                  "line 1: type 'geometry_msgs/a/msg/Vector3' is not a primitive, Name, pkg/Name or pkg/msg/Name");
  EXPECT_CONTAINS(ParseError("p/A", "B b\n===\nMSG: p/x/msg/B\nfloat64 x\n"), "line 3: 'MSG: p/x/msg/B' does not");
  EXPECT_CONTAINS(ParseError("a/b/c/D", "float64 x\n"), "the type name 'a/b/c/D' is not pkg/Type");
  EXPECT_CONTAINS(ParseError("p/A", "float64 x\x1b[2J\n"), "field name 'x\\x1b[2J' is not an identifier");
}

// Nesting that used to overflow the stack (100 000 levels) and types that
// contain themselves through a sequence.
TEST(Ros2MsgHostile, DeepNestingAndSelfContainmentAreRefusedWithoutRecursion) {
  std::string text = "T1 next\n";
  for (int i = 1; i < 100000; ++i) {
    text += "===\nMSG: p/T" + std::to_string(i) + "\nT" + std::to_string(i + 1) + " next\n";
  }
  text += "===\nMSG: p/T100000\nfloat64 x\n";
  EXPECT_CONTAINS(ParseError("p/Root", text), "type p/Root nests message types deeper than 64 levels");
  EXPECT_CONTAINS(ParseError("p/A", "B[] bs\n===\nMSG: p/B\nA[] as\n"), "contains itself");
  // 63 levels are fine.
  std::string ok = "T1 next\n";
  for (int i = 1; i < 62; ++i) ok += "===\nMSG: p/T" + std::to_string(i) + "\nT" + std::to_string(i + 1) + " next\n";
  ok += "===\nMSG: p/T62\nfloat64 x\n";
  const bag::MsgSchema s = bag::ParseRos2Msg("p/Root", ok);
  EXPECT_EQ(s.NumericPaths().size(), 1u);
}

// 60 000 types (each used by the next) resolve in linear time (a hash map;
// it took 9.5 s when every lookup scanned the list).
TEST(Ros2MsgHostile, ManyTypesResolve) {
  std::string text = "T0 a\n";
  for (int i = 0; i < 60000; ++i) text += "===\nMSG: p/T" + std::to_string(i) + "\nfloat64 x\n";
  const bag::MsgSchema s = bag::ParseRos2Msg("p/Root", text);
  EXPECT_EQ(s.types.size(), 60001u);
  EXPECT_EQ(s.Find("p/T59999"), 60000);
}

// Array sizes >= 2^32 used to wrap (4294967296 became 0).
TEST(Ros2MsgHostile, ArraySizesBeyondThirtyTwoBitsAreRefused) {
  EXPECT_CONTAINS(ParseError("p/A", "float64[4294967296] x\n"),
                  "line 1: array size '4294967296' exceeds 4294967295");
  EXPECT_CONTAINS(ParseError("p/A", "float64[99999999999999999999999] x\n"), "exceeds 4294967295");
  EXPECT_CONTAINS(ParseError("p/A", "float64[<=18446744073709551616] x\n"), "exceeds");
  EXPECT_CONTAINS(ParseError("p/A", "float64[3]junk x\n"), "text after ']'");
  // A field index beyond 64 bits in a path is a message, not std::stoll's.
  const bag::MsgSchema s = bag::ParseRos2Msg("p/A", "float64[3] x\n");
  try {
    bag::CdrFieldReader reader(s, {"x[99999999999999999999999]"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "array index 99999999999999999999999 is beyond any array");
  }
}

// `E[4294967295]` of an empty type used to loop 4 billion times per message
// (with Ctrl-C ignored); an array of non-empty elements must fit in the bytes
// the message has left.
TEST(Ros2MsgHostile, HugeArraysCostWhatTheMessageHoldsNotWhatTheyDeclare) {
  const bag::MsgSchema empty = bag::ParseRos2Msg("p/A", "E[4294967295] es\nuint8 after\n===\nMSG: p/E\n");
  const bag::CdrFieldReader reader(empty, {"after"});
  const std::vector<std::uint8_t> msg = {0x00, 0x01, 0x00, 0x00, 0x2A};
  double v = 0;
  std::string error;
  EXPECT_TRUE(reader.Extract(msg.data(), msg.size(), &v, &error)) << error;
  EXPECT_EQ(v, 42.0);
  const bag::MsgSchema full = bag::ParseRos2Msg("p/A", "E[4294967295] es\nuint8 after\n===\nMSG: p/E\nstring s\n");
  const bag::CdrFieldReader full_reader(full, {"after"});
  EXPECT_FALSE(full_reader.Extract(msg.data(), msg.size(), &v, &error));
  EXPECT_CONTAINS(error, "byte 4: field 'es' has 4294967295 elements of at least 4 bytes each, more than the 1 bytes");
}

// A 5 kB schema whose numeric paths number 2^60: the listing in an error
// message is the first 20 and a count (it used to build 5.6 GB of text).
TEST(Ros2MsgHostile, TheListOfNumericFieldsInMessagesIsBounded) {
  std::string text = "T1 a\nT1 b\n";
  for (int i = 1; i < 60; ++i) {
    text += "===\nMSG: p/T" + std::to_string(i) + "\nT" + std::to_string(i + 1) + " a\nT" + std::to_string(i + 1) +
            " b\n";
  }
  text += "===\nMSG: p/T60\nfloat64 x\n";
  const bag::MsgSchema s = bag::ParseRos2Msg("p/Root", text);
  const std::string listing = s.NumericPathListing();
  EXPECT_LT(listing.size(), 20u * 200u);
  EXPECT_CONTAINS(listing, " and " + std::to_string((1ull << 60) - 20) + " more");
  try {
    bag::CdrFieldReader reader(s, {"nope"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_LT(std::string(e.what()).size(), 8000u);
    EXPECT_CONTAINS(e.what(), "more");
  }
}

// bag-info printed topic names raw: a terminal escape in a name retitled
// the terminal. Every string from the file is shown escaped, in text and in
// messages; JSON escapes them itself (and bytes that are not UTF-8 do not
// abort the dump).
TEST_F(BagHostile, NamesFromTheFileArePrintedEscaped) {
  const std::string evil = "/odom\x1b]0;owned\x07\n\xff";
  McapFile f;
  f.Add(SchemaRecord(1, "geometry_msgs/msg/Twist"));
  f.Add(ChannelRecord(1, 1, evil));
  f.Add(MessageRecord(1, 1000, TwistCdr(1, 2)));
  const std::string path = File("evil.mcap", f.Finish());
  const auto text = testing_util::RunCli("bag-info '" + path + "'", dir_);
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_EQ(text.out.find('\x1b'), std::string::npos);
  EXPECT_CONTAINS(text.out, "Topic: /odom\\x1b]0;owned\\x07\\n\\xff | Type: geometry_msgs/msg/Twist");
  const auto json = testing_util::RunCli("bag-info --json '" + path + "'", dir_);
  EXPECT_EQ(json.code, 0) << json.err;
  EXPECT_EQ(json.out.find('\x1b'), std::string::npos);
  EXPECT_CONTAINS(json.out, "\\u001b]0;owned\\u0007\\n");
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagSeries(path, {Command()}); }),
                  "its topics:\n  Topic: /odom\\x1b]0;owned\\x07\\n\\xff | Type:");
  EXPECT_EQ(Printable(std::string(1000, 'a'), 10), "aaaaaaaaaa... (1000 bytes)");
  EXPECT_EQ(Printable("caf\xc3\xa9 \xc2\x9b"), "caf\xc3\xa9 \\xc2\\x9b");  // UTF-8 kept, C1 CSI escaped
}

// A recorder that crashed leaves no summary, footer or end magic: the file is
// read up to its last complete record, with a warning that says so.
TEST_F(BagHostile, AnMcapWithoutFooterIsReadUpToItsLastCompleteRecordWithAWarning) {
  const std::string full = PlainCommands();
  const std::size_t footer = full.size() - 8 - 29;
  for (std::size_t cut : {footer - 20, footer, footer + 29 + 3}) {  // inside a message, at the footer, in the magic
    SCOPED_TRACE(cut);
    const std::string path = File("cut.mcap", full.substr(0, cut));
    BagInfo info;
    const std::vector<BagSeries> s = ReadBagSeries(path, {Command()}, "", {}, &info);
    ASSERT_EQ(info.warnings.size(), 1u);
    EXPECT_CONTAINS(info.warnings[0], path + ": ");
    EXPECT_CONTAINS(info.warnings[0], "the file has no MCAP footer and end magic (a recording that was not closed");
    EXPECT_CONTAINS(info.warnings[0], "`mcap recover` writes a repaired copy");
    EXPECT_EQ(s[0].stamp_ns.size(), cut < footer - 9 ? 9u : 10u);
  }
  // The fixture that the MCAP library cut inside its second chunk.
  const std::string cut = kData + "short_truncated.mcap";
  const BagInfo info = ReadBagInfo(cut);
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_CONTAINS(info.warnings[0], "short_truncated.mcap: byte offset 4711: the Chunk record that claims ");
  EXPECT_EQ(info.chunks, 1u);
  EXPECT_GT(info.messages, 0u);
  const auto o = testing_util::RunCli("bag-info '" + cut + "'", dir_);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "bag-info: warning: ");
  // A complete file (footer and magic) that is corrupt stays an error.
  std::string bad = full;
  const std::size_t first_record = kMagic.size() + Record(0x01, Str("ros2") + Str("test")).size();
  bad.replace(first_record + 1, 8, U64(1ull << 40));  // the Schema record's length
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(File("bad.mcap", bad)); }), "bytes but the file ends at byte");
}

// rosbag2's file compression: every storage file is one zstd stream.
TEST_F(BagHostile, FileCompressedBagDirectoriesAreReadAndListTopicsWithoutMessages) {
  for (const char* dir : {"short_file_zstd_mcap", "short_file_zstd_db3"}) {
    SCOPED_TRACE(dir);
    const BagInfo info = ReadBagInfo(kData + dir);
    ASSERT_EQ(info.topics.size(), 3u);
    EXPECT_EQ(info.topics[2].name, "/tf");  // in metadata.yaml, no message in the file
    EXPECT_EQ(info.topics[2].count, 0u);
    EXPECT_EQ(info.topics[0].count, 40u);
    BagSeriesRequest odom;
    odom.topic = "/odom";
    odom.fields = {"twist.twist.linear.x"};
    const std::vector<BagSeries> a = ReadBagSeries(kData + dir, {odom});
    const std::vector<BagSeries> b = ReadBagSeries(kData + "short_lz4.mcap", {odom});
    EXPECT_EQ(a[0].values, b[0].values);
    EXPECT_EQ(a[0].stamp_ns, b[0].stamp_ns);
  }
  const auto o = testing_util::RunCli("bag-info '" + kData + "short_file_zstd_mcap'", dir_);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.out, "Topic: /tf      | Type: tf2_msgs/msg/TFMessage  | Count: 0");
  EXPECT_CONTAINS(o.out, "Duration:          1.993401991 s");  // exact: ns differences in integers
  // A cut .zstd file is an error naming it.
  fs::create_directories(dir_ / "cut");
  fs::copy_file(kData + "short_file_zstd_mcap/metadata.yaml", dir_ / "cut/metadata.yaml");
  const std::string z = ReadBytes(kData + "short_file_zstd_mcap/short_file_zstd_mcap_0.mcap.zstd");
  WriteBytes(dir_ / "cut/short_file_zstd_mcap_0.mcap.zstd", z.substr(0, z.size() / 2));
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo((dir_ / "cut").string()); }),
                  "short_file_zstd_mcap_0.mcap.zstd: zstd file compression: byte " + std::to_string(z.size() / 2) +
                      " of the compressed file: the zstd frame ends early (truncated)");
}

// metadata.yaml is input: its file list may not leave the bag directory.
TEST_F(BagHostile, MetadataFilePathsStayInsideTheBagDirectory) {
  fs::create_directories(dir_ / "bag");
  fs::create_directories(dir_ / "outside");
  fs::copy_file(kData + "short_lz4.mcap", dir_ / "outside/secret.mcap");
  fs::copy_file(kData + "short_lz4.mcap", dir_ / "bag/run_0.mcap");
  fs::create_symlink(dir_ / "outside/secret.mcap", dir_ / "bag/link.mcap");
  fs::create_directory_symlink(dir_ / "outside", dir_ / "bag/sub");
  const std::string meta = (dir_ / "bag/metadata.yaml").string();
  auto with = [&](const std::string& entry) {
    WriteBytes(meta, "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths:\n" + entry);
    return ErrorOf([&] { ReadBagInfo((dir_ / "bag").string()); });
  };
  EXPECT_CONTAINS(with("    - " + (dir_ / "outside/secret.mcap").string() + "\n"), "is an absolute path");
  EXPECT_CONTAINS(with("    - ../outside/secret.mcap\n"), meta + ": relative_file_paths entry "
                                                              "'../outside/secret.mcap' leaves the directory with '..'");
  EXPECT_CONTAINS(with("    - link.mcap\n"), "'link.mcap' leads out of the directory through a link");
  EXPECT_CONTAINS(with("    - sub/secret.mcap\n"), "'sub/secret.mcap' leads out of the directory through a link");
  EXPECT_CONTAINS(with("    - run_0.mcap\n    - ./run_0.mcap\n"), "lists './run_0.mcap' twice");
  EXPECT_CONTAINS(with("    - {a: 1}\n"), "entry '' is empty");
  EXPECT_CONTAINS(with("    - \"run\\e[2J.mcap\"\n"), "entry 'run\\x1b[2J.mcap' contains control characters");
  EXPECT_EQ(with("    - run_0.mcap\n"), "no error");
  // Message compression is still refused, with the hint.
  WriteBytes(meta, "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  compression_mode: MESSAGE\n"
                   "  compression_format: zstd\n  relative_file_paths: [run_0.mcap]\n");
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo((dir_ / "bag").string()); }),
                  "compression_mode MESSAGE (rosbag2 message compression) is not supported");
}

// A mistyped bag path with bag keys says "no such file", not "read as CSV".
TEST_F(BagHostile, AMistypedBagPathIsNoSuchFile) {
  const std::string yaml =
      "name: x\nlogs:\n  - {path: " + (dir_ / "rosbag2_typo").string() +
      ", topics: {command: /cmd_vel, odometry: /odom}}\n";
  const std::string e = ErrorOf([&] { ParseIdentifyStudy(yaml, "study.yaml"); });
  EXPECT_CONTAINS(e, "logs[0].path: no such file or directory: " + (dir_ / "rosbag2_typo").string());
  EXPECT_EQ(e.find("CSV"), std::string::npos) << e;
}

// The cancellation flag (Ctrl-C) ends every loop over input.
TEST_F(BagHostile, ACancellationBeforeTheCallEndsEveryReaderWithCancelled) {
  const std::string big_schema = [] {
    std::string t = "float64 x0\n";
    for (int i = 1; i < 10000; ++i) t += "float64 x" + std::to_string(i) + "\n";
    return t;
  }();
  RequestCancellation();
  EXPECT_THROW(ReadBagInfo(kData + "long_zstd.mcap"), Cancelled);          // summary and chunks
  EXPECT_THROW(ReadBagInfo(kData + "long_nosummary.mcap"), Cancelled);     // a scan
  EXPECT_THROW(ReadBagInfo(kData + "short_sqlite"), Cancelled);            // SQLite statements
  EXPECT_THROW(ReadBagInfo(kData + "short_file_zstd_db3"), Cancelled);     // file decompression
  EXPECT_THROW(bag::ParseRos2Msg("p/A", big_schema), Cancelled);           // definitions
  ResetCancellation();
  EXPECT_NO_THROW(ReadBagInfo(kData + "short_sqlite"));
}

}  // namespace
}  // namespace cleggtune
