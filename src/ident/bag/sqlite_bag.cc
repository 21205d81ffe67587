// rosbag2 SQLite3 storage (the one file that calls libsqlite3): tables
//   topics(id, name, type, serialization_format, offered_qos_profiles, ...)
//   messages(id, topic_id, timestamp, data)       timestamp: receive time, ns
// and, from Iron on, message_definitions(topic_type, encoding,
// encoded_message_definition, ...). Without that table the types' built-in
// definitions are used (ros2_message.h).
//
// Hostile files: a value may not be longer than the file (SQLITE_LIMIT_LENGTH),
// and the messages together may not hold more bytes than the file (a
// generated column such as zeroblob(1e9) holds bytes no file stores); every
// statement polls the cancellation flag (a progress handler) and so does the
// row loop; stamps must be INTEGER ns >= 0 (a TEXT, REAL or NULL stamp is
// refused naming its row); a topic name has one type.
#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/printable.h"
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

// Progress handler: a nonzero return interrupts the statement.
int Interrupted(void*) { return CancellationRequested() ? 1 : 0; }

class SqliteBag {
 public:
  SqliteBag(const std::string& path, const std::string& key, const std::vector<std::uint8_t>* contents)
      : path_(path), key_(key) {
    sqlite3* raw = nullptr;
    if (contents) {  // a decompressed file: read-only from memory
      const int rc = sqlite3_open_v2(":memory:", &raw, SQLITE_OPEN_READWRITE, nullptr);
      db_.reset(raw);
      if (rc != SQLITE_OK) Fail("sqlite3_open_v2", rc);
      const int d = sqlite3_deserialize(db_.get(), "main", const_cast<unsigned char*>(contents->data()),
                                        static_cast<sqlite3_int64>(contents->size()),
                                        static_cast<sqlite3_int64>(contents->size()), SQLITE_DESERIALIZE_READONLY);
      if (d != SQLITE_OK) Fail("sqlite3_deserialize", d);
      Limit(contents->size());
      return;
    }
    file_bytes_ = InputFile::Open(path, "bag").size();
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
    Limit(file_bytes_);
  }

  // No value longer than the file; statements poll the cancellation flag.
  void Limit(std::uint64_t bytes) {
    bytes_ = bytes;
    const std::uint64_t limit = std::max<std::uint64_t>(bytes, 1u << 20);
    sqlite3_limit(db_.get(), SQLITE_LIMIT_LENGTH, static_cast<int>(std::min<std::uint64_t>(limit, 1000000000)));
    sqlite3_progress_handler(db_.get(), 10000, Interrupted, nullptr);
  }

  [[noreturn]] void Fail(const std::string& call, int rc) const {
    if (rc == SQLITE_INTERRUPT || (db_ && sqlite3_errcode(db_.get()) == SQLITE_INTERRUPT)) ThrowIfCancelled();
    const char* message = db_ ? sqlite3_errmsg(db_.get()) : sqlite3_errstr(rc);
    throw ConfigError(path_, 0, key_, "SQLite (" + call + "): " + Printable(message ? message : sqlite3_errstr(rc)) +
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
      std::map<std::string, std::string> types;  // name -> type: one type per topic
      Statement s = Prepare("SELECT id, name, type, serialization_format FROM topics");
      while (Step(s.get(), "topics")) {
        ThrowIfCancelled();
        Topic t{Text(s.get(), 1), Text(s.get(), 2), Text(s.get(), 3), -1};
        const auto [it, added] = types.emplace(t.name, t.type);
        if (!added && it->second != t.type) {
          throw ConfigError(path_, 0, key_, "table topics, id " + std::to_string(sqlite3_column_int64(s.get(), 0)) +
                                                ": topic " + Printable(t.name) + " has two message types, " +
                                                Printable(it->second) + " and " + Printable(t.type) + "; not read");
        }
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
        ThrowIfCancelled();
        definitions[Text(s.get(), 0)] = {Text(s.get(), 1), Text(s.get(), 2)};
      }
    }
    // Stamps are INTEGER ns since the epoch, >= 0: anything else (TEXT, REAL,
    // NULL, negative) would become a wrong time silently.
    {
      Statement s = Prepare(
          "SELECT id, typeof(timestamp), substr(quote(timestamp), 1, 40) FROM messages "
          "WHERE typeof(timestamp) != 'integer' OR timestamp < 0 LIMIT 1");
      if (Step(s.get(), "messages")) {
        throw ConfigError(path_, 0, key_, "messages row id " + std::to_string(sqlite3_column_int64(s.get(), 0)) +
                                              ": timestamp " + Printable(Text(s.get(), 2)) + " (" +
                                              Text(s.get(), 1) + ") is not an INTEGER of ns since the epoch >= 0");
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
    info->bytes += file_bytes_;
    if (visitor.topics.empty()) return;

    std::string ids;
    for (const auto& [id, t] : topics) {
      if (t.wanted >= 0) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    }
    if (ids.empty()) return;
    // The messages' data may not hold more bytes than the file: a generated
    // column (zeroblob(1e9)) would otherwise fill the ordered read's sorter.
    // (length() of a blob does not expand a zeroblob.)
    {
      Statement sum = Prepare(
          "SELECT COUNT(*), TOTAL(CASE WHEN typeof(data) = 'blob' THEN length(data) "
          "ELSE length(CAST(data AS BLOB)) END) FROM messages WHERE topic_id IN (" + ids + ")");
      if (Step(sum.get(), "messages") && sqlite3_column_double(sum.get(), 1) > static_cast<double>(bytes_)) {
        throw ConfigError(path_, 0, key_, "table messages: the data of the " +
                                              std::to_string(sqlite3_column_int64(sum.get(), 0)) +
                                              " messages of the topics read hold " +
                                              std::to_string(static_cast<std::uint64_t>(sqlite3_column_double(sum.get(), 1))) +
                                              " bytes, more than the file's " + std::to_string(bytes_) +
                                              " (a generated or computed data column?): not read");
      }
    }
    std::set<int> announced;
    Statement s = Prepare("SELECT topic_id, timestamp, data, id FROM messages WHERE topic_id IN (" + ids +
                          ") ORDER BY timestamp, id");
    std::uint64_t rows = 0, delivered = 0;
    while (Step(s.get(), "messages")) {
      ThrowIfCancelled();
      const auto found = topics.find(sqlite3_column_int64(s.get(), 0));
      if (found == topics.end()) continue;
      const Topic& t = found->second;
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
      // (the size first: sqlite3_column_bytes does not expand a zeroblob)
      const int bytes = sqlite3_column_bytes(s.get(), 2);
      delivered += static_cast<std::uint64_t>(bytes < 0 ? 0 : bytes);
      if (delivered > bytes_) {
        throw ConfigError(path_, 0, key_, "messages row id " + std::to_string(sqlite3_column_int64(s.get(), 3)) +
                                              ": the messages read so far hold " + std::to_string(delivered) +
                                              " bytes, more than the file's " + std::to_string(bytes_) +
                                              " (a generated or computed data column?): not read");
      }
      const void* blob = sqlite3_column_blob(s.get(), 2);
      visitor.on_message(static_cast<std::size_t>(t.wanted), stamp, static_cast<const std::uint8_t*>(blob),
                         static_cast<std::size_t>(bytes < 0 ? 0 : bytes),
                         "messages row id " + std::to_string(sqlite3_column_int64(s.get(), 3)));
      if (++rows % 65536 == 0) {
        // Bytes in proportion to the rows (SQLite reads pages, not a stream).
        const std::uint64_t bytes = info->bytes;
        const double done = total ? static_cast<double>(bytes) * static_cast<double>(rows) / static_cast<double>(total) : 0.0;
        if (visitor.progress) visitor.progress({static_cast<std::uint64_t>(done), bytes, rows});
      }
    }
  }

 private:
  std::string path_, key_;
  std::uint64_t file_bytes_ = 0;  // counted in BagInfo::bytes (0 for a decompressed file)
  std::uint64_t bytes_ = 0;       // what the database holds
  Db db_;
};

}  // namespace

void ReadSqliteFile(const std::string& path, const std::string& key, const MessageVisitor& visitor, BagInfo* info,
                    const std::vector<std::uint8_t>* contents) {
  SqliteBag(path, key, contents).Read(visitor, info);
}

}  // namespace cleggtune::bag
