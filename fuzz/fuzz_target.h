// Shared by the fuzz targets (fuzz/*_fuzz.cc): what a target tolerates and
// where it puts an input that a reader wants as a file.
//
// A target calls a reader on arbitrary bytes. The reader may refuse them the
// documented ways: ConfigError (bad input, exit 2), Cancelled, a plain
// std::runtime_error for I/O, and, where a target says so, the
// std::invalid_argument of the ros2msg / CDR layer. Anything else is a
// finding: another exception type (std::out_of_range of a std::stoll,
// std::bad_alloc, a yaml-cpp or nlohmann exception that leaked, ...) aborts
// with its type and message, so that libFuzzer (and the replay driver under
// ctest) reports it like a crash. Sanitizer reports, timeouts and the RSS
// limit are libFuzzer's own findings.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"

namespace cleggtune::fuzz {

[[noreturn]] inline void Finding(const char* what, const std::exception* e) {
  std::fprintf(stderr, "cleggtune fuzz finding: %s%s%s%s\n", what, e ? " " : "", e ? typeid(*e).name() : "",
               e ? (std::string(": ") + e->what()).substr(0, 2000).c_str() : "");
  std::abort();
}

struct Tolerance {
  // The ros2msg parser and the CDR field reader document std::invalid_argument.
  bool invalid_argument = false;
};

// Runs `read`; returns when it succeeds or refuses the input a documented way.
template <typename Read>
void Tolerant(Read&& read, Tolerance tolerance = {}) {
  try {
    read();
  } catch (const ConfigError&) {
  } catch (const Cancelled&) {
  } catch (const std::invalid_argument& e) {
    // A library message says what is wrong; a bare "stoll" / "stod" is a
    // standard function's complaint that escaped unchecked.
    const std::string message = e.what();
    if (!tolerance.invalid_argument || message.find(' ') == std::string::npos) {
      Finding("uncaught std::invalid_argument", &e);
    }
  } catch (const std::runtime_error& e) {
    // Exactly std::runtime_error (I/O); its subclasses (std::range_error,
    // std::system_error, YAML::Exception, ...) are not documented.
    if (typeid(e) != typeid(std::runtime_error)) Finding("undocumented exception", &e);
  } catch (const std::exception& e) {
    Finding("undocumented exception", &e);
  } catch (...) {
    Finding("exception of a non-std type", nullptr);
  }
}

// The readers of bags and logs take paths: the input is written to one file
// of a per-process scratch directory (on /dev/shm when there is one), which
// is removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& name) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir_ = base / ("cleggtune-fuzz-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir_, ec);
    fs::create_directories(dir_);
    path_ = (dir_ / name).string();
  }
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  // Replaces the file's contents with `data`; returns its path.
  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
      std::perror(path_.c_str());
      std::abort();  // the harness's own failure, not a finding
    }
    return path_;
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace cleggtune::fuzz
