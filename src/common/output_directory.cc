#include "cleggtune/common/output_directory.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"

namespace cleggtune {
namespace fs = std::filesystem;
namespace {

constexpr const char* kStagingPrefix = ".staging.";

std::runtime_error IoFailure(const std::string& what, const std::string& path, int error) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(error));
}

bool ProcessAlive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// ".staging.<pid>.<n>"
bool IsStagingName(const std::string& name, long* pid) {
  const std::string prefix = kStagingPrefix;
  if (name.rfind(prefix, 0) != 0) return false;
  const std::string rest = name.substr(prefix.size());
  const std::size_t dot = rest.find('.');
  if (dot == std::string::npos || dot == 0) return false;
  const std::string digits = rest.substr(0, dot);
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) return false;
  *pid = std::stol(digits);
  return true;
}

std::string ReadSmallFile(int fd) {
  std::string text;
  char buffer[256];
  ::lseek(fd, 0, SEEK_SET);
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > 4096) break;
  }
  return text;
}

// Manifest: "# ..." comments, "command: NAME", one "file: NAME" per file.
struct Manifest {
  std::string command;
  std::vector<std::string> files;
};

Manifest ReadManifest(const fs::path& path) {
  Manifest m;
  struct stat st = {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return m;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return m;
  std::string text;
  char buffer[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("command: ", 0) == 0) m.command = line.substr(9);
    if (line.rfind("file: ", 0) == 0) {
      const std::string name = line.substr(6);
      // Only plain relative names inside the directory are ours to touch.
      const fs::path p(name);
      bool safe = !name.empty() && p.is_relative();
      for (const auto& part : p) safe = safe && part != ".." && part != ".";
      if (safe) m.files.push_back(name);
    }
  }
  return m;
}

std::string FormatManifest(const std::string& command, const std::vector<std::string>& files) {
  std::string text =
      "# cleggtune manifest: the files of the last complete run written into this directory.\n"
      "# Files listed here that a later run does not write are removed by it.\n";
  text += "command: " + command + "\n";
  for (const std::string& f : files) text += "file: " + f + "\n";
  return text;
}

// Removes leftovers of killed processes: staging directories (only a lock
// holder makes them, and we hold the lock) and atomic temporaries whose
// writer is gone, in `dir` and in the subdirectories a manifest names.
void RemoveStaleTemporaries(const fs::path& dir, const std::vector<std::string>& manifest_files) {
  std::set<fs::path> scan = {dir};
  for (const std::string& f : manifest_files) {
    const fs::path parent = fs::path(f).parent_path();
    if (!parent.empty()) scan.insert(dir / parent);
  }
  for (const fs::path& d : scan) {
    std::error_code ec;
    if (!fs::is_directory(fs::symlink_status(d, ec))) continue;
    for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      long pid = 0;
      const fs::file_status st = it->symlink_status(ec);
      if (d == dir && IsStagingName(name, &pid) && fs::is_directory(st)) {
        std::error_code rm;
        fs::remove_all(it->path(), rm);
      } else if (IsAtomicTemporaryName(name, &pid) && fs::is_regular_file(st) && !ProcessAlive(pid)) {
        std::error_code rm;
        fs::remove(it->path(), rm);
      }
    }
  }
}

void FsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

struct OutputDirectory::State {
  fs::path dir;
  std::string dir_text;
  std::string command;
  int lock_fd = -1;
  Manifest previous;
  // Directories Open created (deepest first): removed again when nothing was
  // ever committed, so that a run that fails leaves no trace.
  std::vector<fs::path> created;
  bool committed_any = false;
  ~State() {
    if (!committed_any && !created.empty()) {
      std::error_code ec;
      fs::remove(dir / kLockFileName, ec);
      for (const fs::path& d : created) {
        if (!fs::remove(d, ec)) break;  // not empty (or gone): stop there
      }
    }
    if (lock_fd >= 0) ::close(lock_fd);  // releases the flock
  }
};

struct OutputDirectory::Transaction::State {
  OutputDirectory::State* owner = nullptr;
  fs::path staging;
  std::set<std::string> kept;
  bool committed = false;
  ~State() {
    if (!committed && !staging.empty()) {
      std::error_code ec;
      fs::remove_all(staging, ec);
    }
  }
};

OutputDirectory::OutputDirectory(std::unique_ptr<State> state) : state_(std::move(state)) {}
OutputDirectory::OutputDirectory(OutputDirectory&&) noexcept = default;
OutputDirectory& OutputDirectory::operator=(OutputDirectory&&) noexcept = default;
OutputDirectory::~OutputDirectory() = default;

OutputDirectory OutputDirectory::Open(const std::string& dir, const std::string& command) {
  if (dir.empty()) throw ConfigError("", 0, "--out", "the output directory must not be empty");
  auto state = std::make_unique<State>();
  {
    std::error_code ec;
    fs::path start = fs::absolute(dir, ec).lexically_normal();
    if (start.filename().empty()) start = start.parent_path();  // "out/" -> "out"
    for (fs::path p = start; !p.empty() && !fs::exists(fs::symlink_status(p, ec)); p = p.parent_path()) {
      state->created.push_back(p);
      if (p == p.parent_path()) break;
    }
  }
  EnsureDirectory(dir);
  state->dir = fs::path(dir);
  state->dir_text = dir;
  state->command = command;

  const fs::path lock_path = state->dir / kLockFileName;
  CheckReplaceable(lock_path.string());
  state->lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (state->lock_fd < 0) throw IoFailure("cannot open the lock file", lock_path.string(), errno);
  struct stat st = {};
  if (::fstat(state->lock_fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw UnsafeOutputError(lock_path.string(), "the lock file is not a regular file");
  if (::flock(state->lock_fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error != EWOULDBLOCK) throw IoFailure("cannot lock", lock_path.string(), error);
    std::string holder = ReadSmallFile(state->lock_fd);
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    throw ConfigError(dir, 0, "",
                      "is in use by another cleggtune process" +
                          (holder.empty() ? std::string() : " (" + holder + ")") +
                          "; wait for it to finish or choose another output directory");
  }
  const std::string owner = "pid " + std::to_string(::getpid()) + " (cleggtune " + command + ")\n";
  if (::ftruncate(state->lock_fd, 0) == 0) {
    ::lseek(state->lock_fd, 0, SEEK_SET);
    [[maybe_unused]] const ssize_t n = ::write(state->lock_fd, owner.data(), owner.size());
  }

  state->previous = ReadManifest(state->dir / kManifestFileName);
  RemoveStaleTemporaries(state->dir, state->previous.files);
  return OutputDirectory(std::move(state));
}

const std::string& OutputDirectory::path() const { return state_->dir_text; }

std::string OutputDirectory::PathOf(const std::string& name) const {
  return (state_->dir / name).string();
}

const std::vector<std::string>& OutputDirectory::previous_files() const {
  return state_->previous.files;
}

const std::string& OutputDirectory::previous_command() const { return state_->previous.command; }

void OutputDirectory::CheckTargets(const std::vector<std::string>& names) const {
  for (const std::string& name : names) CheckReplaceable((state_->dir / name).string());
}

std::vector<std::string> OutputDirectory::DiscardPrevious() {
  std::vector<std::string> removed;
  for (const std::string& f : state_->previous.files) {
    const fs::path p = state_->dir / f;
    struct stat st = {};
    if (::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::unlink(p.c_str()) == 0)
      removed.push_back(f);
  }
  const fs::path manifest = state_->dir / kManifestFileName;
  struct stat st = {};
  if (::lstat(manifest.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(manifest.c_str());
  state_->previous = Manifest{};
  FsyncDirectory(state_->dir);
  return removed;
}

OutputDirectory::Transaction OutputDirectory::Begin() {
  static std::atomic<unsigned long> counter{0};
  auto t = std::make_unique<Transaction::State>();
  t->owner = state_.get();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate =
        state_->dir / (std::string(kStagingPrefix) + std::to_string(::getpid()) + "." +
                       std::to_string(counter.fetch_add(1)));
    if (::mkdir(candidate.c_str(), 0777) == 0) {
      t->staging = candidate;
      break;
    }
    if (errno != EEXIST) throw IoFailure("cannot create a staging directory in", state_->dir_text, errno);
  }
  if (t->staging.empty()) throw IoFailure("cannot create a staging directory in", state_->dir_text, EEXIST);
  return Transaction(std::move(t));
}

OutputDirectory::Transaction::Transaction(std::unique_ptr<State> state) : state_(std::move(state)) {}
OutputDirectory::Transaction::Transaction(Transaction&&) noexcept = default;
OutputDirectory::Transaction& OutputDirectory::Transaction::operator=(Transaction&&) noexcept = default;
OutputDirectory::Transaction::~Transaction() = default;

bool OutputDirectory::Transaction::committed() const { return state_ && state_->committed; }

std::string OutputDirectory::Transaction::StagedPath(const std::string& name) {
  const fs::path p = state_->staging / name;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create '" + p.parent_path().string() + "': " + ec.message());
  return p.string();
}

void OutputDirectory::Transaction::Write(const std::string& name, const std::string& content) {
  WriteFileAtomic(StagedPath(name), content);
}

void OutputDirectory::Transaction::Keep(const std::string& name) { state_->kept.insert(name); }

void OutputDirectory::Transaction::Commit() {
  State& t = *state_;
  const fs::path& dir = t.owner->dir;
  // What was staged: every regular file under the staging directory.
  std::vector<std::string> staged;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(t.staging, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const std::string name = fs::relative(it->path(), t.staging).string();
    long pid = 0;
    if (IsAtomicTemporaryName(it->path().filename().string(), &pid)) continue;
    staged.push_back(name);
  }
  if (ec) throw std::runtime_error("cannot list '" + t.staging.string() + "': " + ec.message());
  std::sort(staged.begin(), staged.end());

  // Every target must be replaceable before anything moves.
  for (const std::string& name : staged) {
    const fs::path target = dir / name;
    if (target.parent_path() != dir) EnsureDirectory(target.parent_path().string());
    CheckReplaceable(target.string());
  }
  for (const std::string& name : staged) {
    const fs::path from = t.staging / name;
    const fs::path to = dir / name;
    CheckReplaceable(to.string());
    if (::rename(from.c_str(), to.c_str()) != 0) throw IoFailure("cannot move a result into", to.string(), errno);
  }
  std::set<std::string> current(staged.begin(), staged.end());
  current.insert(t.kept.begin(), t.kept.end());
  // The previous run's files that this run does not write would look current.
  for (const std::string& old : t.owner->previous.files) {
    if (current.count(old)) continue;
    const fs::path p = dir / old;
    struct stat st = {};
    if (::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(p.c_str());
  }
  const std::vector<std::string> files(current.begin(), current.end());
  fs::remove_all(t.staging, ec);
  FsyncDirectory(dir);
  WriteFileAtomic((dir / kManifestFileName).string(), FormatManifest(t.owner->command, files));
  t.owner->previous.files = files;
  t.owner->previous.command = t.owner->command;
  t.owner->committed_any = true;
  t.committed = true;
}

}  // namespace cleggtune
