// The bag reader against the fixtures of tests/data/bags, written by the
// public MCAP / CDR libraries (make_fixtures.mjs): every storage variant is
// read and decoded, and the values, stamps and counts equal what the script
// recorded in fixtures.json.
#include "cleggtune/ident/bag.h"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "cleggtune/common/config_error.h"
#include "test_util/cli_runner.h"
#include "test_util/expect_contains.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";

const json& Manifest() {
  static const json m = [] {
    std::ifstream in(kData + "fixtures.json");
    return json::parse(in);
  }();
  return m;
}

std::int64_t Ns(const json& j) { return std::stoll(j.get<std::string>()); }

std::vector<BagSeries> ReadVelocities(const std::string& file, BagStamps stamps = BagStamps::kAuto,
                                      bool stamped_commands = false) {
  BagSeriesRequest c, o;
  c.topic = "/cmd_vel";
  c.fields = stamped_commands ? std::vector<std::string>{"twist.linear.x", "twist.angular.z"}
                              : std::vector<std::string>{"linear.x", "angular.z"};
  c.stamps = stamps;
  o.topic = "/odom";
  o.fields = {"twist.twist.linear.x", "twist.twist.angular.z"};
  o.stamps = stamps;
  return ReadBagSeries(kData + file, {c, o});
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// The short run is noise-free and written exactly: every command and every
// odometry value and stamp must come back bit for bit, from each storage.
TEST(BagReader, EveryStorageOfTheShortRunGivesTheScriptsValuesExactly) {
  const json& run = Manifest()["short"];
  const std::int64_t t0 = Ns(Manifest()["t0_ns"]);
  for (const char* file : {"short_plain.mcap", "short_lz4.mcap", "short_sqlite/short_sqlite_0.db3", "short_sqlite"}) {
    SCOPED_TRACE(file);
    const std::vector<BagSeries> s = ReadVelocities(file);
    ASSERT_EQ(s[0].stamp_ns.size(), run["commands"].get<std::size_t>());
    ASSERT_EQ(s[1].stamp_ns.size(), run["odometry"].get<std::size_t>());
    EXPECT_EQ(s[0].type, "geometry_msgs/msg/Twist");
    EXPECT_EQ(s[1].type, "nav_msgs/msg/Odometry");
    EXPECT_FALSE(s[0].header_stamps);  // Twist: the log time
    EXPECT_TRUE(s[1].header_stamps);   // Odometry: header.stamp
    for (std::size_t k = 0; k < s[0].stamp_ns.size(); ++k) {
      ASSERT_EQ(s[0].stamp_ns[k], t0 + run["command_t_ns"][k].get<std::int64_t>()) << k;
      ASSERT_EQ(s[0].values[0][k], run["u_ref"][k].get<double>()) << k;
      ASSERT_EQ(s[0].values[1][k], run["omega_ref"][k].get<double>()) << k;
    }
    for (std::size_t k = 0; k < s[1].stamp_ns.size(); ++k) {
      ASSERT_EQ(s[1].stamp_ns[k], t0 + run["odometry_t_ns"][k].get<std::int64_t>()) << k;
      ASSERT_EQ(s[1].values[0][k], run["u"][k].get<double>()) << k;
      ASSERT_EQ(s[1].values[1][k], run["omega"][k].get<double>()) << k;
    }
  }
}

TEST(BagReader, LongRunVariantsAgreeWithTheScriptAndWithEachOther) {
  const json& run = Manifest()["long"];
  const std::int64_t t0 = Ns(Manifest()["t0_ns"]);
  const std::vector<BagSeries> zstd = ReadVelocities("long_zstd.mcap");
  const std::vector<BagSeries> scan = ReadVelocities("long_nosummary.mcap");
  // Big-endian CDR, TwistStamped commands stamped with the switch instant.
  const std::vector<BagSeries> be = ReadVelocities("long_be_stamped.mcap", BagStamps::kAuto, true);
  for (const auto* s : {&zstd, &scan, &be}) {
    ASSERT_EQ((*s)[0].stamp_ns.size(), 400u);
    ASSERT_EQ((*s)[1].stamp_ns.size(), 1000u);
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ((*s)[0].stamp_ns[k], t0 + run["command_t_ns"][k].get<std::int64_t>());
      EXPECT_EQ((*s)[0].values[0][k], run["u_ref"][k].get<double>());
      EXPECT_EQ((*s)[1].values[1][k], run["omega"][k].get<double>());
    }
    EXPECT_EQ((*s)[1].values[0].back(), run["u_last"].get<double>());
    EXPECT_EQ((*s)[1].stamp_ns.back(), Ns(run["last_odometry_ns"]));
  }
  EXPECT_TRUE(be[0].header_stamps);
  EXPECT_EQ(zstd[1].values, scan[1].values);
  EXPECT_EQ(zstd[1].values, be[1].values);
  EXPECT_EQ(zstd[0].stamp_ns, be[0].stamp_ns);  // log time of Twist = header stamp of TwistStamped
  // stamps: receive takes the log time: the switch instant plus the latency.
  const std::vector<BagSeries> receive = ReadVelocities("long_be_stamped.mcap", BagStamps::kReceive, true);
  EXPECT_FALSE(receive[0].header_stamps);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(receive[0].stamp_ns[k], t0 + run["command_t_ns"][k].get<std::int64_t>() +
                                          run["command_latency_ns"][k].get<std::int64_t>());
  }
}

TEST(BagReader, InfoFromTheSummaryAndFromAScanAgree) {
  const BagInfo a = ReadBagInfo(kData + "long_zstd.mcap");
  const BagInfo b = ReadBagInfo(kData + "long_nosummary.mcap");
  EXPECT_TRUE(a.summary);
  EXPECT_FALSE(b.summary);
  for (const BagInfo* i : {&a, &b}) {
    EXPECT_EQ(i->storage, "mcap");
    EXPECT_EQ(i->compression, "zstd");
    EXPECT_EQ(i->messages, 1400u);
    ASSERT_EQ(i->topics.size(), 2u);
    EXPECT_EQ(i->topics[0].name, "/cmd_vel");
    EXPECT_EQ(i->topics[0].count, 400u);
    EXPECT_EQ(i->topics[1].type, "nav_msgs/msg/Odometry");
    EXPECT_EQ(i->topics[1].count, 1000u);
    // 400 commands 50 ms apart (+-3 ms jitter on the ends): 19.95 Hz.
    EXPECT_NEAR(i->topics[0].Rate(), 399.0 / 19.95, 0.02);
    EXPECT_EQ(i->start_ns, Ns(Manifest()["long"]["first_command_ns"]));
  }
  EXPECT_EQ(a.topics[1].first_ns, b.topics[1].first_ns);
  EXPECT_EQ(a.topics[1].last_ns, b.topics[1].last_ns);
  EXPECT_EQ(a.end_ns, b.end_ns);
  EXPECT_EQ(ReadBagInfo(kData + "short_lz4.mcap").compression, "lz4");
  EXPECT_EQ(ReadBagInfo(kData + "short_plain.mcap").compression, "none");
  const BagInfo sql = ReadBagInfo(kData + "short_sqlite");
  EXPECT_EQ(sql.storage, "sqlite3");
  EXPECT_EQ(sql.messages, 140u);
}

TEST(BagReader, BagDirectoryWithMcapStorageAndRefusedCompressionModes) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-bagdir-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(kData + "short_lz4.mcap", dir / "run_0.mcap");
  const std::string meta = "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n"
                           "  relative_file_paths:\n    - run_0.mcap\n  compression_format: \"\"\n"
                           "  compression_mode: \"\"\n";
  std::ofstream(dir / "metadata.yaml") << meta;
  BagSeriesRequest odom;
  odom.topic = "/odom";
  odom.fields = {"twist.twist.linear.x"};
  const std::vector<BagSeries> a = ReadBagSeries(dir.string(), {odom});
  const std::vector<BagSeries> b = ReadBagSeries(kData + "short_lz4.mcap", {odom});
  EXPECT_EQ(a[0].values, b[0].values);
  EXPECT_EQ(a[0].stamp_ns, b[0].stamp_ns);
  std::string zipped = meta;
  zipped.replace(zipped.find("compression_mode: \"\""), 20, "compression_mode: FILE");
  std::ofstream(dir / "metadata.yaml") << zipped;
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(dir.string()); }), "compression_mode FILE");
  fs::remove(dir / "metadata.yaml");
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo(dir.string()); }), "must hold the bag's metadata.yaml");
  fs::remove_all(dir);
}

// An odometry publisher that leaves header.stamp at zero: a copy of the
// SQLite fixture with the stamp bytes (CDR payload bytes 0..7) zeroed.
TEST(BagReader, HeaderStampsThatDoNotChangeAreRefusedWithAHint) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-zerostamp-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db_path = dir / "zero.db3";
  fs::copy_file(kData + "short_sqlite/short_sqlite_0.db3", db_path);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  std::vector<std::pair<std::int64_t, std::string>> rows;
  sqlite3_stmt* select = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT id, data FROM messages WHERE topic_id = 2", -1, &select, nullptr), SQLITE_OK);
  while (sqlite3_step(select) == SQLITE_ROW) {
    std::string blob(static_cast<const char*>(sqlite3_column_blob(select, 1)), sqlite3_column_bytes(select, 1));
    std::fill(blob.begin() + 4, blob.begin() + 12, '\0');
    rows.emplace_back(sqlite3_column_int64(select, 0), blob);
  }
  sqlite3_finalize(select);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr), SQLITE_OK);  // one commit, not 100 fsyncs
  sqlite3_stmt* update = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "UPDATE messages SET data = ? WHERE id = ?", -1, &update, nullptr), SQLITE_OK);
  for (const auto& [id, blob] : rows) {
    sqlite3_bind_blob(update, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
    sqlite3_bind_int64(update, 2, id);
    ASSERT_EQ(sqlite3_step(update), SQLITE_DONE);
    sqlite3_reset(update);
  }
  sqlite3_finalize(update);
  ASSERT_EQ(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagLog(db_path.string(), {}, "logs[0]"); }),
                  "logs[0].topics.odometry: topic /odom: only 1 distinct header stamps among 100 messages (does its "
                  "publisher fill header.stamp?); use `stamps: receive`");
  BagLogOptions receive;
  receive.stamps = BagStamps::kReceive;
  EXPECT_EQ(ReadBagLog(db_path.string(), receive, "logs[0]").size(), 100u);
  fs::remove_all(dir);
}

// A file cut inside a chunk (as a crashed recorder leaves it) is read up to
// its last complete record, with a warning that names the byte offset of the
// cut (it used to be an error; see docs/identification.md for why).
TEST(BagReader, TruncatedFileIsReadUpToTheCutWithAWarningNamingTheByteOffset) {
  const json& t = Manifest()["truncated"];
  BagInfo info;
  BagSeriesRequest c;
  c.topic = "/cmd_vel";
  c.fields = {"linear.x", "angular.z"};
  const std::vector<BagSeries> part = ReadBagSeries(kData + "short_truncated.mcap", {c}, "", {}, &info);
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_CONTAINS(info.warnings[0], "short_truncated.mcap: byte offset " +
                                        std::to_string(t["second_chunk_offset"].get<int>()) + ": the Chunk record");
  EXPECT_CONTAINS(info.warnings[0], "is cut by the end of the file at byte " + std::to_string(t["bytes"].get<int>()));
  // What was read is the start of the whole recording, exactly.
  const std::vector<BagSeries> whole = ReadBagSeries(kData + "short_lz4.mcap", {c});
  ASSERT_GT(part[0].stamp_ns.size(), 0u);
  ASSERT_LT(part[0].stamp_ns.size(), whole[0].stamp_ns.size());
  for (std::size_t i = 0; i < part[0].stamp_ns.size(); ++i) {
    EXPECT_EQ(part[0].stamp_ns[i], whole[0].stamp_ns[i]);
    EXPECT_EQ(part[0].values[0][i], whole[0].values[0][i]);
  }
  // A file cut at a record boundary has no footer either.
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-bag-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ifstream in(kData + "short_lz4.mcap", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir / "cut.mcap", std::ios::binary) << bytes.substr(0, t["second_chunk_offset"].get<std::size_t>());
    std::ofstream(dir / "junk.mcap", std::ios::binary) << "not a bag at all";
  }
  const BagInfo cut = ReadBagInfo((dir / "cut.mcap").string());
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_CONTAINS(cut.warnings[0], "the file ends after its last complete record; the file has no MCAP footer");
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagInfo((dir / "junk.mcap").string()); }), "neither an MCAP file nor an SQLite");
  // Through the CLI: exit 0, the warning on stderr.
  const auto o = testing_util::RunCli("bag-info '" + kData + "short_truncated.mcap'", dir);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_CONTAINS(o.err, "warning: ");
  EXPECT_CONTAINS(o.err, "byte offset " + std::to_string(t["second_chunk_offset"].get<int>()));
  fs::remove_all(dir);
}

TEST(BagReader, UnknownTopicListsTheBagsTopicsWithTypesAndCounts) {
  BagLogOptions options;
  options.odometry_topic = "/odometry/filtered";
  const std::string e = ErrorOf([&] { ReadBagLog(kData + "long_zstd.mcap", options, "logs[0]"); });
  EXPECT_CONTAINS(e, "logs[0].topics.odometry: the bag has no topic '/odometry/filtered'; its topics:");
  EXPECT_CONTAINS(e, "Topic: /cmd_vel | Type: geometry_msgs/msg/Twist | Count: 400");
  EXPECT_CONTAINS(e, "Topic: /odom | Type: nav_msgs/msg/Odometry | Count: 1000");
}

TEST(BagReader, UnknownFieldListsTheTypesNumericFields) {
  BagLogOptions options;
  options.fields[2] = "twist.linear.x";  // Odometry has twist.twist.linear.x
  const std::string e = ErrorOf([&] { ReadBagLog(kData + "short_plain.mcap", options, "logs[0]"); });
  EXPECT_CONTAINS(e, "logs[0].fields.u: topic /odom: nav_msgs/Odometry has no field 'twist.linear.x'");
  EXPECT_CONTAINS(e, "twist.twist.linear.x");
  EXPECT_CONTAINS(e, "header.stamp.sec");
  // stamps: header on a type without a header.
  options = {};
  options.stamps = BagStamps::kHeader;
  EXPECT_CONTAINS(ErrorOf([&] { ReadBagLog(kData + "short_plain.mcap", options, "logs[0]"); }),
                  "logs[0].topics.command: stamps: header, but topic /cmd_vel (geometry_msgs/msg/Twist) has no "
                  "std_msgs/Header");
}

TEST(BagReader, BagLogIsInSecondsFromTheFirstCommandWithExactStamps) {
  const json& run = Manifest()["short"];
  const PlatformLog log = ReadBagLog(kData + "short_plain.mcap", {}, "logs[0]");
  ASSERT_EQ(log.command.size(), 40u);
  ASSERT_EQ(log.size(), 100u);
  EXPECT_EQ(log.command.t[0], 0.0);
  for (std::size_t k = 0; k < log.size(); ++k) {
    ASSERT_DOUBLE_EQ(log.t[k], 1e-9 * run["odometry_t_ns"][k].get<double>());
  }
  EXPECT_EQ(log.time.unit, TimeUnit::kNanoseconds);
  EXPECT_TRUE(log.time.epoch);
  EXPECT_NEAR(log.time.origin_seconds, 1700000000.123456789, 1e-6);
  EXPECT_NEAR(log.time.median_interval, 0.02, 0.002);
  EXPECT_FALSE(log.SharedStamps());
  // The window keeps the command that holds at its start.
  BagLogOptions w;
  w.window = std::array<double, 2>{0.5, 1.5};
  const PlatformLog part = ReadBagLog(kData + "short_plain.mcap", w, "logs[0]");
  EXPECT_GE(part.t.front(), 0.5);
  EXPECT_LE(part.t.back(), 1.5);
  EXPECT_LE(part.command.t.front(), 0.5);
  EXPECT_GT(part.command.t[1], 0.5);
}

TEST(BagInfoCli, PrintsTopicsLikeRos2BagInfoAndJson) {
  const fs::path dir = fs::temp_directory_path() / ("cleggtune-baginfo-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto text = testing_util::RunCli("bag-info '" + kData + "long_zstd.mcap'", dir);
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_CONTAINS(text.out, "Storage id:        mcap (24 chunks, compression zstd, summary and indexes)");
  EXPECT_CONTAINS(text.out, "Messages:          1400");
  EXPECT_CONTAINS(text.out, "Topic: /odom    | Type: nav_msgs/msg/Odometry   | Count: 1000 | Rate: 50.00 Hz");
  const auto j = testing_util::RunCli("bag-info --json '" + kData + "short_sqlite'", dir);
  EXPECT_EQ(j.code, 0) << j.err;
  const json info = json::parse(j.out);
  EXPECT_EQ(info["storage"], "sqlite3");
  EXPECT_EQ(info["topics"][1]["name"], "/odom");
  EXPECT_EQ(info["topics"][1]["count"], 100);
  const auto missing = testing_util::RunCli("bag-info '" + (dir / "nope.mcap").string() + "'", dir);
  EXPECT_EQ(missing.code, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cleggtune
