// One declaration per config struct (the idea of Drake's Serialize(Archive*)):
// each struct lists its keys once, with type, default, unit, range or
// choices and a one-line doc,
//
//   struct IntegratorOptions {
//     IntegratorMethod method = IntegratorMethod::kAdams;
//     double rtol = 1e-8;
//     template <typename Archive>
//     void Serialize(Archive* a) {
//       a->Visit("method", &method, Key().Doc("CVODE adams | bdf, or the in-house erk"));
//       a->Visit("rtol", &rtol, Key().Range(Range::Positive()).Doc("relative tolerance"));
//     }
//   };
//
// and every archive walks that one declaration: the strict YAML reader
// (unknown keys with "did you mean", file:line in every message), the YAML
// writer (resolved configs that read back), the validator behind IsValid,
// and the documentation of `cleggtune keys`. The archives live in
// src/config/ (yaml-cpp stays out of the public headers); a public header
// only needs this file to declare its keys.
//
// Visit(name, T* value, spec) is defined for: double, int, long,
// std::uint64_t, bool, std::string, enums with an EnumTable, std::array<double, N>,
// fixed-size Eigen vectors, std::vector<double>, std::vector<std::string>,
// std::optional<T> of these (absent = unset, written as null), structs with
// a Serialize of their own (a nested map) and std::vector of such structs (a
// list of maps). Rules between keys are declared with Check:
//
//   a->Check({"duration", "sample_time"}, [&] { return SampleCountError(); });
//
// (the reader reports a non-empty message at the first of the keys written
// in the file being read; the validator collects it).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cleggtune {

// Allowed values of a number, with the wording used in messages.
class Range {
 public:
  static Range Any() { return Range(); }
  static Range Positive() { return GreaterThan(0.0); }      // > 0
  static Range NonNegative() { return AtLeast(0.0); }       // >= 0
  static Range UnitInterval() { return Closed(0.0, 1.0); }  // in [0, 1]
  // > lo. `lo_name` names where the bound comes from, e.g. "start" gives
  // "must be > start (15)".
  static Range GreaterThan(double lo, std::string lo_name = "");
  static Range AtLeast(double lo, std::string lo_name = "");  // >= lo
  static Range AtMost(double hi, std::string hi_name = "");   // <= hi
  static Range Closed(double lo, double hi);                  // in [lo, hi]
  // The intersection with an upper bound (e.g. AtLeast(1).And(AtMost(1e8))).
  Range And(const Range& other) const;

  bool Contains(double value) const;
  // "> 0", ">= 0.01 (simulation.sample_time)", "in [0, 1]"; "" for Any().
  std::string Describe() const;
  bool IsAny() const { return !lo_ && !hi_; }

 private:
  std::optional<double> lo_, hi_;
  bool lo_open_ = false, hi_open_ = false;
  std::string lo_name_, hi_name_;
};

// What is known about one key besides its name and C++ type.
struct KeySpec {
  std::string unit;     // "s", "m", "1/s", "m/s" ... ("" for none)
  std::string doc;      // one line
  Range range;          // numbers (and each item of a number list)
  std::size_t length = 0;  // lists: required length (0: any)
  bool flow = false;    // write a nested map or a list of maps in flow style {a: 1, b: 2}
  bool required = false;  // absent is an error (most keys have a default)
  // The choices of a string key (enums list their own): "" items are ignored.
  std::vector<std::string> choices;
  // Written only when it differs from the default (keys that most configs
  // never set; reading is unaffected).
  bool omit_default = false;
  // Keys a nested map accepts besides its declared ones, consumed before
  // reading (a `plant:` block's `include`).
  std::vector<std::string> also_allowed;
  // An optional key whose unset state is written as this word rather than
  // null (`integrator: study`: use the study's own); the word reads back as
  // unset (and for a number or string key any other scalar as the value:
  // `loss_scale: auto | 0.01`).
  std::string null_name;

  KeySpec& Unit(std::string u) { unit = std::move(u); return *this; }
  KeySpec& Doc(std::string d) { doc = std::move(d); return *this; }
  KeySpec& In(Range r) { range = std::move(r); return *this; }
  KeySpec& Length(std::size_t n) { length = n; return *this; }
  KeySpec& Flow() { flow = true; return *this; }
  KeySpec& Required() { required = true; return *this; }
  KeySpec& Choices(std::vector<std::string> c) { choices = std::move(c); return *this; }
  KeySpec& OmitDefault() { omit_default = true; return *this; }
  KeySpec& AlsoAllowed(std::vector<std::string> k) { also_allowed = std::move(k); return *this; }
  KeySpec& NullAs(std::string word) { null_name = std::move(word); return *this; }
};

// Start of a key's spec: a->Visit("rtol", &rtol, Key().In(Range::Positive()).Doc("..."))
inline KeySpec Key() { return KeySpec{}; }

// One row of `cleggtune keys`: a key as documented by the DocArchive.
struct KeyDoc {
  std::string path;   // "simulation.integrator.rtol", "controllers[].K_Cl"
  std::string type;   // "number", "integer", "bool", "string", "choice", "list of 6 numbers", "map", "list"
  std::string default_value;  // as written in YAML ("1.0e-08", "[0, 0.7853981634, -1.5707963268]", "")
  std::string unit;
  std::string allowed;  // range or choices ("> 0", "adams | bdf | erk")
  std::string doc;
};

}  // namespace cleggtune
