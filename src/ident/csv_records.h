// Private: the framing of a CSV log's text (ident/csv_log_reader.cc): records
// (lines, joined while a "..." quote is open) read from a file descriptor in
// blocks or from memory, never holding more than one block plus the record
// being read; and time cells kept exact relative to the file's first stamp.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"

namespace cleggtune::internal {

inline constexpr std::size_t kReadBlock = 1 << 20;  // bytes per read()

// Records of a text stream: lines, joined while a "..." quote is open. The
// text comes from a file descriptor in blocks, or from memory.
class RecordReader {
 public:
  RecordReader(int fd, std::uint64_t total, std::size_t max_record)
      : fd_(fd), total_(total), max_record_(max_record) {}
  RecordReader(std::string_view text, std::size_t max_record)
      : text_(text), total_(text.size()), eof_(true), max_record_(max_record) {}

  // The next record without its line break; false at the end. `line` is the
  // 1-based line the record starts on.
  bool Next(std::string_view* record, int* line) {
    if (!Ensure(0)) return false;
    std::size_t scan = pos_;
    std::size_t quotes = 0;
    const int first_line = line_ + 1;
    while (true) {
      const char* data = Data();
      const std::size_t size = Size();
      const void* nl = std::memchr(data + scan, '\n', size - scan);
      const std::size_t end = nl ? static_cast<const char*>(nl) - data : size;
      // A record over the cap is refused before more of it is buffered.
      if (end - pos_ > max_record_) TooLong(first_line, data + pos_, end - pos_);
      for (std::size_t k = scan; k < end; ++k) quotes += data[k] == '"';
      if (nl) {
        ++line_;
        if (quotes % 2 == 0) {
          *record = std::string_view(data + pos_, end - pos_);
          pos_ = end + 1;
          *line = first_line;
          return true;
        }
        scan = end + 1;
        continue;
      }
      // No line break in what is buffered: read more, or end the last record.
      // The quotes up to `end` are counted; Fill moves what is unconsumed to
      // the front of the buffer (and may reallocate it).
      const std::size_t counted = end - pos_;
      if (!eof_ && Fill()) {
        scan = pos_ + counted;
        continue;
      }
      if (pos_ >= Size()) return false;
      ++line_;
      *record = std::string_view(Data() + pos_, Size() - pos_);
      pos_ = Size();
      *line = first_line;
      return true;
    }
  }

  std::uint64_t bytes_done() const { return consumed_ + pos_; }
  std::uint64_t total() const { return total_; }
  const std::string& path() const { return path_; }
  void set_path(std::string p) { path_ = std::move(p); }

 private:
  [[noreturn]] void TooLong(int first_line, const char* start, std::size_t have) const {
    throw ConfigError(path_, first_line, "",
                      "line " + std::to_string(first_line) + " (at byte offset " +
                          std::to_string(consumed_ + pos_) + ") is longer than the " + CsvSizeText(max_record_) +
                          " a record may have (" + std::to_string(have) +
                          " bytes without its end were read; the rest of the file was not): " +
                          QuoteExcerpt(std::string_view(start, have)));
  }

  const char* Data() const { return fd_ >= 0 ? buffer_.data() : text_.data(); }
  std::size_t Size() const { return fd_ >= 0 ? buffer_.size() : text_.size(); }

  bool Ensure(std::size_t) {
    if (pos_ < Size()) return true;
    return !eof_ && Fill() && pos_ < Size();
  }

  // Drops what was consumed and appends the next block; false at the end.
  bool Fill() {
    if (fd_ < 0 || eof_) return false;
    if (pos_ > 0) {
      buffer_.erase(0, pos_);
      consumed_ += pos_;
      pos_ = 0;
    }
    const std::size_t old = buffer_.size();
    buffer_.resize(old + kReadBlock);
    ssize_t got;
    do {
      got = ::read(fd_, buffer_.data() + old, kReadBlock);
    } while (got < 0 && errno == EINTR);
    if (got < 0) {
      const int error = errno;
      buffer_.resize(old);
      throw ConfigError(path_, line_, "", std::string("cannot read the log: ") + std::strerror(error));
    }
    buffer_.resize(old + static_cast<std::size_t>(got));
    if (got == 0) eof_ = true;
    return got > 0;
  }

  int fd_ = -1;
  std::string_view text_;
  std::string buffer_;
  std::size_t pos_ = 0;
  std::uint64_t consumed_ = 0;
  std::uint64_t total_ = 0;
  bool eof_ = false;
  int line_ = 0;
  std::size_t max_record_ = kMaxCsvLineBytes;
  std::string path_;
};

// A time cell: integers (epoch nanoseconds have 19 digits) are kept exact
// relative to the first stamp of the file; the rest as doubles.
class StampBase {
 public:
  // Returns the stamp minus the base (the first stamp parsed), or false.
  bool Parse(std::string_view cell, double* value) {
    const char* b = cell.data();
    const char* e = b + cell.size();
    if (b != e && *b == '+') ++b;
    std::int64_t integer = 0;
    const auto ri = std::from_chars(b, e, integer);
    if (ri.ec == std::errc() && ri.ptr == e) {
      if (!have_) {
        have_ = true;
        integral_ = true;
        int_base_ = integer;
        double_base_ = static_cast<double>(integer);
      }
      *value = integral_ ? static_cast<double>(integer - int_base_)
                         : static_cast<double>(integer) - double_base_;
      return true;
    }
    double d = 0.0;
    const auto rd = std::from_chars(b, e, d);
    if (rd.ec != std::errc() || rd.ptr != e || !std::isfinite(d)) return false;
    if (!have_) {
      have_ = true;
      integral_ = false;
      double_base_ = d;
    }
    *value = integral_ ? (d - static_cast<double>(int_base_)) : d - double_base_;
    return true;
  }
  double base() const { return double_base_; }

 private:
  bool have_ = false;
  bool integral_ = false;
  std::int64_t int_base_ = 0;
  double double_base_ = 0.0;
};

}  // namespace cleggtune::internal
