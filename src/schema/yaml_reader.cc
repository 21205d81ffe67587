#include "schema/yaml_reader.h"

#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>

namespace cleggtune {
namespace yaml {

// Where the keys of a document came from. A document read from one file has
// one leaf (file only) shared by all its nodes. Merge gives every merged map
// a NodeOrigin with one entry per key, so that keys taken from the base and
// keys taken from the overlay keep their own files; below an entry whose
// value was not merged, everything comes from that entry's file.
struct NodeOrigin {
  std::string file;
  std::map<std::string, std::shared_ptr<const NodeOrigin>> keys;
};

// The constructors and composition helpers that need ConfigNode's insides.
struct ConfigNodeAccess {
  static ConfigNode Root(const YAML::Node& node, std::shared_ptr<const NodeOrigin> origin,
                         int line) {
    ConfigNode n;
    n.node_ = node;
    n.origin_ = std::move(origin);
    n.line_ = line;
    n.present_ = true;
    return n;
  }
  static const YAML::Node& Key(const ConfigNode& n) { return n.key_; }
  static const std::shared_ptr<const NodeOrigin>& Origin(const ConfigNode& n) { return n.origin_; }
  // `n` with its value replaced by a map built by the caller.
  static ConfigNode WithValue(const ConfigNode& n, const YAML::Node& value,
                              std::shared_ptr<const NodeOrigin> origin) {
    ConfigNode out = n;
    out.node_ = value;
    out.origin_ = std::move(origin);
    return out;
  }
};

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += separator;
    out += items[i];
  }
  return out;
}

// A scalar as messages quote it, shortened so a pasted blob stays readable
// and escaped so that a control character in it cannot reach the terminal
// (common/excerpt.h).
std::string QuoteForMessage(const std::string& s) {
  std::string quoted(1, '\'');
  quoted.append(EscapeForMessage(s, kMessageExcerptBytes));
  quoted.push_back('\'');
  return quoted;
}

// Plain (unquoted, untagged) scalars and those explicitly tagged as numbers
// may be read as numbers. A quoted "0.01" is deliberately a string: the
// strictness is what catches `seed: "1"` written by a script that meant a
// string field.
bool IsNumberLike(const YAML::Node& node, const char* core_tag) {
  const std::string& tag = node.Tag();
  return tag == "?" || tag == core_tag;
}

// std::from_chars rejects a leading '+', which YAML allows.
std::string_view StripPlus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
  return s;
}

template <typename T>
bool ParseInteger(const std::string& text, T* out) {
  const std::string_view s = StripPlus(text);
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, *out, 10);
  return ec == std::errc() && ptr == end;
}

bool ParseDouble(const std::string& text, double* out) {
  const std::string_view s = StripPlus(text);
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, *out, std::chars_format::general);
  return ec == std::errc() && ptr == end;
}

// Scalars YAML (1.1 or 1.2) would read as something other than a string,
// so QuoteString must quote them.
bool LooksSpecial(const std::string& s) {
  static const std::set<std::string> kWords = {
      "true", "false", "null", "yes", "no", "on", "off", "y", "n", "~", ".inf", ".nan", "-.inf"};
  if (kWords.count(Lower(s))) return true;
  double unused;
  return ParseDouble(s, &unused);
}

// The origin of `map`'s child `key` (see NodeOrigin).
std::shared_ptr<const NodeOrigin> ChildOrigin(const ConfigNode& map, const std::string& key) {
  const auto& origin = ConfigNodeAccess::Origin(map);
  if (origin && !origin->keys.empty()) {
    const auto it = origin->keys.find(key);
    if (it != origin->keys.end()) return it->second;
  }
  return origin;
}

void CheckPlainKey(const ConfigNode& parent, const YAML::Node& key) {
  if (!key.IsScalar() || key.Scalar().empty()) {
    ConfigError error(parent.file(), LineOf(key) ? LineOf(key) : parent.line(), parent.path(),
                      "map keys must be plain names");
    throw error;
  }
}

// Rejects duplicate keys: yaml-cpp keeps both, and which one a lookup finds
// is not something a user should have to know.
void CheckNoDuplicates(const ConfigNode& map) {
  std::map<std::string, int> first_line;
  for (auto it = map.yaml().begin(); it != map.yaml().end(); ++it) {
    CheckPlainKey(map, it->first);
    const std::string& key = it->first.Scalar();
    const auto [where, inserted] = first_line.emplace(key, LineOf(it->first));
    if (!inserted) {
      std::string message = "duplicate key";
      if (where->second > 0)
        message += " (first given on line " + std::to_string(where->second) + ")";
      const auto origin = ChildOrigin(map, key);
      throw ConfigError(origin ? origin->file : map.file(), LineOf(it->first),
                        JoinKey(map.path(), key), message);
    }
  }
}

// Through common/input_file.h: a device, FIFO or directory named as a config
// file is refused (never read: /dev/zero would grow without bound), and so is
// a file over the config size cap.
std::string ReadWholeFile(const std::string& path, const std::string& kind) {
  return ReadConfigFile(path, kind);
}

std::string CanonicalPath(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  if (ec) p = std::filesystem::absolute(path, ec).lexically_normal();
  return p.string();
}

// `map` with the entry `key` replaced by `value` (keeping its position), or
// removed when `value` is null. `value`'s own key node is used, so the
// entry's line stays consistent with its file.
ConfigNode ReplaceEntry(const ConfigNode& map, const std::string& key, const ConfigNode* value) {
  YAML::Node out(YAML::NodeType::Map);
  auto origin = std::make_shared<NodeOrigin>();
  origin->file = map.file();
  for (auto it = map.yaml().begin(); it != map.yaml().end(); ++it) {
    const std::string name = it->first.Scalar();
    if (name == key) {
      if (!value) continue;
      const YAML::Node& value_key = ConfigNodeAccess::Key(*value);
      out.force_insert(value_key.IsDefined() ? value_key : it->first, value->yaml());
      origin->keys[name] = ConfigNodeAccess::Origin(*value);
    } else {
      out.force_insert(it->first, it->second);
      origin->keys[name] = ChildOrigin(map, name);
    }
  }
  return ConfigNodeAccess::WithValue(map, out, std::move(origin));
}

// Composition state: the files being loaded, innermost last, to catch cycles.
class Composer {
 public:
  explicit Composer(const ComposeOptions& options) : options_(options) {}

  ConfigNode Compose(ConfigNode root, const ComposeOptions& options) {
    if (!root.IsMap()) return root;  // the caller reports what the root should be
    CheckNoDuplicates(root);
    for (const std::string& key : options.include_keys) {
      const ConfigNode entry = root[key];
      ConfigNode block;
      if (entry.IsScalar()) {
        block = IncludedBlock(entry, key);
      } else if (entry.IsMap() && entry.Has("include")) {
        CheckNoDuplicates(entry);
        const ConfigNode base = IncludedBlock(entry["include"], key);
        block = Merge(base, WithoutKey(entry, "include"));
      } else {
        continue;
      }
      root = ReplaceEntry(root, key, &block);
    }
    if (!options.base_key.empty()) {
      const ConfigNode base_entry = root[options.base_key];
      if (base_entry.IsPresent()) {
        const std::string path = base_entry.ResolvePath(base_entry.AsString());
        const ConfigNode base = Compose(Enter(base_entry, path, options.base_key), options);
        Leave();
        root = Merge(base, WithoutKey(root, options.base_key));
      }
    }
    return root;
  }

  void Push(const std::string& file) { stack_.push_back(CanonicalPath(file)); }

 private:
  // The top-level `key` block of the file named by `where` (a string).
  ConfigNode IncludedBlock(const ConfigNode& where, const std::string& key) {
    const std::string path = where.ResolvePath(where.AsString());
    // The included file's own `key` may be an include again; its base key is
    // not followed, since only its `key` block is used.
    ComposeOptions only_key;
    only_key.include_keys = {key};
    only_key.kind = options_.kind;
    const std::string hint = "; '" + key +
                             ":' is either a map or the path of a YAML file with a top-level '" +
                             key + "' block";
    const ConfigNode doc = Compose(Enter(where, path, key, hint), only_key);
    Leave();
    // `cleggtune identify` marks a model that failed its acceptance rule
    // with a top-level `usable: false`: never use it silently.
    if (const ConfigNode usable = doc["usable"]; usable.IsPresent() && usable.IsScalar() &&
                                                 usable.AsString() == "false") {
      where.Fail("'" + path + "' is marked `usable: false` (the identification that wrote it failed its "
                 "acceptance rule; see its report.md); refusing to use its '" + key + "' block");
    }
    const ConfigNode block = doc[key];
    if (!block.IsPresent())
      where.Fail("included file '" + path + "' has no top-level '" + key + "' block");
    return block;
  }

  // Loads `path`, named at `where` by `key`; reports a missing file or a
  // cycle there, where the user wrote the name.
  ConfigNode Enter(const ConfigNode& where, const std::string& path, const std::string& key,
                   const std::string& hint = "") {
    const std::string canonical = CanonicalPath(path);
    if (std::find(stack_.begin(), stack_.end(), canonical) != stack_.end()) {
      std::vector<std::string> chain = stack_;
      chain.push_back(canonical);
      where.Fail("include cycle: " + Join(chain, " -> "));
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      where.Fail("cannot open " + key + " file '" + path + "'" +
                 (std::filesystem::exists(path, ec) ? ": not a regular file" : ": no such file") +
                 hint);
    }
    stack_.push_back(canonical);
    return LoadFile(path, key + " file");
  }
  void Leave() { stack_.pop_back(); }

  const ComposeOptions& options_;
  std::vector<std::string> stack_;
};

}  // namespace

// ---------------------------------------------------------------------------
// Free helpers

// (common/number_format.h: the controller runtime writes numbers in its
// messages too and carries no YAML.)
std::string FormatNumber(double value) { return YamlNumber(value); }

std::string QuoteString(const std::string& text) {
  bool plain = !text.empty() && !LooksSpecial(text) &&
               (std::isalpha(static_cast<unsigned char>(text[0])) || text[0] == '_');
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) || c == '_' || c == '-' || c == '+' || c == '.' || c == '/'))
      plain = false;
  }
  if (plain) return text;
  std::string out = "\"";
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "\\x%02x", u);
          out += hex;
        } else {
          out += c;  // UTF-8 passes through unchanged
        }
    }
  }
  return out + "\"";
}

int LineOf(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return 0;
  return mark.line + 1;
}

std::string JoinKey(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// ---------------------------------------------------------------------------
// ConfigNode

const std::string& ConfigNode::file() const {
  static const std::string kNone;
  return origin_ ? origin_->file : kNone;
}

std::string ConfigNode::Describe() const {
  if (!present_) return "nothing (the key is missing)";
  switch (node_.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return (node_.Tag() == "!" ? "the quoted string " : "") + QuoteForMessage(node_.Scalar());
    case YAML::NodeType::Sequence: {
      const std::size_t n = node_.size();
      return "a list of " + std::to_string(n) + (n == 1 ? " item" : " items");
    }
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

void ConfigNode::Fail(const std::string& message) const {
  throw ConfigError(file(), line_, path_, message);
}

void ConfigNode::FailType(const std::string& expected) const {
  if (!present_) Fail("missing; expected " + expected);
  Fail("expected " + expected + ", got " + Describe());
}

std::string ConfigNode::ResolvePath(const std::string& relative) const {
  namespace fs = std::filesystem;
  const fs::path p(relative);
  if (p.is_absolute() || file().empty()) return p.lexically_normal().string();
  return (fs::path(file()).parent_path() / p).lexically_normal().string();
}

ConfigNode ConfigNode::Entry(const YAML::Node& key, const YAML::Node& value,
                             const std::string& name) const {
  ConfigNode child;
  child.node_ = value;
  child.key_ = key;
  child.origin_ = ChildOrigin(*this, name);
  child.path_ = JoinKey(path_, name);
  child.line_ = LineOf(key) ? LineOf(key) : line_;
  child.present_ = true;
  return child;
}

ConfigNode ConfigNode::operator[](const std::string& key) const {
  if (IsMap()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key)
        return Entry(it->first, it->second, key);
    }
  }
  ConfigNode absent;
  absent.origin_ = origin_;
  absent.path_ = JoinKey(path_, key);
  absent.line_ = line_;
  return absent;
}

ConfigNode ConfigNode::operator[](std::size_t index) const {
  ConfigNode item;
  item.origin_ = origin_;  // lists are never merged: items come from the list's file
  item.path_ = path_ + "[" + std::to_string(index) + "]";
  item.line_ = line_;
  if (IsSequence() && index < node_.size()) {
    item.node_ = node_[index];
    item.present_ = true;
    if (const int line = LineOf(item.node_); line > 0 && !item.node_.IsNull()) item.line_ = line;
  }
  return item;
}

std::size_t ConfigNode::size() const { return (IsSequence() || IsMap()) ? node_.size() : 0; }

void ConfigNode::ExpectMap() const {
  if (!IsMap()) FailType("a map");
}

void ConfigNode::ExpectSequence() const {
  if (!IsSequence()) FailType("a list");
}

std::vector<ConfigNode> ConfigNode::Items() const {
  ExpectSequence();
  std::vector<ConfigNode> items;
  for (std::size_t i = 0; i < node_.size(); ++i) items.push_back((*this)[i]);
  return items;
}

std::vector<std::pair<std::string, ConfigNode>> ConfigNode::Entries() const {
  ExpectMap();
  std::vector<std::pair<std::string, ConfigNode>> entries;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    CheckPlainKey(*this, it->first);
    const std::string name = it->first.Scalar();
    entries.emplace_back(name, Entry(it->first, it->second, name));
  }
  return entries;
}

std::vector<std::string> ConfigNode::Keys() const {
  std::vector<std::string> keys;
  for (const auto& entry : Entries()) keys.push_back(entry.first);
  return keys;
}

void ConfigNode::CheckKeys(const std::vector<std::string>& allowed) const {
  ExpectMap();
  CheckNoDuplicates(*this);
  for (const auto& [name, child] : Entries()) {
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    child.Fail("unknown key" + DidYouMean(name, allowed) +
               "; allowed keys here: " + Join(allowed, ", "));
  }
}

double ConfigNode::AsDouble(const Range& range) const {
  if (!IsScalar()) FailType("a number");
  double value = 0.0;
  if (!IsNumberLike(node_, "tag:yaml.org,2002:float") &&
      !IsNumberLike(node_, "tag:yaml.org,2002:int"))
    FailType("a number");
  if (!ParseDouble(node_.Scalar(), &value)) FailType("a number");
  if (!std::isfinite(value)) FailType("a finite number");
  if (!range.Contains(value)) Fail("must be " + range.Describe() + ", got " + node_.Scalar());
  return value;
}

long ConfigNode::AsLong(const Range& range) const {
  if (!IsScalar() || !IsNumberLike(node_, "tag:yaml.org,2002:int")) FailType("an integer");
  long long value = 0;
  if (!ParseInteger(node_.Scalar(), &value)) FailType("an integer");
  if (value < std::numeric_limits<long>::min() || value > std::numeric_limits<long>::max())
    FailType("an integer that fits in a long");
  if (!range.Contains(static_cast<double>(value)))
    Fail("must be " + range.Describe() + ", got " + node_.Scalar());
  return static_cast<long>(value);
}

int ConfigNode::AsInt(const Range& range) const {
  const long value = AsLong(range);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    Fail(
        "must be " +
        Range::Closed(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()).Describe() +
        ", got " + node_.Scalar());
  return static_cast<int>(value);
}

std::uint64_t ConfigNode::AsUint64() const {
  if (!IsScalar() || !IsNumberLike(node_, "tag:yaml.org,2002:int"))
    FailType("a non-negative integer");
  std::uint64_t value = 0;
  const std::string& text = node_.Scalar();
  if (!text.empty() && text[0] == '-') FailType("a non-negative integer");
  if (!ParseInteger(text, &value)) {
    const bool digits = text.find_first_not_of("+0123456789") == std::string::npos;
    FailType(digits ? "a non-negative integer below 2^64" : "a non-negative integer");
  }
  return value;
}

bool ConfigNode::AsBool() const {
  if (IsScalar() && IsNumberLike(node_, "tag:yaml.org,2002:bool")) {
    const std::string& s = node_.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  FailType("true or false");
}

std::string ConfigNode::AsString() const {
  if (!IsScalar()) FailType("a string");
  return node_.Scalar();
}

std::vector<double> ConfigNode::AsDoubles(std::size_t length, const Range& range) const {
  const std::string expected = length == kAnyLength ? std::string("a list of numbers")
                                                    : "a list of " + std::to_string(length) +
                                                          (length == 1 ? " number" : " numbers");
  if (!IsSequence()) FailType(expected);
  if (length != kAnyLength && node_.size() != length) FailType(expected);
  std::vector<double> values;
  for (std::size_t i = 0; i < node_.size(); ++i) values.push_back((*this)[i].AsDouble(range));
  return values;
}

std::vector<std::string> ConfigNode::AsStrings() const {
  if (!IsSequence()) FailType("a list of strings");
  std::vector<std::string> values;
  for (std::size_t i = 0; i < node_.size(); ++i) values.push_back((*this)[i].AsString());
  return values;
}

std::string ConfigNode::AsChoice(const std::vector<std::string>& allowed) const {
  const std::string expected = "one of " + Join(allowed, " | ");
  if (!IsScalar()) FailType(expected);
  const std::string value = node_.Scalar();
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end())
    Fail("unknown value " + QuoteForMessage(value) + "; expected " + expected +
         DidYouMean(value, allowed));
  return value;
}

bool ConfigNode::Read(const std::string& key, double* out, const Range& range) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsDouble(range);
  return true;
}

bool ConfigNode::Read(const std::string& key, int* out, const Range& range) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsInt(range);
  return true;
}

bool ConfigNode::Read(const std::string& key, long* out, const Range& range) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsLong(range);
  return true;
}

bool ConfigNode::Read(const std::string& key, std::uint64_t* out) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsUint64();
  return true;
}

bool ConfigNode::Read(const std::string& key, bool* out) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsBool();
  return true;
}

bool ConfigNode::Read(const std::string& key, std::string* out) const {
  const ConfigNode child = (*this)[key];
  if (!child.IsPresent()) return false;
  *out = child.AsString();
  return true;
}

std::optional<double> ConfigNode::OptionalDouble(const std::string& key, const Range& range) const {
  double value = 0.0;
  if (!Read(key, &value, range)) return std::nullopt;
  return value;
}

std::optional<std::string> ConfigNode::OptionalString(const std::string& key) const {
  std::string value;
  if (!Read(key, &value)) return std::nullopt;
  return value;
}

// ---------------------------------------------------------------------------
// Loading and composition

namespace {

// Where each document of a YAML stream starts, and its first node (the
// parser's events, nothing built).
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;  // of each document
  std::vector<int> node_lines;     // 1-based line of each document's first node; 0 if none
  void OnDocumentStart(const YAML::Mark& mark) override {
    starts.push_back(mark);
    node_lines.push_back(0);
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override {
    Node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& mark) {
    if (!node_lines.empty() && node_lines.back() == 0 && !mark.is_null()) node_lines.back() = mark.line + 1;
  }
};

// The documents of `text` are counted on the parser's events before the
// first is built: yaml-cpp's LoadAll never returns on some malformed text
// (a ',' outside a flow collection is an endless run of empty documents that
// do not advance, each one kept: a two-byte study file took all memory).
// Each document must start after the previous one, so the count is bounded
// by the length of the text.
void CheckOneDocument(const std::string& text, const std::string& file_label) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts documents;
  while (parser.HandleNextDocument(documents)) {
    const std::size_t n = documents.starts.size();
    if (n >= 2 && documents.starts[n - 1].pos <= documents.starts[n - 2].pos) {
      const YAML::Mark& at = documents.starts[n - 1];
      const std::size_t pos = static_cast<std::size_t>(std::max(at.pos, 0));
      std::string found = pos < text.size() ? "'" + text.substr(pos, 1) + "'" : "the end";
      if (pos < text.size() && static_cast<unsigned char>(text[pos]) < 0x20) found = "a control character";
      throw ConfigError(file_label, at.line + 1, "",
                        "invalid YAML: unexpected " + found + " at column " + std::to_string(at.column + 1) +
                            " (outside any list or map)");
    }
  }
  if (documents.starts.size() > 1) {
    const int line = documents.node_lines[1] ? documents.node_lines[1] : documents.starts[1].line + 1;
    throw ConfigError(file_label, line, "",
                      "contains " + std::to_string(documents.starts.size()) +
                          " YAML documents ('---'); expected one");
  }
}

}  // namespace

ConfigNode LoadString(const std::string& text, const std::string& file_label) {
  auto origin = std::make_shared<NodeOrigin>();
  origin->file = file_label;
  YAML::Node root;
  try {
    CheckOneDocument(text, file_label);
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw ConfigError(file_label, line, "", "invalid YAML: " + e.msg);
  }
  if (!root.IsDefined()) root = YAML::Node(YAML::NodeType::Null);
  return ConfigNodeAccess::Root(root, std::move(origin), root.IsNull() ? 0 : LineOf(root));
}

ConfigNode LoadFile(const std::string& path, const std::string& kind) {
  return LoadString(ReadWholeFile(path, kind), path);
}

ConfigNode Merge(const ConfigNode& base, const ConfigNode& overlay) {
  if (!overlay.IsPresent()) return base;
  if (!base.IsMap() || !overlay.IsMap()) return overlay;
  CheckNoDuplicates(base);
  CheckNoDuplicates(overlay);
  YAML::Node merged(YAML::NodeType::Map);
  auto origin = std::make_shared<NodeOrigin>();
  origin->file = overlay.file();
  // Base order first (overridden keys stay in place), then overlay's new keys.
  for (auto it = base.yaml().begin(); it != base.yaml().end(); ++it) {
    const std::string name = it->first.Scalar();
    const ConfigNode over = overlay[name];
    if (over.IsPresent()) {
      const ConfigNode value = Merge(base[name], over);
      merged.force_insert(ConfigNodeAccess::Key(over), value.yaml());
      origin->keys[name] = ConfigNodeAccess::Origin(value);
    } else {
      merged.force_insert(it->first, it->second);
      origin->keys[name] = ChildOrigin(base, name);
    }
  }
  for (auto it = overlay.yaml().begin(); it != overlay.yaml().end(); ++it) {
    const std::string name = it->first.Scalar();
    if (base.Has(name)) continue;
    merged.force_insert(it->first, it->second);
    origin->keys[name] = ChildOrigin(overlay, name);
  }
  return ConfigNodeAccess::WithValue(overlay, merged, std::move(origin));
}

ConfigNode WithoutKey(const ConfigNode& map, const std::string& key) {
  if (!map.Has(key)) return map;
  return ReplaceEntry(map, key, nullptr);
}

ConfigNode LoadComposed(const std::string& path, const ComposeOptions& options) {
  ConfigNode root = LoadFile(path, options.kind);
  Composer composer(options);
  composer.Push(path);
  return composer.Compose(root, options);
}

ConfigNode ParseComposed(const std::string& text, const std::string& file_label,
                         const ComposeOptions& options) {
  ConfigNode root = LoadString(text, file_label);
  Composer composer(options);
  if (!file_label.empty()) composer.Push(file_label);
  return composer.Compose(root, options);
}

}  // namespace yaml
}  // namespace cleggtune
