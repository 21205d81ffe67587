#include "cleggtune/common/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "cleggtune/common/cancellation.h"

extern char** environ;

namespace cleggtune {
namespace {

// Closes a descriptor on every way out.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { Close(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void Reset(int fd) {
    Close();
    fd_ = fd;
  }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

bool IsExecutableFile(const std::string& path) {
  struct stat st = {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

// Reads what the pipe holds now; false at its end (all writers closed).
bool Drain(int fd, std::string* into) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n > 0) {
      into->append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    return errno == EAGAIN || errno == EWOULDBLOCK;
  }
}

int OpenPidFd(pid_t pid) {
#ifdef SYS_pidfd_open
  return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
#else
  (void)pid;
  return -1;
#endif
}

bool IsStopSignal(int signal) { return signal == SIGINT || signal == SIGTERM || signal == SIGQUIT; }

}  // namespace

std::string FindExecutable(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return IsExecutableFile(name) ? name : "";
  const char* env = std::getenv("PATH");
  // execvp's search path when PATH is unset.
  const std::string path = env ? env : "/bin:/usr/bin";
  for (std::size_t begin = 0;;) {
    const std::size_t end = path.find(':', begin);
    // An empty entry is the working directory. (Built with append: GCC 12's
    // -Wrestrict misreads `dir = "."; dir + "/" + name`.)
    std::string candidate = path.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    if (candidate.empty()) candidate.push_back('.');
    candidate.append("/").append(name);
    if (IsExecutableFile(candidate)) return candidate;
    if (end == std::string::npos) return "";
    begin = end + 1;
  }
}

ChildResult RunChild(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (argv.empty()) throw std::invalid_argument("RunChild: no program to run");
  ThrowIfCancelled();

  Fd read_end, write_end;
  if (options.captured) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw std::runtime_error("cannot run " + argv[0] + ": pipe: " + std::strerror(errno));
    read_end.Reset(fds[0]);
    write_end.Reset(fds[1]);
    ::fcntl(read_end.get(), F_SETFL, ::fcntl(read_end.get(), F_GETFL) | O_NONBLOCK);
  }

  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  if (int rc = posix_spawn_file_actions_init(&actions); rc != 0)
    throw std::runtime_error("cannot run " + argv[0] + ": " + std::strerror(rc));
  if (int rc = posix_spawnattr_init(&attr); rc != 0) {
    posix_spawn_file_actions_destroy(&actions);
    throw std::runtime_error("cannot run " + argv[0] + ": " + std::strerror(rc));
  }
  struct Destroy {
    posix_spawn_file_actions_t* actions;
    posix_spawnattr_t* attr;
    ~Destroy() {
      posix_spawn_file_actions_destroy(actions);
      posix_spawnattr_destroy(attr);
    }
  } destroy{&actions, &attr};

  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (options.captured) {
    posix_spawn_file_actions_adddup2(&actions, write_end.get(), STDOUT_FILENO);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  } else {
    const std::string& out = options.output_path.empty() ? std::string("/dev/null") : options.output_path;
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW, 0600);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  // The stop signals at their defaults in the child (even when we were
  // started with them ignored), no signal blocked; the child stays in our
  // process group, so that a terminal's Ctrl-C reaches it with us.
  sigset_t defaults, mask;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGQUIT, SIGPIPE}) sigaddset(&defaults, s);
  sigemptyset(&mask);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &mask);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (int rc = posix_spawnp(&pid, argv[0].c_str(), &actions, &attr, args.data(), environ); rc != 0)
    throw std::runtime_error("cannot run " + argv[0] + ": " + std::strerror(rc));
  write_end.Close();

  // Wait, polling the flag: the handler may run on any thread, so an
  // interrupted system call here is not the only sign of a Ctrl-C. With a
  // pidfd the child's end wakes us at once; without one (kernels before
  // 5.3) we look every 10 ms.
  Fd pidfd(OpenPidFd(pid));
  const int timeout_ms = pidfd.get() >= 0 ? 100 : 10;
  bool stopping = false;
  int status = 0;
  for (;;) {
    if (!stopping && CancellationRequested()) {
      ::kill(pid, SIGTERM);  // a signal sent to us alone: the child is ours to stop
      stopping = true;
    }
    pollfd fds[2];
    nfds_t n = 0;
    if (pidfd.get() >= 0) fds[n++] = {pidfd.get(), POLLIN, 0};
    if (read_end.get() >= 0) fds[n++] = {read_end.get(), POLLIN, 0};
    ::poll(fds, n, timeout_ms);  // EINTR: look again below
    if (read_end.get() >= 0 && !Drain(read_end.get(), options.captured)) read_end.Close();
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw std::runtime_error("waitpid for " + argv[0] + ": " + std::strerror(errno));
  }
  if (read_end.get() >= 0) Drain(read_end.get(), options.captured);

  ChildResult result;
  if (WIFEXITED(status)) {
    result.exited = true;
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
    if (IsStopSignal(result.signal)) RequestCancellation();
  }
  ThrowIfCancelled();
  return result;
}

}  // namespace cleggtune
