// The table of log sources (cleggtune/ident/log_source.h): every kind is
// recognised by content, reads through its entry, takes its own keys and
// refuses the other kinds' keys with a message naming both; and
// summary.json's `config` is written from the key declarations, so it
// holds every key the study file has (nothing written by hand to forget).
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/ident_study.h"
#include "cleggtune/ident/log_source.h"
#include "test_util/expect_contains.h"
#include "test_util/test_dir.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;

const std::string kBags = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";
const std::string kCsv = std::string(CLEGGTUNE_SOURCE_DIR) + "/data/platform.csv";

TEST(LogSourceTable, RecognisesEveryKindByContentWithCsvLast) {
  EXPECT_EQ(RecogniseLogSource(kBags + "short_plain.mcap").name, "mcap");
  EXPECT_EQ(RecogniseLogSource(kBags + "short_sqlite/short_sqlite_0.db3").name, "sqlite3");
  EXPECT_EQ(RecogniseLogSource(kBags + "short_file_zstd_mcap/short_file_zstd_mcap_0.mcap.zstd").name, "zstd");
  EXPECT_EQ(RecogniseLogSource(kBags + "short_sqlite").name, "directory");
  EXPECT_EQ(RecogniseLogSource(kCsv).name, "csv");
  EXPECT_EQ(RecogniseLogSource("/no/such/file.mcap").name, "csv");  // its reader says it is missing
  ASSERT_FALSE(LogSourceTypes().empty());
  EXPECT_EQ(&DefaultLogSource(), &LogSourceTypes().back());
  std::set<std::string> names;
  for (const LogSourceType& t : LogSourceTypes()) {
    EXPECT_TRUE(names.insert(t.name).second) << "listed twice: " << t.name;
    EXPECT_NE(t.recognise, nullptr) << t.name;
    EXPECT_NE(t.read, nullptr) << t.name;
    EXPECT_FALSE(t.keys_for.empty() || t.is_what.empty() || t.noun.empty() || t.records.empty()) << t.name;
  }
}

// A bag file and the same bag's directory read to the same log through
// their entries; the CSV reads through its own.
TEST(LogSourceTable, EachEntryReadsItsKind) {
  const fs::path dir = kBags + "short_sqlite";
  const IdentifyStudy s = ParseIdentifyStudy("name: t\nlogs:\n  - " + (dir / "short_sqlite_0.db3").string() +
                                                 "\n  - " + dir.string() + "\n  - {path: " + kCsv +
                                                 ", columns: {t: time, u_ref: cmd_vel.linear.x, omega_ref: "
                                                 "cmd_vel.angular.z, u: odom.twist.linear.x, omega: "
                                                 "odom.twist.angular.z}}\n",
                                             "study.yaml");
  ASSERT_EQ(s.logs.size(), 3u);
  EXPECT_EQ(s.logs[0].type->name, "sqlite3");
  EXPECT_EQ(s.logs[1].type->name, "directory");
  EXPECT_EQ(s.logs[2].type->name, "csv");
  std::vector<std::uint64_t> rows(3, 0);
  const std::vector<PlatformLog> logs =
      ReadStudyLogs(s, [&](std::size_t l, const LogReadProgress& p) { rows[l] = p.rows; });
  ASSERT_EQ(logs.size(), 3u);
  EXPECT_EQ(logs[0].t, logs[1].t);
  EXPECT_EQ(logs[0].u, logs[1].u);
  EXPECT_EQ(logs[0].command.u_ref, logs[1].command.u_ref);
  EXPECT_GT(logs[2].size(), 100u);
  EXPECT_GT(rows[2], 100u);  // the CSV reader's progress reached the caller
}

// Every kind refuses the keys of every other kind, naming both; a key of a
// bag beside a missing path says the path is missing.
TEST(LogSourceTable, KeysOfAnotherKindAreRefusedNamingBothKinds) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {kBags + "short_plain.mcap", "is a ROS 2 bag"},
      {kBags + "short_sqlite/short_sqlite_0.db3", "is a ROS 2 bag"},
      {kBags + "short_sqlite", "is a ROS 2 bag"},
      {kCsv, "is read as a CSV log"}};
  const std::vector<std::pair<std::string, std::string>> csv_keys = {{"columns", "{t: x}"}, {"time_unit", "s"}};
  const std::vector<std::pair<std::string, std::string>> bag_keys = {
      {"topics", "{command: /a, odometry: /b}"}, {"fields", "{u: a.b}"}, {"stamps", "receive"}};
  for (const auto& [path, what] : files) {
    const bool csv = path == kCsv;
    for (const auto& [key, value] : csv ? bag_keys : csv_keys) {
      const std::string text = "name: t\nlogs:\n  - {path: " + path + ", " + key + ": " + value + "}\n";
      try {
        (void)ParseIdentifyStudy(text, "study.yaml");
        ADD_FAILURE() << key << " accepted for " << path;
      } catch (const ConfigError& e) {
        EXPECT_CONTAINS(e.what(), "study.yaml:3: logs[0]." + key + ": '" + key + "' is for " +
                                      (csv ? "ROS 2 bags; " : "CSV logs; ") + path + " " + what);
      }
    }
  }
  for (const auto& [key, value] : bag_keys) {
    try {
      (void)ParseIdentifyStudy("name: t\nlogs:\n  - {path: /no/such.mcap, " + key + ": " + value + "}\n", "study.yaml");
      ADD_FAILURE() << key;
    } catch (const ConfigError& e) {
      EXPECT_CONTAINS(e.what(), "study.yaml:3: logs[0].path: no such file or directory: /no/such.mcap (a bag, as '" +
                                    key + "' says)");
    }
  }
}

// summary.json's config: every identification key of the study file, and
// per log its path, window and the keys of its kind only.
TEST(SummaryConfig, HasEveryKeyOfTheStudyFromItsDeclaration) {
  const IdentifyStudy s = ParseIdentifyStudy(
      "name: t\nlogs:\n  - {path: " + kBags + "short_plain.mcap, fields: {u: twist.twist.linear.x}, window: [0, 5]}\n"
      "  - {path: " + kCsv + ", columns: {t: time, t_command: tc}, time_unit: ms}\n"
      "identification:\n  initial: [0.3, 0.3, -0.001, 1, 0.01, 1]\n  loss_scale: 0.02\n  fixed: {B5: 0.0125}\n"
      "  reference_B: [0.26, 0.25, -5e-4, 1, 0.0026, 1.07]\n",
      "study.yaml");
  const nlohmann::json j = nlohmann::json::parse(IdentifySummaryJson(s, IdentificationResult{}));
  const nlohmann::json& config = j.at("config");
  std::set<std::string> documented;
  for (const KeyDoc& row : IdentifyKeysDoc()) {
    const std::string prefix = "identification.";
    if (row.path.rfind(prefix, 0) != 0) continue;
    const std::string rest = row.path.substr(prefix.size());
    if (rest.find('.') == std::string::npos) documented.insert(rest);
  }
  std::set<std::string> written;
  for (const auto& [key, value] : config.at("identification").items()) written.insert(key);
  EXPECT_EQ(written, documented);
  EXPECT_EQ(config.at("identification").at("initial"), nlohmann::json({0.3, 0.3, -0.001, 1.0, 0.01, 1.0}));
  EXPECT_EQ(config.at("identification").at("loss_scale"), 0.02);
  EXPECT_EQ(config.at("identification").at("weights"), "auto");
  EXPECT_EQ(config.at("identification").at("fixed"), nlohmann::json({{"B5", 0.0125}}));
  EXPECT_EQ(config.at("identification").at("bounds").at("B3"), nlohmann::json({{"min", "none"}, {"max", "none"}}));

  const nlohmann::json& bag = config.at("logs").at(0);
  EXPECT_EQ(bag, nlohmann::json({{"path", kBags + "short_plain.mcap"},
                                 {"topics", {{"command", "/cmd_vel"}, {"odometry", "/odom"}}},
                                 {"fields", {{"u", "twist.twist.linear.x"}}},
                                 {"stamps", "auto"},
                                 {"window", {0.0, 5.0}}}));
  const nlohmann::json& csv = config.at("logs").at(1);
  EXPECT_EQ(csv, nlohmann::json({{"path", kCsv},
                                 {"columns",
                                  {{"t", "time"}, {"u_ref", "u_ref"}, {"omega_ref", "omega_ref"}, {"u", "u"},
                                   {"omega", "omega"}, {"t_command", "tc"}}},
                                 {"time_unit", "ms"}}));
  // An unset block is its defaults: nothing fixed, no field named.
  const IdentifyStudy plain = ParseIdentifyStudy("name: t\nlogs:\n  - " + kBags + "short_plain.mcap\n", "study.yaml");
  const nlohmann::json p = nlohmann::json::parse(IdentifySummaryJson(plain, IdentificationResult{})).at("config");
  EXPECT_EQ(p.at("identification").at("fixed"), nlohmann::json::object());
  EXPECT_EQ(p.at("identification").at("initial"), "equation_error");
  EXPECT_EQ(p.at("logs").at(0).at("fields"), nlohmann::json::object());
  EXPECT_FALSE(p.at("logs").at(0).contains("window"));
}

}  // namespace
}  // namespace cleggtune
