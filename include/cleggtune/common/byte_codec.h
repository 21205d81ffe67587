// Exact binary serialisation of results that travel between processes (the
// ranks of a distributed run, exec/task_executor.h). One function per type
// codes it in both directions, so the writer and the reader cannot disagree:
//
//   void Code(ByteCodec& c, RunRecord& r) { CodeAll(c, r.platform, r.status, r.metrics); }
//
//   std::string bytes;
//   ByteCodec writer(&bytes);
//   Code(writer, record);            // appends to bytes
//   ByteCodec reader(bytes);
//   Code(reader, copy);              // copy == record, bit for bit
//
// Numbers are copied as their bytes (a double as its 64-bit pattern, so NaN
// payloads and -0.0 survive): the ranks of one run are the same binary on the
// same architecture. A reader that runs out of bytes throws
// std::runtime_error (a truncated or mismatched message).
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace cleggtune {

class ByteCodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteCodec {
 public:
  explicit ByteCodec(std::string* out) : reading_(false), out_(out) {}  // appends
  explicit ByteCodec(std::string_view in) : reading_(true), in_(in) {}

  bool reading() const { return reading_; }
  // Copies n bytes to the output, or from the input into `data`.
  void Raw(void* data, std::size_t n);
  // Reading: every byte consumed.
  bool AtEnd() const { return pos_ == in_.size(); }

 private:
  bool reading_;
  std::string* out_ = nullptr;
  std::string_view in_;
  std::size_t pos_ = 0;
};

template <typename T>
  requires(std::is_arithmetic_v<T> || std::is_enum_v<T>)
void Code(ByteCodec& c, T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    std::uint8_t b = v ? 1 : 0;
    c.Raw(&b, 1);
    v = b != 0;
  } else {
    c.Raw(&v, sizeof v);
  }
}

void Code(ByteCodec& c, std::string& s);

// A size on the wire (64 bits whatever size_t is).
inline std::size_t CodeSize(ByteCodec& c, std::size_t n) {
  std::uint64_t v = n;
  Code(c, v);
  return static_cast<std::size_t>(v);
}

template <typename T>
void Code(ByteCodec& c, std::vector<T>& v);
template <typename T, std::size_t N>
void Code(ByteCodec& c, std::array<T, N>& a);
template <typename T>
void Code(ByteCodec& c, std::optional<T>& o);
template <typename A, typename B>
void Code(ByteCodec& c, std::pair<A, B>& p);
template <typename K, typename V>
void Code(ByteCodec& c, std::map<K, V>& m);
template <typename T>
void Code(ByteCodec& c, std::complex<T>& z);
template <typename S, int R, int C, int O, int MR, int MC>
void Code(ByteCodec& c, Eigen::Matrix<S, R, C, O, MR, MC>& m);

template <typename... T>
void CodeAll(ByteCodec& c, T&... values) {
  (Code(c, values), ...);
}

template <typename T>
void Code(ByteCodec& c, std::vector<T>& v) {
  const std::size_t n = CodeSize(c, v.size());
  if (c.reading()) v.resize(n);
  if constexpr (std::is_same_v<T, bool>) {
    for (std::size_t i = 0; i < n; ++i) {
      bool b = v[i];
      Code(c, b);
      v[i] = b;
    }
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (n > 0) c.Raw(v.data(), n * sizeof(T));
  } else {
    for (T& x : v) Code(c, x);
  }
}

template <typename T, std::size_t N>
void Code(ByteCodec& c, std::array<T, N>& a) {
  for (T& x : a) Code(c, x);
}

template <typename T>
void Code(ByteCodec& c, std::optional<T>& o) {
  bool has = o.has_value();
  Code(c, has);
  if (c.reading()) {
    if (has) o.emplace();
    else o.reset();
  }
  if (has) Code(c, *o);
}

template <typename A, typename B>
void Code(ByteCodec& c, std::pair<A, B>& p) {
  Code(c, p.first);
  Code(c, p.second);
}

template <typename K, typename V>
void Code(ByteCodec& c, std::map<K, V>& m) {
  const std::size_t n = CodeSize(c, m.size());
  if (!c.reading()) {
    for (auto& [k, v] : m) {
      K key = k;
      Code(c, key);
      Code(c, v);
    }
    return;
  }
  m.clear();
  for (std::size_t i = 0; i < n; ++i) {
    K key{};
    V value{};
    Code(c, key);
    Code(c, value);
    m.emplace(std::move(key), std::move(value));
  }
}

template <typename T>
void Code(ByteCodec& c, std::complex<T>& z) {
  T re = z.real(), im = z.imag();
  Code(c, re);
  Code(c, im);
  z = {re, im};
}

template <typename S, int R, int C, int O, int MR, int MC>
void Code(ByteCodec& c, Eigen::Matrix<S, R, C, O, MR, MC>& m) {
  static_assert(std::is_arithmetic_v<S>, "matrices of numbers only");
  if constexpr (R == Eigen::Dynamic || C == Eigen::Dynamic) {
    std::int64_t rows = m.rows(), cols = m.cols();
    Code(c, rows);
    Code(c, cols);
    if (c.reading()) m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  }
  if (m.size() > 0) c.Raw(m.data(), static_cast<std::size_t>(m.size()) * sizeof(S));
}

// The bytes of `value` (Code in writing mode), and `value` read back.
template <typename T>
std::string Encode(T& value) {
  std::string out;
  ByteCodec c(&out);
  Code(c, value);
  return out;
}
// Throws std::runtime_error when `bytes` is not exactly one T.
template <typename T>
void Decode(std::string_view bytes, T* value) {
  ByteCodec c(bytes);
  Code(c, *value);
  if (!c.AtEnd()) throw ByteCodecError("trailing bytes after a decoded value");
}

}  // namespace cleggtune
