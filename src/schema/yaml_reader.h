// Strict reading of YAML config files on top of yaml-cpp (private to the
// library: public headers stay yaml-cpp free).
//
// Every config loader of cleggtune (study configs, tuning recipes,
// identification studies) reads through this header so that bad input is
// reported the same way everywhere: a ConfigError whose what() is
//
//     FILE:LINE: dotted.key.path: MESSAGE
//
// where MESSAGE says what was found and what is allowed, e.g.
//
//     study.yaml:7: simulation.integrator.rtl: unknown key (did you mean 'rtol'?); ...
//     study.yaml:4: simulation.sample_time: must be > 0, got -0.01
//     study.yaml:3: plant.B: expected a list of 6 numbers, got a list of 5 items
//
// The central type is ConfigNode: a yaml-cpp node plus where it came from
// (file, 1-based line, dotted key path). Documents can be composed from
// several files (a base file overridden key by key, blocks included from
// other files); each node of a composed document still names the file it was
// written in, so messages point at the right file.
//
// Typical use (every key optional, defaults live in the struct being filled):
//
//   yaml::ConfigNode root = yaml::LoadFile(path, "tuning recipe");
//   root.CheckKeys({"name", "gains", "seed"});       // unknown keys -> did you mean
//   root.Read("name", &recipe.name);                 // absent: default kept
//   root.Read("seed", &recipe.seed);
//   if (yaml::ConfigNode gains = root["gains"]; gains.IsPresent()) {
//     gains.CheckKeys({"lambda1", "kD"});
//     gains["lambda1"]["min"].AsDouble(yaml::Range::Positive());
//   }
//
// Nothing here prints or exits; all failures are ConfigError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/did_you_mean.h"
#include "cleggtune/schema/schema.h"

namespace cleggtune {

struct StudyConfig;

namespace yaml {

// Allowed ranges of numbers (declared in the public schema/schema.h, so
// that structs can state their keys' ranges without yaml-cpp).
using cleggtune::Range;

// Shortest text that reads back to exactly `value` ("0.01", "1.0e-08",
// "28"); the exponent form always has a '.' so YAML 1.1 readers (PyYAML) see
// a float too. For writers of YAML that this reader reads back.
std::string FormatNumber(double value);
// `text` as a YAML scalar: plain when that reads back as the same string,
// else double-quoted with escapes.
std::string QuoteString(const std::string& text);

// 1-based line of a node as yaml-cpp parsed it; 0 when unknown (a node built
// in code, or a null mark).
int LineOf(const YAML::Node& node);

// The typo suggestions (common/did_you_mean.h), under their old names here.
using ::cleggtune::ClosestMatch;
using ::cleggtune::DidYouMean;
using ::cleggtune::EditDistance;

// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c".
std::string JoinKey(const std::string& path, const std::string& key);

struct NodeOrigin;  // which file each key of a (composed) document came from

// ---------------------------------------------------------------------------
// A node of a config document and where it came from. Cheap to copy (shares
// the underlying yaml-cpp node). A ConfigNode may be "absent": the result of
// looking up a key that is not there; it still knows its key path and the
// location of its parent, so a "missing key" error points somewhere useful.
class ConfigNode {
 public:
  static constexpr std::size_t kAnyLength = std::numeric_limits<std::size_t>::max();

  ConfigNode() = default;  // absent, from nowhere

  // ---- what and where ----
  bool IsPresent() const { return present_; }  // the key exists (its value may be null)
  bool IsNull() const { return present_ && node_.IsNull(); }
  bool IsMap() const { return present_ && node_.IsMap(); }
  bool IsSequence() const { return present_ && node_.IsSequence(); }
  bool IsScalar() const { return present_ && node_.IsScalar(); }
  // The yaml-cpp node (of a composed document: the merged tree, whose nodes
  // are the ones parsed from the individual files). Undefined when absent.
  const YAML::Node& yaml() const { return node_; }
  // The file this node was written in ("" for text without a label).
  const std::string& file() const;
  // 1-based line: of the key for a map entry (the value of `key:` may start
  // on the next line, or have no position when null), of the item for a list
  // item; an absent node has its parent's line. 0 when unknown.
  int line() const { return line_; }
  // Dotted key path from the document root: "simulation.integrator.rtol",
  // "controllers[1].K_Cl"; "" for the root.
  const std::string& path() const { return path_; }
  // The value as messages quote it: "'abc'", "null", "a map", "a list of 3 items".
  std::string Describe() const;

  // Throws ConfigError(file(), line(), path(), message).
  [[noreturn]] void Fail(const std::string& message) const;
  // `relative` resolved against the directory of file() (absolute paths and
  // nodes from unnamed text are returned as given), lexically normalised.
  std::string ResolvePath(const std::string& relative) const;

  // ---- structure ----
  // The value of `key` in this map; absent when this is not a map or has no
  // such key (of duplicate keys the first; CheckKeys rejects duplicates).
  ConfigNode operator[](const std::string& key) const;
  ConfigNode operator[](const char* key) const { return (*this)[std::string(key)]; }
  // Item `index` of this list; absent when out of range or not a list.
  ConfigNode operator[](std::size_t index) const;
  // (An int overload, so that node[0] is not ambiguous with the const char* one.)
  ConfigNode operator[](int index) const { return (*this)[static_cast<std::size_t>(index)]; }
  bool Has(const std::string& key) const { return (*this)[key].IsPresent(); }
  // Number of items of a list or entries of a map; 0 otherwise.
  std::size_t size() const;
  // Throw "expected a map / a list, got ..." unless this is one.
  void ExpectMap() const;
  void ExpectSequence() const;
  // The items of a list (throws unless a list).
  std::vector<ConfigNode> Items() const;
  // The entries of a map in document order (throws unless a map with plain
  // scalar keys).
  std::vector<std::pair<std::string, ConfigNode>> Entries() const;
  std::vector<std::string> Keys() const;
  // Throws unless this is a map whose keys are all distinct plain names from
  // `allowed`; an unknown key is reported at its own line with its full
  // dotted path, a "did you mean" when close to an allowed one, and the list
  // of allowed keys.
  void CheckKeys(const std::vector<std::string>& allowed) const;

  // ---- typed values ----
  // Each throws, naming the key, file:line, the value found and what was
  // expected, when the node is absent, of the wrong type or out of range.
  // Numbers are plain YAML scalars (a quoted "0.01" is a string, not a
  // number) and must be finite.
  double AsDouble(const Range& range = Range::Any()) const;
  int AsInt(const Range& range = Range::Any()) const;  // decimal integers only
  long AsLong(const Range& range = Range::Any()) const;
  std::uint64_t AsUint64() const;
  bool AsBool() const;           // true | false (YAML 1.2 core spellings)
  std::string AsString() const;  // any scalar; null is not a string
  // A list of numbers, each in `range`; `length` items unless kAnyLength.
  std::vector<double> AsDoubles(std::size_t length = kAnyLength,
                                const Range& range = Range::Any()) const;
  template <std::size_t N>
  std::array<double, N> AsDoubleArray(const Range& range = Range::Any()) const {
    const std::vector<double> values = AsDoubles(N, range);
    std::array<double, N> out;
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }
  std::vector<std::string> AsStrings() const;
  // A string that must be one of `allowed` ("unknown value 'dynamc'; expected
  // one of dynamic | kinematic | compensated (did you mean 'dynamic'?)").
  std::string AsChoice(const std::vector<std::string>& allowed) const;

  // ---- optional keys ----
  // If `key` is present, reads it into *out (with the checks of As*) and
  // returns true; if absent, leaves *out (the default) alone and returns
  // false. A present null value is an error, not "absent".
  bool Read(const std::string& key, double* out, const Range& range = Range::Any()) const;
  bool Read(const std::string& key, int* out, const Range& range = Range::Any()) const;
  bool Read(const std::string& key, long* out, const Range& range = Range::Any()) const;
  bool Read(const std::string& key, std::uint64_t* out) const;
  bool Read(const std::string& key, bool* out) const;
  bool Read(const std::string& key, std::string* out) const;
  template <std::size_t N>
  bool Read(const std::string& key, std::array<double, N>* out,
            const Range& range = Range::Any()) const {
    const ConfigNode child = (*this)[key];
    if (!child.IsPresent()) return false;
    *out = child.AsDoubleArray<N>(range);
    return true;
  }
  std::optional<double> OptionalDouble(const std::string& key,
                                       const Range& range = Range::Any()) const;
  std::optional<std::string> OptionalString(const std::string& key) const;

 private:
  friend struct ConfigNodeAccess;  // builds and composes nodes (yaml_reader.cc)

  // The child of the map entry (key, value).
  ConfigNode Entry(const YAML::Node& key, const YAML::Node& value, const std::string& name) const;
  [[noreturn]] void FailType(const std::string& expected) const;

  YAML::Node node_;
  YAML::Node key_;  // the key node of a map entry (undefined for roots and items)
  std::shared_ptr<const NodeOrigin> origin_;
  std::string path_;
  int line_ = 0;
  bool present_ = false;
};

// ---------------------------------------------------------------------------
// Loading. `kind` names the file in messages ("cannot open study file 'x'").

// Parse errors become ConfigError with the file and line of the error. An
// empty file (or one with only comments) gives a null root; more than one
// YAML document in a file is an error.
ConfigNode LoadFile(const std::string& path, const std::string& kind = "YAML file");
// `file_label` stands in for the file name in messages and is the base of
// relative paths (may be "").
ConfigNode LoadString(const std::string& text, const std::string& file_label);

// `overlay` laid over `base`: maps merge key by key, recursively; lists,
// scalars and null in `overlay` replace what `base` has. Every node of the
// result keeps the file and line it was written at. The result has
// overlay's path and location.
ConfigNode Merge(const ConfigNode& base, const ConfigNode& overlay);
// A copy of map `map` without `key` (the same node when it has no such key).
ConfigNode WithoutKey(const ConfigNode& map, const std::string& key);

// Composition of one document from several files.
struct ComposeOptions {
  // A top-level key whose string value names a base file (relative to the
  // file that names it): that file, itself composed, is loaded and this
  // file's other keys are laid over it with Merge. "" disables it.
  std::string base_key;
  // Top-level keys K whose value may be
  //   K: path                              -> the top-level K of that file
  //   K: {include: path, key: value, ...}  -> the same, with these keys laid over it
  // The included file's other top-level keys are ignored. Includes are
  // resolved in each file before it is merged with its base.
  std::vector<std::string> include_keys;
  // Names files in messages: "cannot open study file 'x'".
  std::string kind = "YAML file";
};
// LoadFile plus composition; cycles (a -> b -> a) are errors.
ConfigNode LoadComposed(const std::string& path, const ComposeOptions& options);
ConfigNode ParseComposed(const std::string& text, const std::string& file_label,
                         const ComposeOptions& options);

}  // namespace yaml

// ---------------------------------------------------------------------------
// Study documents: the hook for loaders of studies that extend a scenario
// (the tuning study of SPEC §7). Implemented in study_config.cc.
//
//   yaml::ConfigNode root = LoadStudyDocument(path);   // scenario: and plant: resolved
//   StudyConfig study = ReadStudyConfig(root, {"tuning", "tune"});
//   yaml::ConfigNode tune = root["tune"];              // the caller's keys, with provenance
//   std::string recipe = root["tuning"].ResolvePath(root["tuning"].AsString());
//
// The caller's extra keys are allowed (and skipped) by ReadStudyConfig; any
// other unknown key is still an error with a "did you mean" that also
// considers the extra keys.

// {base_key "scenario", include_keys {"plant"}, kind "study file"}.
yaml::ComposeOptions StudyComposeOptions();
// The composed document of a study file. Throws ConfigError.
yaml::ConfigNode LoadStudyDocument(const std::string& path);
yaml::ConfigNode ParseStudyDocument(const std::string& text, const std::string& file_label);
// The study (scenario + controllers) of a composed document (SPEC §5).
// StudyConfig::path is set to root.file().
StudyConfig ReadStudyConfig(const yaml::ConfigNode& root,
                            const std::vector<std::string>& extra_top_level_keys = {});

}  // namespace cleggtune
