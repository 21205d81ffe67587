// Reading user-named input files safely. Every file cleggtune reads because
// a user named it (a study, a recipe, an included plant, a log, a bag) goes
// through here, so that a device, a FIFO or a directory named as input is
// refused with a clear message instead of blocking or streaming forever, and
// a config file has a size cap.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace cleggtune {

// What a file is, for messages ("a regular file", "a directory", "a FIFO
// (named pipe)", "a symbolic link", ...), from an (l)stat st_mode.
// Shared by the input check here and the output check of atomic_file.h.
const char* FileKindName(unsigned int st_mode);

// Config files (YAML) larger than this are refused: a study is a few kB.
inline constexpr std::uintmax_t kMaxConfigFileBytes = 16u << 20;  // 16 MiB

// An open input file that is known to be a regular file.
class InputFile {
 public:
  // Opens `path` (`kind` names it in messages: "study file", "log").
  // Throws ConfigError(path, 0, "", ...) when it does not exist, cannot be
  // opened, is not a regular file (directory, device, FIFO, socket), or is
  // larger than `max_bytes` (0: no cap). Never blocks on a FIFO: the file is
  // opened non-blocking and checked with fstat before anything is read.
  static InputFile Open(const std::string& path, const std::string& kind,
                        std::uintmax_t max_bytes = 0);
  // Opens the file `name` (one path component) of the directory `dir` as
  // Open does, where `dir` is a directory written by cleggtune (a results
  // directory): a symbolic link there is followed only when its target is
  // inside `dir` too; one that leads out of it (study.yaml -> /etc/shadow)
  // is refused, naming the link and not a byte of its target.
  static InputFile OpenInside(const std::string& dir, const std::string& name, const std::string& kind,
                              std::uintmax_t max_bytes = 0);

  InputFile(InputFile&&) noexcept;
  InputFile& operator=(InputFile&&) noexcept;
  ~InputFile();

  const std::string& path() const { return path_; }
  std::uintmax_t size() const { return size_; }  // bytes, at open time
  int fd() const { return fd_; }
  // A stdio stream on the descriptor (owned by this object; created once).
  std::FILE* stream();
  // The whole content. Throws ConfigError on a read error.
  std::string ReadAll();

 private:
  InputFile(std::string path, std::string kind, int fd, std::uintmax_t size);
  std::string path_;
  std::string kind_;
  int fd_ = -1;
  std::uintmax_t size_ = 0;
  std::FILE* stream_ = nullptr;
};

// Throws as InputFile::Open does, without keeping the file open (for inputs
// that a library opens by path itself, e.g. SQLite).
void CheckInputFile(const std::string& path, const std::string& kind, std::uintmax_t max_bytes = 0);

// Whether `dir`/`name` exists (as a file, a directory or a link, dangling or not).
bool ExistsInside(const std::string& dir, const std::string& name);

// Reads a whole config file with the kMaxConfigFileBytes cap.
std::string ReadConfigFile(const std::string& path, const std::string& kind);

}  // namespace cleggtune
