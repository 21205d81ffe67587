// rosbag2 SQLite3 storage (the one file that calls libsqlite3): tables
//   topics(id, name, type, serialization_format, offered_qos_profiles, ...)
//   messages(id, topic_id, timestamp, data)       timestamp: receive time, ns
// and, from Iron on, message_definitions(topic_type, encoding,
// encoded_message_definition, ...). Without that table the types' built-in
// definitions are used (ros2_message.h).
#include <sqlite3.h>

#include <map>
#include <memory>
#include <set>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "ident/bag/ros2_message.h"
#include "ident/bag/storage.h"

namespace cleggtune::bag {
namespace {

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
struct StatementFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

class SqliteBag {
 public:
  SqliteBag(const std::string& path, const std::string& key) : path_(path), key_(key) {
    CheckInputFile(path, "bag");
    sqlite3* raw = nullptr;
    // Read-only and immutable: a bag is never written here, and no journal
    // or lock files are created beside it.
    std::string escaped;  // URI: '%', '?' and '#' in the path are escaped
    for (char c : path) {
      if (c == '%') escaped += "%25";
      else if (c == '?') escaped += "%3f";
      else if (c == '#') escaped += "%23";
      else escaped += c;
    }
    const std::string uri = "file:" + escaped + "?immutable=1";
    const int rc = sqlite3_open_v2(uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    db_.reset(raw);
    if (rc != SQLITE_OK) Fail("sqlite3_open_v2", rc);
  }

  [[noreturn]] void Fail(const std::string& call, int rc) const {
    const char* message = db_ ? sqlite3_errmsg(db_.get()) : sqlite3_errstr(rc);
    throw ConfigError(path_, 0, key_, "SQLite (" + call + "): " + (message ? message : sqlite3_errstr(rc)) +
                                          " (is this a rosbag2 .db3 file?)");
  }

  Statement Prepare(const std::string& sql) const {
    sqlite3_stmt* raw = nullptr;
    const int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
    Statement s(raw);
    if (rc != SQLITE_OK) Fail("sqlite3_prepare_v2 \"" + sql + "\"", rc);
    return s;
  }

  // Steps: true for a row, false at the end; throws on errors.
  bool Step(sqlite3_stmt* s, const char* what) const {
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail(std::string("sqlite3_step, ") + what, rc);
  }

  bool HasTable(const std::string& name) const {
    Statement s = Prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
    if (sqlite3_bind_text(s.get(), 1, name.c_str(), -1, SQLITE_TRANSIENT) != SQLITE_OK) Fail("sqlite3_bind_text", 0);
    return Step(s.get(), "sqlite_master");
  }

  static std::string Text(sqlite3_stmt* s, int column) {
    const unsigned char* t = sqlite3_column_text(s, column);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

  void Read(const MessageVisitor& visitor, BagInfo* info) {
    if (!HasTable("topics") || !HasTable("messages")) {
      throw ConfigError(path_, 0, key_, "an SQLite file without the rosbag2 tables 'topics' and 'messages'");
    }
    struct Topic {
      std::string name, type, format;
      int wanted = -1;
    };
    std::map<std::int64_t, Topic> topics;
    {
      Statement s = Prepare("SELECT id, name, type, serialization_format FROM topics");
      while (Step(s.get(), "topics")) {
        Topic t{Text(s.get(), 1), Text(s.get(), 2), Text(s.get(), 3), -1};
        for (std::size_t i = 0; i < visitor.topics.size(); ++i) {
          if (visitor.topics[i] == t.name) t.wanted = static_cast<int>(i);
        }
        topics[sqlite3_column_int64(s.get(), 0)] = t;
      }
    }
    std::map<std::string, std::pair<std::string, std::string>> definitions;  // type -> (encoding, text)
    if (HasTable("message_definitions")) {
      Statement s = Prepare("SELECT topic_type, encoding, encoded_message_definition FROM message_definitions");
      while (Step(s.get(), "message_definitions")) {
        definitions[Text(s.get(), 0)] = {Text(s.get(), 1), Text(s.get(), 2)};
      }
    }
    std::uint64_t total = 0;
    {
      Statement s = Prepare("SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id");
      while (Step(s.get(), "messages")) {
        const auto t = topics.find(sqlite3_column_int64(s.get(), 0));
        const std::uint64_t n = static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 1));
        total += n;
        if (t == topics.end()) continue;
        BagTopic bt;
        bt.name = t->second.name;
        bt.type = t->second.type;
        bt.serialization_format = t->second.format;
        bt.count = n;
        bt.first_ns = sqlite3_column_int64(s.get(), 2);
        bt.last_ns = sqlite3_column_int64(s.get(), 3);
        info->topics.push_back(bt);
        info->start_ns = info->start_ns ? std::min(info->start_ns, bt.first_ns) : bt.first_ns;
        info->end_ns = std::max(info->end_ns, bt.last_ns);
      }
      for (const auto& [id, t] : topics) {  // topics without messages
        bool listed = false;
        for (const BagTopic& bt : info->topics) listed = listed || bt.name == t.name;
        if (!listed) info->topics.push_back(BagTopic{t.name, t.type, t.format, 0, 0, 0});
      }
    }
    info->messages += total;
    info->storage = "sqlite3";
    info->files.push_back(path_);
    info->bytes += static_cast<std::uint64_t>(InputFile::Open(path_, "bag").size());
    if (visitor.topics.empty()) return;

    std::string ids;
    for (const auto& [id, t] : topics) {
      if (t.wanted >= 0) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    }
    if (ids.empty()) return;
    std::set<int> announced;
    Statement s = Prepare("SELECT topic_id, timestamp, data, id FROM messages WHERE topic_id IN (" + ids +
                          ") ORDER BY timestamp, id");
    std::uint64_t rows = 0;
    while (Step(s.get(), "messages")) {
      const Topic& t = topics.at(sqlite3_column_int64(s.get(), 0));
      if (!announced.count(t.wanted)) {
        announced.insert(t.wanted);
        TopicSchema ts;
        ts.type = t.type;
        ts.message_encoding = t.format;
        const auto d = definitions.find(t.type);
        if (d != definitions.end() && !d->second.second.empty()) {
          ts.encoding = d->second.first;
          ts.text = d->second.second;
        }
        visitor.on_topic(static_cast<std::size_t>(t.wanted), ts);
      }
      const std::int64_t stamp = sqlite3_column_int64(s.get(), 1);
      const void* blob = sqlite3_column_blob(s.get(), 2);
      const int bytes = sqlite3_column_bytes(s.get(), 2);
      visitor.on_message(static_cast<std::size_t>(t.wanted), stamp, static_cast<const std::uint8_t*>(blob),
                         static_cast<std::size_t>(bytes < 0 ? 0 : bytes),
                         "messages row id " + std::to_string(sqlite3_column_int64(s.get(), 3)));
      if (++rows % 65536 == 0) {
        ThrowIfCancelled();
        // Bytes in proportion to the rows (SQLite reads pages, not a stream).
        const std::uint64_t bytes = info->bytes;
        const double done = total ? static_cast<double>(bytes) * static_cast<double>(rows) / static_cast<double>(total) : 0.0;
        if (visitor.progress) visitor.progress({static_cast<std::uint64_t>(done), bytes, rows});
      }
    }
  }

 private:
  std::string path_, key_;
  Db db_;
};

}  // namespace

void ReadSqliteFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info) {
  SqliteBag(path, key).Read(visitor, info);
}

}  // namespace cleggtune::bag
