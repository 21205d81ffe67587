#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace cleggtune {
namespace {

std::runtime_error Failure(const std::string& what, const std::string& path, int error) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(error));
}

}  // namespace

UnsafeOutputError::UnsafeOutputError(const std::string& path, const std::string& why)
    : ConfigError(path, 0, "", "not written: " + why) {}

void CheckReplaceable(const std::string& path) {
  struct stat st = {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw Failure("cannot inspect", path, errno);
  }
  if (S_ISREG(st.st_mode)) return;
  throw UnsafeOutputError(path, std::string("it is ") + FileKindName(st.st_mode) +
                                    ", and cleggtune only ever replaces regular files");
}

bool IsAtomicTemporaryName(const std::string& name, long* pid) {
  // ".<target>.tmp.<pid>.<n>"
  if (name.size() < 8 || name[0] != '.') return false;
  const std::size_t last_dot = name.rfind('.');
  if (last_dot == std::string::npos || last_dot + 1 >= name.size()) return false;
  const std::size_t pid_dot = name.rfind('.', last_dot - 1);
  if (pid_dot == std::string::npos || pid_dot < 5) return false;
  if (name.compare(pid_dot - 4, 4, ".tmp") != 0) return false;
  const std::string digits_pid = name.substr(pid_dot + 1, last_dot - pid_dot - 1);
  const std::string digits_n = name.substr(last_dot + 1);
  const auto all_digits = [](const std::string& d) {
    return !d.empty() && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!all_digits(digits_pid) || !all_digits(digits_n) || digits_pid.size() > 9) return false;
  if (pid) *pid = std::stol(digits_pid);
  return true;
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  // The temporary file must live in the target's directory: rename() is only
  // atomic within one file system.
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (target.filename().empty())
    throw std::runtime_error("cannot write '" + path + "': not a file name");
  CheckReplaceable(path);
  // O_PATH when the directory is not readable (write and search suffice to
  // create a file in it; only the final fsync of the directory is lost).
  int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0 && errno == EACCES) dir_fd = ::open(dir.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) throw Failure("cannot create a temporary file for", path, errno);
  try {
    WriteFileAtomicAt(dir_fd, target.filename().string(), content, path);
  } catch (...) {
    ::close(dir_fd);
    throw;
  }
  ::close(dir_fd);
}

void WriteFileAtomicAt(int dir_fd, const std::string& name, const std::string& content,
                       const std::string& path) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
    throw std::runtime_error("cannot write '" + path + "': not a file name");
  const auto check = [&] {
    struct stat st = {};
    if (::fstatat(dir_fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
      if (errno == ENOENT) return;
      throw Failure("cannot inspect", path, errno);
    }
    if (S_ISREG(st.st_mode)) return;
    throw UnsafeOutputError(path, std::string("it is ") + FileKindName(st.st_mode) +
                                      ", and cleggtune only ever replaces regular files");
  };
  check();

  // open(O_EXCL) with a unique name rather than mkstemp(): mkstemp creates
  // the file 0600, while results should get the usual umask-derived mode.
  static std::atomic<unsigned long> counter{0};
  int fd = -1;
  std::string temp_name;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    // Hidden, and named after the target, so a leftover from a crash is
    // recognisable. (Built with append(): GCC 12 warns falsely on operator+.)
    std::string candidate(".");
    candidate.append(name)
        .append(".tmp.")
        .append(std::to_string(::getpid()))
        .append(".")
        .append(std::to_string(counter.fetch_add(1)));
    temp_name = std::move(candidate);
    fd = ::openat(dir_fd, temp_name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) throw Failure("cannot create a temporary file for", path, errno);
  }
  if (fd < 0) throw Failure("cannot create a temporary file for", path, EEXIST);
  // Removed again on every failure path (unlinkat relative to dir_fd).
  struct Temp {
    int dir_fd, fd;
    std::string name;
    bool released = false;
    ~Temp() {
      if (fd >= 0) ::close(fd);
      if (!released) ::unlinkat(dir_fd, name.c_str(), 0);
    }
  } temp{dir_fd, fd, temp_name};
  const std::string temp_path = path + " (temporary " + temp_name + ")";

  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(temp.fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Failure("cannot write", temp_path, errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  // The data must be on disk before the rename makes it visible; otherwise a
  // crash can leave an empty file under the final name.
  if (::fsync(temp.fd) != 0) throw Failure("cannot fsync", temp_path, errno);
  // Closed explicitly: close() can report a deferred write error (NFS).
  const int closed = ::close(temp.fd);
  temp.fd = -1;
  if (closed != 0) throw Failure("cannot close", temp_path, errno);
  // Checked again just before the rename: what was absent at the start may
  // have been planted while the content was written.
  check();
  if (::renameat(dir_fd, temp_name.c_str(), dir_fd, name.c_str()) != 0)
    throw Failure("cannot rename a temporary file onto", path, errno);
  temp.released = true;
  // Persist the directory entry too. Failing here does not undo the write, so
  // it is not reported: the new content is already in place.
  ::fsync(dir_fd);
}

std::FILE* OpenForAppend(const std::string& path) {
  CheckReplaceable(path);
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw Failure("cannot append to", path, errno);
  struct stat st = {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw UnsafeOutputError(path, "it is not a regular file; cleggtune only appends to regular files");
  }
  std::FILE* file = ::fdopen(fd, "ab");
  if (!file) {
    const int error = errno;
    ::close(fd);
    throw Failure("cannot append to", path, error);
  }
  return file;
}

void EnsureDirectory(const std::string& path) {
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_directory(path, error)) {
    struct stat st = {};
    const bool have = ::lstat(path.c_str(), &st) == 0;
    throw UnsafeOutputError(path, std::string("it exists and is ") +
                                      (have ? FileKindName(st.st_mode) : "not a directory") +
                                      ", not a directory");
  }
  std::filesystem::create_directories(path, error);
  if (error) {
    // A component that exists and is not a directory (--out file/x) is the
    // user's naming mistake, exit 2, not a failure of the machine.
    for (std::filesystem::path p = std::filesystem::path(path).parent_path(); !p.empty(); p = p.parent_path()) {
      struct stat st = {};
      if (::lstat(p.c_str(), &st) == 0) {
        if (!S_ISDIR(st.st_mode))
          throw UnsafeOutputError(path, p.string() + " is " + FileKindName(st.st_mode) + ", not a directory");
        break;
      }
      if (p == p.parent_path()) break;
    }
    throw std::runtime_error("cannot create directory '" + path + "': " + error.message());
  }
  if (!std::filesystem::is_directory(path, error))
    throw std::runtime_error("cannot create directory '" + path + "': a file of that name exists");
}

}  // namespace cleggtune
