#include "cleggtune/common/atomic_file.h"

#include <fcntl.h>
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

// Closes the descriptor and removes the temporary file unless Release()d, so
// that every failure path leaves the directory as it was.
class TempFile {
 public:
  TempFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  // Closes explicitly: close() can report a deferred write error (NFS).
  int Close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }
  void Release() { path_.clear(); }

 private:
  int fd_;
  std::string path_;
};

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  // The temporary file must live in the target's directory: rename() is only
  // atomic within one file system.
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (target.filename().empty())
    throw std::runtime_error("cannot write '" + path + "': not a file name");

  // open(O_EXCL) with a unique name rather than mkstemp(): mkstemp creates
  // the file 0600, while results should get the usual umask-derived mode.
  static std::atomic<unsigned long> counter{0};
  int fd = -1;
  std::string temp_path;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    // Hidden, and named after the target, so a leftover from a crash is
    // recognisable. (Built with append(): GCC 12 warns falsely on operator+.)
    std::string name(".");
    name.append(target.filename().string())
        .append(".tmp.")
        .append(std::to_string(::getpid()))
        .append(".")
        .append(std::to_string(counter.fetch_add(1)));
    temp_path = (dir / name).string();
    fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) throw Failure("cannot create a temporary file for", path, errno);
  }
  if (fd < 0) throw Failure("cannot create a temporary file for", path, EEXIST);
  TempFile temp(fd, temp_path);

  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(temp.fd(), data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Failure("cannot write", temp.path(), errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  // The data must be on disk before the rename makes it visible; otherwise a
  // crash can leave an empty file under the final name.
  if (::fsync(temp.fd()) != 0) throw Failure("cannot fsync", temp.path(), errno);
  if (temp.Close() != 0) throw Failure("cannot close", temp.path(), errno);
  if (::rename(temp.path().c_str(), path.c_str()) != 0)
    throw Failure("cannot rename a temporary file onto", path, errno);
  temp.Release();

  // Persist the directory entry too. Failing here does not undo the write, so
  // it is not reported: the new content is already in place.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

void EnsureDirectory(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) throw std::runtime_error("cannot create directory '" + path + "': " + error.message());
  if (!std::filesystem::is_directory(path, error))
    throw std::runtime_error("cannot create directory '" + path + "': a file of that name exists");
}

}  // namespace cleggtune
