#include "cleggtune/common/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

#include "cleggtune/common/config_error.h"

namespace cleggtune {

const char* FileKindName(unsigned int st_mode) {
  const mode_t mode = static_cast<mode_t>(st_mode);
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISREG(mode)) return "a regular file";
  return "not a regular file";
}

namespace {

std::string MiB(std::uintmax_t bytes) {
  const double mib = static_cast<double>(bytes) / (1024.0 * 1024.0);
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", mib);
  return text;
}

[[noreturn]] void Refuse(const std::string& path, const std::string& kind, const std::string& why,
                         const char* verb = "cannot open") {
  throw ConfigError(path, 0, "", std::string(verb) + " " + kind + " '" + path + "': " + why);
}

// Opens without blocking (a FIFO with no writer would block in open()),
// then checks what the descriptor really is: no check-then-open race.
int OpenChecked(const std::string& path, const std::string& kind, std::uintmax_t max_bytes,
                std::uintmax_t* size, int extra_flags = 0, const std::string& shown = "") {
  const std::string& name = shown.empty() ? path : shown;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | extra_flags);
  if (fd < 0) {
    const int error = errno;
    if (error == ELOOP && (extra_flags & O_NOFOLLOW))
      Refuse(name, kind, "it became a symbolic link while it was opened; not followed");
    Refuse(name, kind, error == ENOENT ? "no such file" : std::strerror(error));
  }
  struct stat st = {};
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    Refuse(name, kind, std::strerror(error));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    Refuse(name, kind, std::string("it is ") + FileKindName(st.st_mode) +
                           "; only regular files are read");
  }
  const auto bytes = static_cast<std::uintmax_t>(st.st_size);
  if (max_bytes > 0 && bytes > max_bytes) {
    ::close(fd);
    Refuse(name, kind, "it is " + MiB(bytes) + ", larger than the " + MiB(max_bytes) +
                           " allowed for a " + kind);
  }
  // Regular files never block; clear the flag so that reads behave normally.
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  *size = bytes;
  return fd;
}

}  // namespace

InputFile::InputFile(std::string path, std::string kind, int fd, std::uintmax_t size)
    : path_(std::move(path)), kind_(std::move(kind)), fd_(fd), size_(size) {}

InputFile InputFile::Open(const std::string& path, const std::string& kind, std::uintmax_t max_bytes) {
  std::uintmax_t size = 0;
  const int fd = OpenChecked(path, kind, max_bytes, &size);
  return InputFile(path, kind, fd, size);
}

InputFile::InputFile(InputFile&& other) noexcept
    : path_(std::move(other.path_)),
      kind_(std::move(other.kind_)),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_),
      stream_(std::exchange(other.stream_, nullptr)) {}

InputFile& InputFile::operator=(InputFile&& other) noexcept {
  if (this != &other) {
    InputFile old(std::move(*this));  // closes what this held
    path_ = std::move(other.path_);
    kind_ = std::move(other.kind_);
    fd_ = std::exchange(other.fd_, -1);
    size_ = other.size_;
    stream_ = std::exchange(other.stream_, nullptr);
  }
  return *this;
}

InputFile::~InputFile() {
  if (stream_) {
    std::fclose(stream_);  // closes fd_ too
  } else if (fd_ >= 0) {
    ::close(fd_);
  }
  stream_ = nullptr;
  fd_ = -1;
}

std::FILE* InputFile::stream() {
  if (!stream_ && fd_ >= 0) {
    stream_ = ::fdopen(fd_, "rb");
    if (!stream_) Refuse(path_, kind_, std::strerror(errno));
  }
  return stream_;
}

std::string InputFile::ReadAll() {
  std::string text;
  text.reserve(static_cast<std::size_t>(size_));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      Refuse(path_, kind_, std::strerror(errno), "cannot read");
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

InputFile InputFile::OpenInside(const std::string& dir, const std::string& name, const std::string& kind,
                                std::uintmax_t max_bytes) {
  const std::string path = dir + "/" + name;
  struct stat st = {};
  std::uintmax_t size = 0;
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    // Followed only to a target inside the directory (compared as real paths).
    char* real_dir = ::realpath(dir.c_str(), nullptr);
    char* real_file = ::realpath(path.c_str(), nullptr);
    std::string inside_path;
    if (real_dir && real_file) {
      const std::string d = std::string(real_dir) + (std::string(real_dir) == "/" ? "" : "/");
      const std::string f = real_file;
      if (f.size() > d.size() && f.compare(0, d.size(), d) == 0) inside_path = f;
    }
    std::free(real_dir);
    std::free(real_file);
    if (inside_path.empty()) {
      throw ConfigError(path, 0, "",
                        "cannot open " + kind + " '" + path + "': it is a symbolic link that leads out of " + dir +
                            " (or nowhere); the files of a results directory are read only inside it");
    }
    const int fd = OpenChecked(inside_path, kind, max_bytes, &size, O_NOFOLLOW, path);
    return InputFile(path, kind, fd, size);
  }
  const int fd = OpenChecked(path, kind, max_bytes, &size, O_NOFOLLOW);
  return InputFile(path, kind, fd, size);
}

bool ExistsInside(const std::string& dir, const std::string& name) {
  struct stat st = {};
  return ::lstat((dir + "/" + name).c_str(), &st) == 0;
}

void CheckInputFile(const std::string& path, const std::string& kind, std::uintmax_t max_bytes) {
  std::uintmax_t size = 0;
  ::close(OpenChecked(path, kind, max_bytes, &size));
}

std::string ReadConfigFile(const std::string& path, const std::string& kind) {
  return InputFile::Open(path, kind, kMaxConfigFileBytes).ReadAll();
}

}  // namespace cleggtune
