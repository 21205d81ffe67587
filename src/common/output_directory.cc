#include "cleggtune/common/output_directory.h"

#include <dirent.h>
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
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "cleggtune/common/atomic_file.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/input_file.h"

namespace cleggtune {
namespace fs = std::filesystem;

namespace internal {
namespace {
std::function<void(int)>& CommitStepHook() {
  static std::function<void(int)> hook;
  return hook;
}
}  // namespace
void SetCommitStepHook(std::function<void(int step)> hook) { CommitStepHook() = std::move(hook); }
}  // namespace internal

namespace {

constexpr const char* kStagingPrefix = ".staging.";
constexpr const char* kBackupSuffix = ".previous";
constexpr std::size_t kMaxManifestBytes = 16u << 20;  // 16 MiB: a manifest is a few kB

std::runtime_error IoFailure(const std::string& what, const std::string& path, int error) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(error));
}

bool ProcessAlive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// ".staging.<pid>.<n>" (and its backup ".staging.<pid>.<n>.previous")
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

// A descriptor closed when it goes out of scope.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      Reset();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { Reset(); }
  int get() const { return fd_; }
  bool ok() const { return fd_ >= 0; }
  void Reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

std::vector<std::string> Components(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t slash = name.find('/', start);
    parts.push_back(name.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return parts;
}

bool IsReservedName(const std::string& first) {
  long pid = 0;
  return first == kManifestFileName || first == kLockFileName || first == kJournalFileName ||
         IsStagingName(first, &pid);
}

// A name inside DIR that is ours to touch: relative, no empty, "." or ".."
// component, no control characters, not one of our own bookkeeping names.
bool SafeRelativeName(const std::string& name) {
  if (name.empty() || name.size() > 4096 || name.front() == '/') return false;
  for (const char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  const std::vector<std::string> parts = Components(name);
  for (const std::string& p : parts)
    if (p.empty() || p == "." || p == "..") return false;
  return !IsReservedName(parts.front());
}

std::string ParentOf(const std::string& name) {
  const std::size_t slash = name.rfind('/');
  return slash == std::string::npos ? std::string() : name.substr(0, slash);
}
std::string LeafOf(const std::string& name) {
  const std::size_t slash = name.rfind('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

std::string Shown(const std::string& dir_text, const std::string& name) {
  return (fs::path(dir_text) / name).string();
}

UnsafeOutputError NotADirectory(const std::string& shown, mode_t mode) {
  return UnsafeOutputError(shown, std::string("it is ") + FileKindName(mode) +
                                      ", and cleggtune never writes or removes anything through a link or "
                                      "non-directory below its output directory");
}

// Opens the directory `rel` (components separated by '/', "" = base itself)
// below `base` without following any link. With `create`, missing
// components are made (mkdirat) and appended to *created. Returns an invalid
// Fd with errno set when a component is missing (ENOENT) or is not a real
// directory (ELOOP / ENOTDIR); *bad receives that component's name relative
// to base.
Fd OpenDirAt(int base, const std::string& rel, bool create, std::string* bad = nullptr,
             std::vector<std::string>* created = nullptr) {
  Fd fd(::fcntl(base, F_DUPFD_CLOEXEC, 0));
  if (!fd.ok() || rel.empty()) return fd;
  std::string so_far;
  for (const std::string& part : Components(rel)) {
    so_far += (so_far.empty() ? "" : "/") + part;
    int next = ::openat(fd.get(), part.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (next < 0 && errno == ENOENT && create) {
      if (::mkdirat(fd.get(), part.c_str(), 0777) == 0) {
        if (created) created->push_back(so_far);
      } else if (errno != EEXIST) {
        if (bad) *bad = so_far;
        return Fd();
      }
      next = ::openat(fd.get(), part.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    }
    if (next < 0) {
      if (bad) *bad = so_far;
      return Fd();
    }
    fd = Fd(next);
  }
  return fd;
}

// lstat of `leaf` in `dir_fd`: false (errno ENOENT) when absent.
bool StatAt(int dir_fd, const std::string& leaf, struct stat* st) {
  return ::fstatat(dir_fd, leaf.c_str(), st, AT_SYMLINK_NOFOLLOW) == 0;
}

// Every component of `name` below DIR is absent or a real directory, and the
// last is absent or a regular file: else UnsafeOutputError.
void CheckTargetAt(int dir_fd, const std::string& dir_text, const std::string& name) {
  Fd fd(::fcntl(dir_fd, F_DUPFD_CLOEXEC, 0));
  const std::vector<std::string> parts = Components(name);
  std::string so_far;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    so_far += (so_far.empty() ? "" : "/") + parts[i];
    struct stat st = {};
    if (!StatAt(fd.get(), parts[i], &st)) {
      if (errno == ENOENT) return;  // created by the commit
      throw IoFailure("cannot inspect", Shown(dir_text, so_far), errno);
    }
    if (i + 1 == parts.size()) {
      if (S_ISREG(st.st_mode)) return;
      throw UnsafeOutputError(Shown(dir_text, so_far), std::string("it is ") + FileKindName(st.st_mode) +
                                                            ", and cleggtune only ever replaces regular files");
    }
    if (!S_ISDIR(st.st_mode)) throw NotADirectory(Shown(dir_text, so_far), st.st_mode);
    Fd next(::openat(fd.get(), parts[i].c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (!next.ok()) throw IoFailure("cannot open", Shown(dir_text, so_far), errno);
    fd = std::move(next);
  }
}

// A regular file at `name` below DIR reached without a link: its parent's
// descriptor (invalid when there is none, or it is not a regular file).
Fd RegularFileParent(int dir_fd, const std::string& name) {
  Fd parent = OpenDirAt(dir_fd, ParentOf(name), false);
  struct stat st = {};
  if (!parent.ok() || !StatAt(parent.get(), LeafOf(name), &st) || !S_ISREG(st.st_mode)) return Fd();
  return parent;
}

// Reads a small bookkeeping file (manifest, journal) of DIR: "" when absent;
// UnsafeOutputError when it is not a regular file (a link, FIFO, directory:
// refused before anything is moved, and never opened in a way that blocks).
std::string ReadBookkeepingFile(int dir_fd, const std::string& dir_text, const char* name, bool* present) {
  *present = false;
  const std::string shown = Shown(dir_text, name);
  struct stat st = {};
  if (!StatAt(dir_fd, name, &st)) {
    if (errno == ENOENT) return {};
    throw IoFailure("cannot inspect", shown, errno);
  }
  if (!S_ISREG(st.st_mode))
    throw UnsafeOutputError(shown, std::string("it is ") + FileKindName(st.st_mode) +
                                       ", where cleggtune keeps a regular file of its own; remove it and run again");
  Fd fd(::openat(dir_fd, name, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
  if (!fd.ok()) throw IoFailure("cannot open", shown, errno);
  if (::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode))
    throw UnsafeOutputError(shown, "it is not a regular file, where cleggtune keeps a regular file of its own");
  if (static_cast<std::size_t>(st.st_size) > kMaxManifestBytes)
    throw ConfigError(shown, 0, "",
                      "is " + std::to_string(st.st_size) + " bytes, more than cleggtune ever writes there (" +
                          std::to_string(kMaxManifestBytes) + "); remove it and run again");
  std::string text;
  char buffer[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoFailure("cannot read", shown, errno);
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > kMaxManifestBytes) break;
  }
  *present = true;
  return text;
}

// Manifest: "# ..." comments, "command: NAME", one "file: NAME" per file.
struct Manifest {
  std::string command;
  std::vector<std::string> files;
};

Manifest ParseManifest(const std::string& text) {
  Manifest m;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("command: ", 0) == 0) m.command = line.substr(9);
    // Only plain relative names inside the directory are ours to touch; a
    // line naming anything else (an edited manifest) is ignored.
    if (line.rfind("file: ", 0) == 0 && SafeRelativeName(line.substr(6))) m.files.push_back(line.substr(6));
  }
  return m;
}

Manifest ReadManifestAt(int dir_fd, const std::string& dir_text) {
  bool present = false;
  return ParseManifest(ReadBookkeepingFile(dir_fd, dir_text, kManifestFileName, &present));
}

std::string FormatManifest(const std::string& command, const std::vector<std::string>& files) {
  std::string text =
      "# cleggtune manifest: the files of the last complete run written into this directory.\n"
      "# Files listed here that a later run does not write are removed by it.\n";
  text += "command: " + command + "\n";
  for (const std::string& f : files) text += "file: " + f + "\n";
  return text;
}

// The kind of workflow a command's set belongs to: `pick --sensitivity`
// writes the set `sensitivity` writes.
std::string WorkflowKind(const std::string& command) {
  if (command == "pick --sensitivity") return "sensitivity";
  return command;
}

// A directory is another workflow's when its manifest names a command whose
// kind differs (a directory without a manifest, or a manifest of a version
// that recorded no command, belongs to no one).
bool OwnedByAnother(const Manifest& m, const std::string& command) {
  return !m.command.empty() && WorkflowKind(m.command) != WorkflowKind(command);
}

std::string FileList(const std::vector<std::string>& files) {
  std::string list;
  const std::size_t shown = std::min<std::size_t>(files.size(), 8);
  for (std::size_t i = 0; i < shown; ++i) list += (i ? ", " : "") + files[i];
  if (files.size() > shown) list += ", and " + std::to_string(files.size() - shown) + " more";
  return list;
}

std::string SetDescription(const Manifest& m) {
  return "the results of `cleggtune " + m.command + "` (" + std::to_string(m.files.size()) + " file" +
         (m.files.size() == 1 ? "" : "s") + (m.files.empty() ? "" : ": " + FileList(m.files)) + ")";
}

// The entries of a directory (names only), without following anything.
std::vector<std::string> ListAt(int dir_fd) {
  std::vector<std::string> names;
  const int fd = ::openat(dir_fd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return names;
  DIR* d = ::fdopendir(fd);
  if (!d) {
    ::close(fd);
    return names;
  }
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  ::closedir(d);
  return names;
}

// Removes the tree `name` of dir_fd (a real directory; links inside are
// removed as links, never followed).
void RemoveTreeAt(int dir_fd, const std::string& name) {
  struct stat st = {};
  if (!StatAt(dir_fd, name, &st)) return;
  if (!S_ISDIR(st.st_mode)) {
    ::unlinkat(dir_fd, name.c_str(), 0);
    return;
  }
  {
    Fd sub(::openat(dir_fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (!sub.ok()) return;
    for (const std::string& n : ListAt(sub.get())) RemoveTreeAt(sub.get(), n);
  }
  ::unlinkat(dir_fd, name.c_str(), AT_REMOVEDIR);
}

// Removes leftovers of killed processes: staging and backup directories
// (only a lock holder makes them, and we hold the lock) and atomic
// temporaries whose writer is gone, in DIR and in the subdirectories a
// manifest names (reached without links).
void RemoveStaleTemporaries(int dir_fd, const std::vector<std::string>& manifest_files) {
  std::set<std::string> scan = {""};
  for (const std::string& f : manifest_files) scan.insert(ParentOf(f));
  for (const std::string& rel : scan) {
    Fd d = OpenDirAt(dir_fd, rel, false);
    if (!d.ok()) continue;
    for (const std::string& name : ListAt(d.get())) {
      long pid = 0;
      struct stat st = {};
      if (!StatAt(d.get(), name, &st)) continue;
      if (rel.empty() && IsStagingName(name, &pid) && S_ISDIR(st.st_mode)) {
        RemoveTreeAt(d.get(), name);
      } else if (IsAtomicTemporaryName(name, &pid) && S_ISREG(st.st_mode) && !ProcessAlive(pid)) {
        ::unlinkat(d.get(), name.c_str(), 0);
      }
    }
  }
}

// ---- the journal ------------------------------------------------------------

struct JournalStep {
  enum Kind { kReplace, kRemove, kManifest } kind;
  std::string name;  // relative to DIR (kManifest: the manifest)
};

struct Journal {
  std::string staging;  // ".staging.<pid>.<n>"
  std::vector<JournalStep> steps;
};

constexpr const char* kJournalHeader = "# cleggtune journal 1";

std::string FormatJournal(const Journal& j) {
  std::string text = std::string(kJournalHeader) +
                     ": a commit in progress. The next cleggtune run over this directory completes it.\n";
  text += "staging: " + j.staging + "\n";
  for (const JournalStep& s : j.steps) {
    if (s.kind == JournalStep::kReplace) text += "replace: " + s.name + "\n";
    if (s.kind == JournalStep::kRemove) text += "remove: " + s.name + "\n";
    if (s.kind == JournalStep::kManifest) text += "manifest\n";
  }
  return text + "end\n";
}

// False for a journal that is not whole (no end line, no valid staging
// name): it was never acted on (steps start once it is whole on disk).
bool ParseJournal(const std::string& text, Journal* j) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.rfind(kJournalHeader, 0) != 0) return false;
  bool ended = false;
  while (std::getline(in, line)) {
    if (ended) return false;
    if (line == "end") {
      ended = true;
    } else if (line.rfind("staging: ", 0) == 0) {
      long pid = 0;
      j->staging = line.substr(9);
      if (!IsStagingName(j->staging, &pid) || j->staging.find('/') != std::string::npos) return false;
    } else if (line.rfind("replace: ", 0) == 0) {
      // A name that is not ours to touch is ignored, never acted on.
      if (SafeRelativeName(line.substr(9))) j->steps.push_back({JournalStep::kReplace, line.substr(9)});
    } else if (line.rfind("remove: ", 0) == 0) {
      if (SafeRelativeName(line.substr(8))) j->steps.push_back({JournalStep::kRemove, line.substr(8)});
    } else if (line == "manifest") {
      j->steps.push_back({JournalStep::kManifest, kManifestFileName});
    }
  }
  return ended && !j->staging.empty();
}

void FsyncAt(int dir_fd, const std::string& rel) {
  Fd d = OpenDirAt(dir_fd, rel, false);
  if (d.ok()) ::fsync(d.get());
}

// Completes a journal left by a commit that did not finish: every listed
// file still in staging is moved in, every listed old file removed, the
// staged manifest moved in last. Throws (and leaves the journal) when a step
// cannot be done.
void RollForward(int dir_fd, const std::string& dir_text, const Journal& j) {
  Fd staging(::openat(dir_fd, j.staging.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  std::set<std::string> dirs = {""};
  for (const JournalStep& s : j.steps) {
    const std::string parent = ParentOf(s.name), leaf = LeafOf(s.name);
    if (s.kind == JournalStep::kRemove) {
      Fd p = RegularFileParent(dir_fd, s.name);
      if (p.ok() && ::unlinkat(p.get(), leaf.c_str(), 0) != 0 && errno != ENOENT)
        throw IoFailure("cannot complete the interrupted commit (see " + std::string(kJournalFileName) + "): remove",
                        Shown(dir_text, s.name), errno);
      dirs.insert(parent);
      continue;
    }
    if (!staging.ok()) continue;  // everything staged was moved in already
    Fd from = OpenDirAt(staging.get(), parent, false);
    struct stat st = {};
    if (!from.ok() || !StatAt(from.get(), leaf, &st)) continue;  // moved in already
    if (!S_ISREG(st.st_mode)) continue;                            // not ours
    CheckTargetAt(dir_fd, dir_text, s.name);
    Fd to = OpenDirAt(dir_fd, parent, true);
    if (!to.ok() || ::renameat(from.get(), leaf.c_str(), to.get(), leaf.c_str()) != 0)
      throw IoFailure("cannot complete the interrupted commit (see " + std::string(kJournalFileName) + "): move into",
                      Shown(dir_text, s.name), errno);
    dirs.insert(parent);
  }
  for (const std::string& d : dirs) FsyncAt(dir_fd, d);
}

}  // namespace

struct OutputDirectory::State {
  fs::path dir;
  std::string dir_text;
  std::string command;
  int dir_fd = -1;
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
    if (dir_fd >= 0) ::close(dir_fd);
    if (lock_fd >= 0) ::close(lock_fd);  // releases the flock
  }
};

struct OutputDirectory::Transaction::State {
  OutputDirectory::State* owner = nullptr;
  fs::path staging;
  std::string staging_name;  // ".staging.<pid>.<n>"
  std::set<std::string> kept;
  bool committed = false;
  // A commit whose undo failed leaves its journal, staging and backup for
  // the next Open to roll forward.
  bool keep_staging = false;
  ~State() {
    if (committed || keep_staging || staging_name.empty() || !owner) return;
    RemoveTreeAt(owner->dir_fd, staging_name);
    RemoveTreeAt(owner->dir_fd, staging_name + kBackupSuffix);
  }
};

OutputDirectory::OutputDirectory(std::unique_ptr<State> state) : state_(std::move(state)) {}
OutputDirectory::OutputDirectory(OutputDirectory&&) noexcept = default;
OutputDirectory& OutputDirectory::operator=(OutputDirectory&&) noexcept = default;
OutputDirectory::~OutputDirectory() = default;

std::string OutputDirectory::OverwriteNote(const std::string& dir, const std::string& command) {
  Fd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!fd.ok()) return {};
  Manifest m;
  try {
    m = ReadManifestAt(fd.get(), dir);
  } catch (const std::exception&) {
    return {};  // Open reports it
  }
  if (!OwnedByAnother(m, command)) return {};
  return "--overwrite: " + (fs::path(dir) / "").string() + " holds " + SetDescription(m) +
         "; this run of `cleggtune " + command + "` replaces that set, and the files it does not write again are "
         "removed";
}

OutputDirectory OutputDirectory::Open(const std::string& dir, const std::string& command, OpenOptions options) {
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
  // DIR itself may be a link (to a bigger disk); everything below it is
  // reached from this descriptor without following links.
  state->dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (state->dir_fd < 0) throw IoFailure("cannot open the output directory", dir, errno);

  const std::string lock_path = Shown(dir, kLockFileName);
  {
    struct stat st = {};
    if (StatAt(state->dir_fd, kLockFileName, &st) && !S_ISREG(st.st_mode))
      throw UnsafeOutputError(lock_path, std::string("it is ") + FileKindName(st.st_mode) +
                                             ", and cleggtune only ever replaces regular files");
  }
  state->lock_fd = ::openat(state->dir_fd, kLockFileName, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  if (state->lock_fd < 0) throw IoFailure("cannot open the lock file", lock_path, errno);
  struct stat st = {};
  if (::fstat(state->lock_fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw UnsafeOutputError(lock_path, "the lock file is not a regular file");
  if (::flock(state->lock_fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error != EWOULDBLOCK) throw IoFailure("cannot lock", lock_path, error);
    std::string holder;
    char buffer[256];
    ::lseek(state->lock_fd, 0, SEEK_SET);
    const ssize_t n = ::read(state->lock_fd, buffer, sizeof buffer);
    if (n > 0) holder.assign(buffer, static_cast<std::size_t>(n));
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    throw ConfigError(dir, 0, "",
                      "is in use by another cleggtune process" +
                          (holder.empty() ? std::string() : " (" + holder + ")") +
                          "; wait for it to finish or choose another output directory");
  }
  // Both bookkeeping files must be regular (or absent) before anything is
  // acted on.
  bool have_journal = false;
  const std::string journal_text = ReadBookkeepingFile(state->dir_fd, dir, kJournalFileName, &have_journal);
  ReadManifestAt(state->dir_fd, dir);
  if (have_journal) {
    Journal j;
    if (ParseJournal(journal_text, &j)) RollForward(state->dir_fd, dir, j);
    if (::unlinkat(state->dir_fd, kJournalFileName, 0) != 0 && errno != ENOENT)
      throw IoFailure("cannot remove", Shown(dir, kJournalFileName), errno);
    ::fsync(state->dir_fd);
  }
  state->previous = ReadManifestAt(state->dir_fd, dir);
  if (OwnedByAnother(state->previous, command) && !options.overwrite)
    throw ConfigError(dir, 0, "",
                      "holds " + SetDescription(state->previous) + ", and `cleggtune " + command +
                          "` would replace or remove them; choose another output directory, or pass --overwrite to "
                          "replace that set");
  // Ours now (a refused run leaves even the lock file as it was).
  const std::string owner = "pid " + std::to_string(::getpid()) + " (cleggtune " + command + ")\n";
  if (::ftruncate(state->lock_fd, 0) == 0) {
    ::lseek(state->lock_fd, 0, SEEK_SET);
    [[maybe_unused]] const ssize_t n = ::write(state->lock_fd, owner.data(), owner.size());
  }
  RemoveStaleTemporaries(state->dir_fd, state->previous.files);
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
  for (const std::string& name : names) CheckTargetAt(state_->dir_fd, state_->dir_text, name);
}

std::vector<std::string> OutputDirectory::DiscardPrevious() {
  std::vector<std::string> removed;
  std::set<std::string> dirs = {""};
  for (const std::string& f : state_->previous.files) {
    Fd parent = RegularFileParent(state_->dir_fd, f);
    if (parent.ok() && ::unlinkat(parent.get(), LeafOf(f).c_str(), 0) == 0) {
      removed.push_back(f);
      dirs.insert(ParentOf(f));
    }
  }
  struct stat st = {};
  if (StatAt(state_->dir_fd, kManifestFileName, &st) && S_ISREG(st.st_mode))
    ::unlinkat(state_->dir_fd, kManifestFileName, 0);
  state_->previous = Manifest{};
  for (const std::string& d : dirs) FsyncAt(state_->dir_fd, d);
  return removed;
}

OutputDirectory::Transaction OutputDirectory::Begin() {
  static std::atomic<unsigned long> counter{0};
  auto t = std::make_unique<Transaction::State>();
  t->owner = state_.get();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name =
        std::string(kStagingPrefix) + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
    if (::mkdirat(state_->dir_fd, name.c_str(), 0777) == 0) {
      t->staging = state_->dir / name;
      t->staging_name = name;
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

namespace {

// One rename of a commit, and how to undo it.
struct Move {
  int from_fd, to_fd;
  std::string from_leaf, to_leaf;
};

}  // namespace

void OutputDirectory::Transaction::Commit() {
  State& t = *state_;
  OutputDirectory::State& o = *t.owner;
  const int dir_fd = o.dir_fd;
  const std::string& dir_text = o.dir_text;

  // What was staged: every regular file under the staging directory.
  std::vector<std::string> staged;
  {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(t.staging, ec), end; !ec && it != end; it.increment(ec)) {
      if (!fs::is_regular_file(it->symlink_status())) continue;
      const std::string name = fs::relative(it->path(), t.staging).generic_string();
      long pid = 0;
      if (IsAtomicTemporaryName(it->path().filename().string(), &pid)) continue;
      if (!SafeRelativeName(name))
        throw std::logic_error("a result named '" + name + "' is not a plain name cleggtune may write");
      staged.push_back(name);
    }
    if (ec) throw std::runtime_error("cannot list '" + t.staging.string() + "': " + ec.message());
  }
  std::sort(staged.begin(), staged.end());
  std::set<std::string> current(staged.begin(), staged.end());
  for (const std::string& k : t.kept)
    if (SafeRelativeName(k)) current.insert(k);

  // ---- 1. check everything before anything moves --------------------------
  Fd staging(::openat(dir_fd, t.staging_name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  if (!staging.ok()) throw IoFailure("cannot open the staging directory", t.staging.string(), errno);
  struct stat staging_st = {};
  ::fstat(staging.get(), &staging_st);
  {
    bool present = false;
    ReadBookkeepingFile(dir_fd, dir_text, kManifestFileName, &present);
    ReadBookkeepingFile(dir_fd, dir_text, kJournalFileName, &present);
    if (present) throw UnsafeOutputError(Shown(dir_text, kJournalFileName), "a commit journal is already there");
  }
  for (const std::string& name : staged) CheckTargetAt(dir_fd, dir_text, name);
  // The previous run's files that this run does not write would look
  // current: removed, when they are regular files reached without a link.
  std::vector<std::string> removed;
  for (const std::string& old : o.previous.files)
    if (!current.count(old) && RegularFileParent(dir_fd, old).ok()) removed.push_back(old);

  // Target directories (made now: empty directories are not part of a set)
  // and their descriptors, each on the staging directory's file system.
  std::vector<std::string> created_dirs;
  std::map<std::string, Fd> target_dirs, staged_dirs, backup_dirs;
  const auto undo_created = [&] {
    target_dirs.clear();
    for (auto it = created_dirs.rbegin(); it != created_dirs.rend(); ++it)
      ::unlinkat(dir_fd, it->c_str(), AT_REMOVEDIR);
  };
  const std::string backup_name = t.staging_name + kBackupSuffix;
  try {
    for (const std::string& name : staged) {
      const std::string parent = ParentOf(name);
      if (target_dirs.count(parent)) continue;
      std::string bad;
      Fd d = OpenDirAt(dir_fd, parent, true, &bad, &created_dirs);
      if (!d.ok()) {
        const int error = errno;
        struct stat st = {};
        if ((error == ELOOP || error == ENOTDIR) && ::fstatat(dir_fd, bad.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0)
          throw NotADirectory(Shown(dir_text, bad), st.st_mode);
        throw IoFailure("cannot create", Shown(dir_text, bad), error);
      }
      struct stat st = {};
      ::fstat(d.get(), &st);
      if (st.st_dev != staging_st.st_dev)
        throw UnsafeOutputError(Shown(dir_text, parent),
                                "it is on another file system than " + dir_text +
                                    ", and a set is switched by rename(2), which cannot cross file systems");
      target_dirs.emplace(parent, std::move(d));
      Fd s = OpenDirAt(staging.get(), parent, false);
      if (!s.ok()) throw IoFailure("cannot open the staging directory", (t.staging / parent).string(), errno);
      staged_dirs.emplace(parent, std::move(s));
    }
    for (const std::string& name : removed) {
      const std::string parent = ParentOf(name);
      if (!target_dirs.count(parent)) target_dirs.emplace(parent, RegularFileParent(dir_fd, name));
    }
    target_dirs.emplace("", Fd(::fcntl(dir_fd, F_DUPFD_CLOEXEC, 0)));  // the manifest's
    // The backup directory mirrors the targets' tree.
    if (::mkdirat(dir_fd, backup_name.c_str(), 0777) != 0)
      throw IoFailure("cannot create a backup directory in", dir_text, errno);
    Fd backup(::openat(dir_fd, backup_name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    for (const auto& [parent, fd] : target_dirs) {
      Fd b = OpenDirAt(backup.get(), parent, true);
      if (!b.ok()) throw IoFailure("cannot create a backup directory in", dir_text, errno);
      backup_dirs.emplace(parent, std::move(b));
    }
    staged_dirs.emplace("", Fd(::fcntl(staging.get(), F_DUPFD_CLOEXEC, 0)));
    // The new manifest, staged like the rest.
    WriteFileAtomicAt(staging.get(), kManifestFileName,
                      FormatManifest(o.command, std::vector<std::string>(current.begin(), current.end())),
                      (t.staging / kManifestFileName).string());
  } catch (...) {
    undo_created();
    throw;
  }

  // ---- 2. the journal: once it is on disk, the commit will complete --------
  Journal journal;
  journal.staging = t.staging_name;
  for (const std::string& name : staged) journal.steps.push_back({JournalStep::kReplace, name});
  for (const std::string& name : removed) journal.steps.push_back({JournalStep::kRemove, name});
  journal.steps.push_back({JournalStep::kManifest, kManifestFileName});
  try {
    WriteFileAtomicAt(dir_fd, kJournalFileName, FormatJournal(journal), Shown(dir_text, kJournalFileName));
  } catch (...) {
    undo_created();
    throw;
  }

  // ---- 3. the steps, each undoable until the end ----------------------------
  std::vector<Move> done;
  int step = 0;
  const auto move = [&](int from_fd, const std::string& from_leaf, int to_fd, const std::string& to_leaf,
                        const std::string& shown) {
    if (const auto& hook = internal::CommitStepHook()) hook(step);
    ++step;
    if (::renameat(from_fd, from_leaf.c_str(), to_fd, to_leaf.c_str()) != 0)
      throw IoFailure("cannot move a result into", shown, errno);
    done.push_back({from_fd, to_fd, from_leaf, to_leaf});
  };
  try {
    for (const JournalStep& s : journal.steps) {
      const std::string parent = ParentOf(s.name), leaf = LeafOf(s.name);
      const int target = target_dirs.at(parent).get();
      struct stat st = {};
      const bool exists = StatAt(target, leaf, &st);
      if (exists && !S_ISREG(st.st_mode))  // planted since the check
        throw UnsafeOutputError(Shown(dir_text, s.name), std::string("it is ") + FileKindName(st.st_mode) +
                                                             ", and cleggtune only ever replaces regular files");
      if (exists) move(target, leaf, backup_dirs.at(parent).get(), leaf, Shown(dir_text, s.name));
      if (s.kind != JournalStep::kRemove)
        move(staged_dirs.at(parent).get(), leaf, target, leaf, Shown(dir_text, s.name));
    }
  } catch (const std::exception& e) {
    // Undo in reverse: the old set is whole again, and the journal goes.
    bool undone = true;
    for (auto it = done.rbegin(); it != done.rend(); ++it)
      undone = ::renameat(it->to_fd, it->to_leaf.c_str(), it->from_fd, it->from_leaf.c_str()) == 0 && undone;
    if (undone && (::unlinkat(dir_fd, kJournalFileName, 0) == 0 || errno == ENOENT)) {
      ::fsync(dir_fd);
      undo_created();
      throw;
    }
    t.keep_staging = true;
    throw std::runtime_error(std::string(e.what()) + "; the commit could not be undone either: " + dir_text +
                             " holds a journal (" + kJournalFileName +
                             ") that the next cleggtune run over it completes, giving the new set whole");
  }

  // ---- 4. durable, then the journal goes ------------------------------------
  for (const auto& [parent, fd] : target_dirs) ::fsync(fd.get());
  ::unlinkat(dir_fd, kJournalFileName, 0);
  ::fsync(dir_fd);
  staged_dirs.clear();
  backup_dirs.clear();
  target_dirs.clear();
  staging.Reset();
  RemoveTreeAt(dir_fd, t.staging_name);
  RemoveTreeAt(dir_fd, backup_name);
  o.previous.files.assign(current.begin(), current.end());
  o.previous.command = o.command;
  o.committed_any = true;
  t.committed = true;
}

}  // namespace cleggtune
