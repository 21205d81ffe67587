// The MPI implementation of TaskExecutor (exec/task_executor.h) and the
// session main() runs it in (exec/mpi_session.h). The only file that
// includes <mpi.h>; compiled when CMake finds MPI::MPI_CXX.
//
// Topology: a star. Rank 0 (the root) hands out the tasks of a round in
// longest-first order to its own worker threads and, on request, to the
// other ranks (each asks for two tasks per thread, and for one more with
// each result it returns); it receives every result and sends all of them
// to every rank when the round is complete. Records a task emits
// (e.g. an evaluation for the live evaluations.csv) are sent to the root as
// they are made.
//
// All MPI calls after MPI_Init are made by one communication thread per
// rank (MPI_THREAD_SERIALIZED), which polls for messages about every
// millisecond, sends what the main and worker threads queue, and keeps
// watch:
//   - heartbeats every 0.1 s each way; a rank silent for longer than the
//     timeout (CLEGGTUNE_RANK_TIMEOUT seconds, default 30; 0.6 s once a
//     cancellation is under way, when every live rank answers at once) is
//     lost, and a wait for it throws RankLost;
//   - Ctrl-C on any rank is Ctrl-C on every rank (the cancellation flag is
//     forwarded through the root).
// Errors of MPI calls are returned (MPI_ERRORS_RETURN), not fatal: a failed
// send or receive marks its peer lost.
#include <fcntl.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/exec/mpi_session.h"
#include "cleggtune/exec/thread_pool.h"

namespace cleggtune {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int kTag = 4242;
constexpr double kHeartbeatSeconds = 0.1;
// Once a cancellation is under way every live rank answers within a few
// heartbeats; a launcher that tears a job down after losing a rank (Open
// MPI's mpirun: SIGTERM to the others, SIGKILL one second later) leaves
// about a second to notice it and end cleanly.
constexpr double kCancelQuietSeconds = 0.6;
constexpr double kDefaultTimeoutSeconds = 30.0;
constexpr double kFinishWaitSeconds = 60.0;
// A rank asks for this many tasks per thread at the start of a round (and
// for one more with each result): a thread that finishes one finds the next
// already there, instead of waiting a round trip to the root.
constexpr std::size_t kTasksPerThread = 2;

enum class Msg : std::uint8_t {
  kHeartbeat = 1,
  kCancel,     // the cancellation flag is set (either way)
  kRequest,    // peer -> root: round, count: give me up to `count` tasks
  kAssign,     // root -> peer: round, task indices, none left?
  kResult,     // peer -> root: round, task, ran, error, result bytes (and a request for one more)
  kRecord,     // peer -> root: round, record bytes
  kStop,       // root -> peer: round: StopRequested from now on
  kRoundAll,   // root -> peer: round, flags, every task's result
  kGather,     // peer -> root: sequence, bytes
  kGatherAll,  // root -> peer: sequence, every rank's bytes
  kLeave,      // peer -> root: its program ended (exit code, error)
  kFinish,     // root -> peer: the run ends with this exit code
  kFinished,   // peer -> root: the last message a peer sends
};

struct Message {
  int source = 0;
  Msg type = Msg::kHeartbeat;
  std::uint64_t id = 0;  // round or gather sequence
  std::string body;
};

std::string Pack(Msg type, std::uint64_t id, const std::string& body = {}) {
  std::string out;
  out.reserve(9 + body.size());
  ByteCodec c(&out);
  CodeAll(c, type, id);
  out += body;
  return out;
}

Message Unpack(int source, std::string bytes) {
  Message m;
  m.source = source;
  ByteCodec c(std::string_view(bytes).substr(0, 9));
  CodeAll(c, m.type, m.id);
  m.body = bytes.substr(9);
  return m;
}

thread_local bool t_in_task = false;

class MpiExecutor final : public TaskExecutor {
 public:
  MpiExecutor(MPI_Comm comm, int rank, int size, int diag_fd)
      : comm_(comm), rank_(rank), size_(size), diag_fd_(diag_fd),
        last_seen_(static_cast<std::size_t>(size), Clock::now()),
        lost_peer_(static_cast<std::size_t>(size), false),
        finished_(static_cast<std::size_t>(size), false) {
    if (const char* t = std::getenv("CLEGGTUNE_RANK_TIMEOUT")) {
      const double v = std::atof(t);
      if (v > 0) timeout_ = v;
    }
    if (size_ > 1) comm_thread_ = std::thread([this] { CommLoop(); });
  }
  ~MpiExecutor() override { StopCommThread(); }

  int rank() const override { return rank_; }
  int ranks() const override { return size_; }

  void Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) override;
  std::vector<std::string> AllGather(std::string mine) override;

  // The shutdown handshake (see DistributedSession::Finish).
  int Finish(int exit_code, const std::string& error);
  bool AnyLost() {
    std::lock_guard<std::mutex> lock(mu_);
    return any_lost_;
  }
  std::string LostMessage() {
    std::lock_guard<std::mutex> lock(mu_);
    return lost_message_;
  }
  void Note(const std::string& line) const {
    const std::string text = line + "\n";
    if (write(diag_fd_, text.data(), text.size()) < 0) return;
  }

 private:
  struct Round;
  class Context;

  // ---- shared with the communication thread (under mu_) ----
  void Send(int dest, std::string bytes);  // queue
  void SendToPeers(const std::string& bytes);
  void CommLoop();
  void Handle(Message& m, std::unique_lock<std::mutex>& lock);
  void ServeRequest(int peer, std::uint64_t round, std::size_t count);
  void StopRound(Round& r);  // root: StopRequested everywhere
  void MarkGone(int peer, const std::string& why, bool lost);
  void StopCommThread();
  // Root: why the current wait cannot finish ("" when it can).
  std::string Trouble() const;
  bool RootGone() const { return root_finish_code_.has_value() || root_lost_; }

  // ---- the round, on the root and on the peers ----
  void RunRoot(std::vector<ExecutorTask>& tasks, const RunSpec& spec);
  void RunPeer(std::vector<ExecutorTask>& tasks, const RunSpec& spec);
  void RootWorker(Round& r);
  void PeerWorker(Round& r);
  void RunOne(Round& r, std::size_t i, std::string* bytes, TaskError* error);
  void CallOnDone(Round& r);
  // After a round: no hook runs any more (the caller's state may go).
  void Close(Round& r);
  [[noreturn]] void ThrowTrouble(const std::string& trouble);

  MPI_Comm comm_;
  const int rank_;
  const int size_;
  const int diag_fd_;
  double timeout_ = kDefaultTimeoutSeconds;

  mutable std::mutex mu_;
  std::condition_variable cv_main_;  // the main thread waits on it
  std::condition_variable cv_work_;  // peer workers wait for tasks
  std::condition_variable cv_comm_;  // wakes the communication thread
  std::deque<std::pair<int, std::string>> outbox_;
  bool quit_ = false;
  std::thread comm_thread_;

  // Liveness (root: of each peer; peer: [0] is the root).
  std::vector<Clock::time_point> last_seen_;
  std::vector<bool> lost_peer_;  // root: the peer stopped answering
  std::vector<bool> finished_;   // root: kFinished received
  std::map<int, std::string> left_;  // root: peer -> why its program ended (exit code, error)
  std::map<int, int> left_codes_;    // root: peer -> its exit code
  bool any_lost_ = false;
  std::string lost_message_;
  bool root_lost_ = false;                 // peer
  std::optional<int> root_finish_code_;    // peer: kFinish received
  bool cancel_forwarded_ = false;
  bool heartbeats_ = true;

  // The round in progress (null between rounds) and requests for rounds the
  // root has not started yet.
  std::shared_ptr<Round> round_;
  std::uint64_t round_counter_ = 0;
  std::vector<std::tuple<int, std::uint64_t, std::size_t>> early_requests_;
  std::map<std::uint64_t, std::string> early_round_all_;  // peer

  // AllGather: root: contributions by sequence; peer: the answers.
  std::uint64_t gather_counter_ = 0;
  std::map<std::uint64_t, std::vector<std::optional<std::string>>> contributions_;
  std::map<std::uint64_t, std::vector<std::string>> gathered_;

  std::mutex hook_mu_;  // RunSpec hooks are called under it
  std::atomic<int> busy_{0};  // the main thread is in Run, AllGather or Finish
  struct Busy {
    explicit Busy(MpiExecutor* e) : e_(e) {
      ++e_->busy_;
      e_->cv_comm_.notify_one();
    }
    ~Busy() { --e_->busy_; }
    MpiExecutor* e_;
  };
};

struct MpiExecutor::Round {
  std::uint64_t id = 0;
  std::vector<ExecutorTask>* tasks = nullptr;
  const RunSpec* spec = nullptr;
  std::vector<std::size_t> order;        // the distributed tasks, longest first
  std::deque<std::size_t> local;         // to run here: replicated tasks, then (peer) assigned ones
  std::size_t replicated_left = 0;       // root: replicated tasks not finished
  std::size_t next = 0;                  // root: next of `order` to hand out
  std::size_t outstanding = 0;           // root: handed out, no result yet
  std::vector<char> ran_here;             // written by the workers: bytes, not bits
  std::vector<bool> has_result;          // root
  std::vector<std::string> bytes;        // root: the results
  std::vector<TaskError> errors;         // root: every task's; peer: its own
  std::vector<std::exception_ptr> local_errors;
  std::atomic<bool> stop{false};
  bool failed = false;    // root: a task failed, no new task starts
  bool none_left = false;  // peer: the root hands out no more
  bool complete = false;   // peer: kRoundAll arrived
  bool aborting = false;
  bool closed = false;     // under hook_mu_: no hook is called any more
  std::string all;         // peer: kRoundAll's body
  std::size_t done = 0;    // root: finished, for on_done (under hook_mu_)
  bool StopAssigning() const {
    return failed || aborting || (spec->stop_on_cancel && CancellationRequested());
  }
};

class MpiExecutor::Context final : public TaskContext {
 public:
  Context(MpiExecutor* executor, Round* round) : executor_(executor), round_(round) {}
  void Emit(std::string record) override {
    if (executor_->rank_ == 0) {
      if (!round_->spec->on_record) return;
      bool keep = true;
      {
        std::lock_guard<std::mutex> hook(executor_->hook_mu_);
        if (!round_->closed) keep = round_->spec->on_record(record);
      }
      if (!keep) {
        std::lock_guard<std::mutex> lock(executor_->mu_);
        executor_->StopRound(*round_);
      }
      return;
    }
    std::lock_guard<std::mutex> lock(executor_->mu_);
    executor_->Send(0, Pack(Msg::kRecord, round_->id, record));
  }
  bool StopRequested() const override { return round_->stop.load(); }

 private:
  MpiExecutor* executor_;
  Round* round_;
};

// ---------------------------------------------------------------------------
// Queueing and the communication thread.

void MpiExecutor::Send(int dest, std::string bytes) {
  outbox_.emplace_back(dest, std::move(bytes));
  cv_comm_.notify_one();
}

void MpiExecutor::SendToPeers(const std::string& bytes) {
  for (int p = 1; p < size_; ++p) {
    if (!lost_peer_[static_cast<std::size_t>(p)]) Send(p, bytes);
  }
}

void MpiExecutor::StopRound(Round& r) {
  if (r.stop.exchange(true)) return;
  if (rank_ == 0) SendToPeers(Pack(Msg::kStop, r.id));
}

void MpiExecutor::MarkGone(int peer, const std::string& why, bool lost) {
  const std::size_t p = static_cast<std::size_t>(peer);
  if (rank_ == 0) {
    if (lost_peer_[p] || (!lost && left_.count(peer))) return;
    if (lost) {
      lost_peer_[p] = true;
      if (!any_lost_) lost_message_ = why;
      any_lost_ = true;
    } else {
      left_[peer] = why;
    }
  } else {
    if (root_lost_) return;
    root_lost_ = true;
    any_lost_ = true;
    lost_message_ = why;
  }
  cv_main_.notify_all();
  cv_work_.notify_all();
}

void MpiExecutor::StopCommThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  cv_comm_.notify_all();
  if (comm_thread_.joinable()) comm_thread_.join();
}

void MpiExecutor::CommLoop() {
  struct Pending {
    int dest;
    std::shared_ptr<std::string> bytes;
    MPI_Request request;
  };
  std::list<Pending> pending;
  Clock::time_point last_beat = Clock::now() - std::chrono::seconds(1);
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    // 1. Sends queued by the other threads.
    while (!outbox_.empty()) {
      auto [dest, bytes] = std::move(outbox_.front());
      outbox_.pop_front();
      const bool dest_gone = rank_ == 0 ? static_cast<bool>(lost_peer_[static_cast<std::size_t>(dest)]) : root_lost_;
      if (dest_gone) continue;
      Pending p{dest, std::make_shared<std::string>(std::move(bytes)), MPI_REQUEST_NULL};
      lock.unlock();
      const int rc = MPI_Isend(p.bytes->data(), static_cast<int>(p.bytes->size()), MPI_BYTE, dest, kTag, comm_,
                               &p.request);
      lock.lock();
      if (rc != MPI_SUCCESS) {
        MarkGone(dest, "rank " + std::to_string(dest) + " cannot be reached (MPI_Isend failed)", true);
        continue;
      }
      pending.push_back(std::move(p));
    }
    // 2. Completed sends.
    lock.unlock();
    std::vector<int> failed_dest;
    for (auto it = pending.begin(); it != pending.end();) {
      int done = 0;
      if (MPI_Test(&it->request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS) {
        failed_dest.push_back(it->dest);
        it = pending.erase(it);
      } else if (done) {
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    // 3. Everything that has arrived.
    std::vector<Message> inbox;
    std::vector<int> failed_source;
    for (;;) {
      int flag = 0;
      MPI_Status status;
      if (MPI_Iprobe(MPI_ANY_SOURCE, kTag, comm_, &flag, &status) != MPI_SUCCESS || !flag) break;
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      std::string bytes(static_cast<std::size_t>(count), '\0');
      if (MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, kTag, comm_, MPI_STATUS_IGNORE) !=
          MPI_SUCCESS) {
        failed_source.push_back(status.MPI_SOURCE);
        continue;
      }
      if (bytes.size() >= 9) inbox.push_back(Unpack(status.MPI_SOURCE, std::move(bytes)));
    }
    lock.lock();
    for (int d : failed_dest) MarkGone(d, "rank " + std::to_string(d) + " cannot be reached (send failed)", true);
    for (int s : failed_source) MarkGone(s, "rank " + std::to_string(s) + " cannot be reached (receive failed)", true);
    for (Message& m : inbox) Handle(m, lock);

    // 4. Ctrl-C here: every rank.
    if (CancellationRequested() && !cancel_forwarded_) {
      cancel_forwarded_ = true;
      if (rank_ == 0) SendToPeers(Pack(Msg::kCancel, 0));
      else Send(0, Pack(Msg::kCancel, 0));
      // A rank that just heard of it answers within a heartbeat: count from now.
      for (auto& t : last_seen_) t = std::max(t, Clock::now() - std::chrono::milliseconds(400));
    }
    // 5. Heartbeats and the watch for lost ranks.
    if (heartbeats_ && SecondsSince(last_beat) >= kHeartbeatSeconds) {
      last_beat = Clock::now();
      if (rank_ == 0) SendToPeers(Pack(Msg::kHeartbeat, 0));
      else Send(0, Pack(Msg::kHeartbeat, 0));
    }
    const double limit = CancellationRequested() ? kCancelQuietSeconds : timeout_;
    if (rank_ == 0) {
      for (int p = 1; p < size_; ++p) {
        const std::size_t q = static_cast<std::size_t>(p);
        if (lost_peer_[q] || finished_[q]) continue;
        const double silent = SecondsSince(last_seen_[q]);
        if (silent > limit) {
          char seconds[32];
          std::snprintf(seconds, sizeof seconds, "%.1f", silent);
          MarkGone(p, "rank " + std::to_string(p) + " stopped answering (nothing from it for " + seconds + " s)",
                   true);
        }
      }
    } else if (!root_lost_ && !root_finish_code_ && SecondsSince(last_seen_[0]) > limit) {
      MarkGone(0, "rank 0 stopped answering", true);
    }

    if (quit_ && outbox_.empty()) {
      // Let the last sends (kFinish / kFinished) complete, briefly.
      const Clock::time_point t0 = Clock::now();
      lock.unlock();
      while (!pending.empty() && SecondsSince(t0) < 5.0) {
        for (auto it = pending.begin(); it != pending.end();) {
          int done = 0;
          if (MPI_Test(&it->request, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS || done) it = pending.erase(it);
          else ++it;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      for (Pending& p : pending) MPI_Request_free(&p.request);
      return;
    }
    // Every millisecond while the main thread waits in a round, a gather or
    // the end; between them (the serial parts of the program), every 5 ms.
    cv_comm_.wait_for(lock, std::chrono::milliseconds(busy_.load() > 0 ? 1 : 5));
  }
}

void MpiExecutor::Handle(Message& m, std::unique_lock<std::mutex>& lock) {
  const std::size_t src = static_cast<std::size_t>(m.source);
  last_seen_[rank_ == 0 ? src : 0] = Clock::now();
  ByteCodec in(m.body);
  switch (m.type) {
    case Msg::kHeartbeat:
      return;
    case Msg::kCancel:
      RequestCancellation();
      return;
    case Msg::kRequest: {
      std::uint64_t count = 0;
      Code(in, count);
      ServeRequest(m.source, m.id, static_cast<std::size_t>(count));
      return;
    }
    case Msg::kResult: {
      std::uint64_t task = 0;
      bool ran = false;
      TaskError error;
      std::string bytes;
      CodeAll(in, task, ran, error, bytes);
      const std::shared_ptr<Round> r = round_;
      if (!r || r->id != m.id || task >= r->tasks->size()) return;
      const std::size_t i = static_cast<std::size_t>(task);
      r->has_result[i] = ran && error.kind == TaskError::Kind::kNone;
      r->bytes[i] = std::move(bytes);
      r->errors[i] = error;
      if (error.kind != TaskError::Kind::kNone) {
        r->failed = true;
        StopRound(*r);
      }
      if (ran) {
        lock.unlock();
        CallOnDone(*r);
        lock.lock();
      }
      // Only now may the round complete.
      --r->outstanding;
      cv_main_.notify_all();
      ServeRequest(m.source, m.id, 1);
      return;
    }
    case Msg::kRecord: {
      const std::shared_ptr<Round> r = round_;
      if (!r || r->id != m.id || !r->spec->on_record) return;
      lock.unlock();
      bool keep = true;
      {
        std::lock_guard<std::mutex> hook(hook_mu_);
        if (!r->closed) keep = r->spec->on_record(m.body);
      }
      lock.lock();
      if (!keep) StopRound(*r);
      return;
    }
    case Msg::kAssign: {
      // Only ever an answer to this round's requests.
      Round* r = round_.get();
      if (!r || r->id != m.id) return;
      std::vector<std::uint64_t> tasks;
      bool none_left = false, stop = false;
      CodeAll(in, tasks, none_left, stop);
      for (std::uint64_t t : tasks) r->local.push_back(static_cast<std::size_t>(t));
      r->none_left = r->none_left || none_left;
      if (stop) r->stop.store(true);
      cv_work_.notify_all();
      return;
    }
    case Msg::kStop: {
      if (round_ && round_->id == m.id) round_->stop.store(true);
      return;
    }
    case Msg::kRoundAll: {
      Round* r = round_.get();
      if (!r || r->id != m.id) {
        // The root finished a round this rank has not started (it had no
        // task for it): kept for when it does.
        if (m.id > (r ? r->id : round_counter_)) early_round_all_[m.id] = std::move(m.body);
        return;
      }
      r->all = std::move(m.body);
      r->complete = true;
      r->none_left = true;
      cv_work_.notify_all();
      cv_main_.notify_all();
      return;
    }
    case Msg::kGather: {
      auto& slots = contributions_[m.id];
      slots.resize(static_cast<std::size_t>(size_));
      slots[src] = std::move(m.body);
      cv_main_.notify_all();
      return;
    }
    case Msg::kGatherAll: {
      std::vector<std::string> all;
      Code(in, all);
      gathered_[m.id] = std::move(all);
      cv_main_.notify_all();
      return;
    }
    case Msg::kLeave: {
      int code = 0;
      std::string error;
      CodeAll(in, code, error);
      MarkGone(m.source,
               "rank " + std::to_string(m.source) + " ended its program (exit code " + std::to_string(code) +
                   (error.empty() ? "" : ": " + error) + ")",
               false);
      left_codes_[m.source] = code;
      return;
    }
    case Msg::kFinish: {
      int code = 0;
      Code(in, code);
      root_finish_code_ = code;
      if (round_) round_->stop.store(true);
      cv_main_.notify_all();
      cv_work_.notify_all();
      return;
    }
    case Msg::kFinished: {
      finished_[src] = true;
      cv_main_.notify_all();
      return;
    }
  }
}

void MpiExecutor::ServeRequest(int peer, std::uint64_t round, std::size_t count) {
  Round* r = round_.get();
  if (round > round_counter_ || (r && round > r->id)) {
    early_requests_.emplace_back(peer, round, count);  // a round the root has not started yet
    return;
  }
  // A finished round: its kRoundAll ended the peer's assignment.
  if (!r || round < r->id) return;
  std::vector<std::uint64_t> given;
  while (given.size() < count && !r->StopAssigning() && r->next < r->order.size()) {
    given.push_back(r->order[r->next++]);
    ++r->outstanding;
  }
  const bool none_left = r->StopAssigning() || r->next >= r->order.size();
  if (given.empty() && !none_left) return;  // cannot happen: kept for clarity
  std::string body;
  ByteCodec c(&body);
  bool nl = none_left, stop = r->stop.load();
  CodeAll(c, given, nl, stop);
  Send(peer, Pack(Msg::kAssign, r->id, body));
}

std::string MpiExecutor::Trouble() const {
  if (rank_ != 0) {
    if (root_lost_) return lost_message_;
    return {};
  }
  if (any_lost_) return lost_message_;
  if (!left_.empty()) return left_.begin()->second;
  return {};
}

void MpiExecutor::ThrowTrouble(const std::string& trouble) {
  // A rank that left because it was interrupted (Ctrl-C between rounds):
  // the run is interrupted, as in one process.
  if (rank_ == 0 && !any_lost_ && CancellationRequested()) {
    for (const auto& [peer, code] : left_codes_) {
      if (code == 130 || code == 143) throw Cancelled();
    }
  }
  throw RankLost(trouble);
}

// ---------------------------------------------------------------------------
// Rounds.

void MpiExecutor::Close(Round& r) {
  std::lock_guard<std::mutex> hook(hook_mu_);
  r.closed = true;
}

void MpiExecutor::CallOnDone(Round& r) {
  std::lock_guard<std::mutex> hook(hook_mu_);
  if (r.closed) return;
  ++r.done;
  if (r.spec->on_done) r.spec->on_done(r.done, r.tasks->size());
}

void MpiExecutor::RunOne(Round& r, std::size_t i, std::string* bytes, TaskError* error) {
  ExecutorTask& task = (*r.tasks)[i];
  Context context(this, &r);
  t_in_task = true;
  try {
    task.run(context);
    if (task.result) {
      ByteCodec out(bytes);
      task.result(out);
    }
  } catch (...) {
    r.local_errors[i] = std::current_exception();
    *error = TaskError::From(r.local_errors[i]);
  }
  t_in_task = false;
  r.ran_here[i] = true;
}

void MpiExecutor::Run(std::vector<ExecutorTask>& tasks, const RunSpec& spec) {
  if (tasks.empty()) return;
  if (size_ == 1 || t_in_task) {
    // One rank, or a task that runs a task list of its own: this process's threads.
    ThreadPoolExecutor local;
    local.Run(tasks, spec);
    return;
  }
  Busy busy(this);
  if (rank_ == 0) RunRoot(tasks, spec);
  else RunPeer(tasks, spec);
}

void MpiExecutor::RootWorker(Round& r) {
  for (;;) {
    std::size_t i;
    bool replicated = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!r.local.empty()) {
        i = r.local.front();
        r.local.pop_front();
        replicated = true;
      } else if (!r.StopAssigning() && r.next < r.order.size()) {
        i = r.order[r.next++];
        ++r.outstanding;
      } else {
        return;
      }
    }
    std::string bytes;
    TaskError error;
    const bool skip = r.spec->stop_on_cancel && CancellationRequested();
    if (!skip) RunOne(r, i, &bytes, &error);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (replicated) {
        --r.replicated_left;
      } else {
        --r.outstanding;
        r.has_result[i] = !skip && error.kind == TaskError::Kind::kNone;
        r.bytes[i] = std::move(bytes);
      }
      r.errors[i] = error;
      if (error.kind != TaskError::Kind::kNone) {
        r.failed = true;
        StopRound(r);
      }
      cv_main_.notify_all();
    }
    if (!skip) CallOnDone(r);
  }
}

void MpiExecutor::RunRoot(std::vector<ExecutorTask>& tasks, const RunSpec& spec) {
  const std::size_t n = tasks.size();
  std::unique_lock<std::mutex> lock(mu_);
  if (const std::string t = Trouble(); !t.empty()) ThrowTrouble(t);
  round_ = std::make_shared<Round>();
  Round& r = *round_;
  r.id = ++round_counter_;
  r.tasks = &tasks;
  r.spec = &spec;
  for (std::size_t i : LongestFirst(tasks)) {
    if (tasks[i].result) r.order.push_back(i);
    else r.local.push_back(i);
  }
  r.replicated_left = r.local.size();
  r.ran_here.assign(n, 0);
  r.has_result.assign(n, false);
  r.bytes.assign(n, {});
  r.errors.assign(n, {});
  r.local_errors.assign(n, nullptr);
  // Requests that came before this round started.
  std::vector<std::tuple<int, std::uint64_t, std::size_t>> early;
  early.swap(early_requests_);
  for (const auto& [peer, id, count] : early) ServeRequest(peer, id, count);

  const std::size_t workers =
      std::min<std::size_t>(std::max<std::size_t>(n, 1), static_cast<std::size_t>(ResolveThreadCount(spec.threads)));
  lock.unlock();
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < workers; ++t) pool.emplace_back([this, &r] { RootWorker(r); });
  lock.lock();
  std::string trouble;
  cv_main_.wait(lock, [&] {
    trouble = Trouble();
    if (!trouble.empty()) return true;
    return r.replicated_left == 0 && r.outstanding == 0 && (r.StopAssigning() || r.next >= r.order.size());
  });
  if (!trouble.empty()) {
    r.aborting = true;
    StopRound(r);
  } else {
    // Every result to every rank.
    std::string body;
    ByteCodec c(&body);
    bool cancelled = spec.stop_on_cancel && CancellationRequested();
    bool stopped = r.stop.load();
    CodeAll(c, cancelled, stopped);
    for (std::size_t i = 0; i < n; ++i) {
      bool has = r.has_result[i];
      CodeAll(c, has, r.errors[i]);
      if (has) Code(c, r.bytes[i]);
    }
    SendToPeers(Pack(Msg::kRoundAll, r.id, body));
  }
  lock.unlock();
  for (std::thread& t : pool) t.join();
  lock.lock();
  const std::shared_ptr<Round> done = std::move(round_);
  lock.unlock();
  Close(*done);
  if (!trouble.empty()) ThrowTrouble(trouble);

  // The other ranks' results into this rank's places.
  for (std::size_t i = 0; i < n; ++i) {
    if (done->has_result[i] && !done->ran_here[i]) {
      ByteCodec in(done->bytes[i]);
      tasks[i].result(in);
    }
  }
  if (spec.stop_on_cancel) ThrowIfCancelled();
  for (std::size_t i = 0; i < n; ++i) {
    if (done->local_errors[i]) std::rethrow_exception(done->local_errors[i]);
    if (done->errors[i].kind != TaskError::Kind::kNone) done->errors[i].Throw();
  }
}

void MpiExecutor::PeerWorker(Round& r) {
  for (;;) {
    std::size_t i;
    bool replicated;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_work_.wait(lock, [&] { return !r.local.empty() || r.none_left || r.aborting || RootGone(); });
      if (r.local.empty() || r.aborting || RootGone()) return;
      i = r.local.front();
      r.local.pop_front();
      replicated = !(*r.tasks)[i].result;
    }
    std::string bytes;
    TaskError error;
    const bool skip = r.spec->stop_on_cancel && CancellationRequested();
    if (!skip) RunOne(r, i, &bytes, &error);
    std::lock_guard<std::mutex> lock(mu_);
    r.errors[i] = error;
    if (!replicated) {
      std::string body;
      ByteCodec c(&body);
      std::uint64_t task = i;
      bool ran = !skip;
      CodeAll(c, task, ran, error, bytes);
      Send(0, Pack(Msg::kResult, r.id, body));
    }
  }
}

void MpiExecutor::RunPeer(std::vector<ExecutorTask>& tasks, const RunSpec& spec) {
  const std::size_t n = tasks.size();
  std::unique_lock<std::mutex> lock(mu_);
  if (root_finish_code_) throw RootEnded(*root_finish_code_);
  if (root_lost_) throw RankLost(lost_message_);
  round_ = std::make_shared<Round>();
  Round& r = *round_;
  r.id = ++round_counter_;
  r.tasks = &tasks;
  r.spec = &spec;
  for (std::size_t i = 0; i < n; ++i) {
    if (!tasks[i].result) r.local.push_back(i);
  }
  r.ran_here.assign(n, 0);
  r.errors.assign(n, {});
  r.local_errors.assign(n, nullptr);
  const std::size_t workers = static_cast<std::size_t>(ResolveThreadCount(spec.threads));
  if (const auto early = early_round_all_.find(r.id); early != early_round_all_.end()) {
    // Already over: the root ran every task.
    r.all = std::move(early->second);
    early_round_all_.erase(early);
    r.complete = true;
    r.none_left = true;
  } else {
    std::string body;
    ByteCodec c(&body);
    std::uint64_t count = kTasksPerThread * workers;
    Code(c, count);
    Send(0, Pack(Msg::kRequest, r.id, body));
  }
  lock.unlock();
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < workers; ++t) pool.emplace_back([this, &r] { PeerWorker(r); });
  lock.lock();
  cv_main_.wait(lock, [&] { return r.complete || RootGone(); });
  const bool complete = r.complete;
  if (!complete) {
    r.aborting = true;
    r.stop.store(true);
  }
  cv_work_.notify_all();
  lock.unlock();
  for (std::thread& t : pool) t.join();
  lock.lock();
  const std::shared_ptr<Round> done = std::move(round_);
  const std::optional<int> finish = root_finish_code_;
  const std::string lost = lost_message_;
  lock.unlock();
  if (!complete) {
    if (finish) throw RootEnded(*finish);
    throw RankLost(lost);
  }

  ByteCodec in(done->all);
  bool cancelled = false, stopped = false;
  CodeAll(in, cancelled, stopped);
  std::vector<TaskError> errors(n);
  for (std::size_t i = 0; i < n; ++i) {
    bool has = false;
    CodeAll(in, has, errors[i]);
    if (!has) continue;
    std::string bytes;
    Code(in, bytes);
    if (!done->ran_here[i]) {
      ByteCodec result(bytes);
      tasks[i].result(result);
    }
  }
  if (cancelled) {
    RequestCancellation();
    throw Cancelled();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (done->local_errors[i]) std::rethrow_exception(done->local_errors[i]);
    if (errors[i].kind != TaskError::Kind::kNone) errors[i].Throw();
  }
}

std::vector<std::string> MpiExecutor::AllGather(std::string mine) {
  if (size_ == 1) return {std::move(mine)};
  if (t_in_task) throw std::logic_error("AllGather called from inside a task");
  Busy busy(this);
  std::unique_lock<std::mutex> lock(mu_);
  const std::uint64_t seq = ++gather_counter_;
  if (rank_ == 0) {
    auto& slots = contributions_[seq];
    slots.resize(static_cast<std::size_t>(size_));
    slots[0] = std::move(mine);
    std::string trouble;
    cv_main_.wait(lock, [&] {
      trouble = Trouble();
      if (!trouble.empty()) return true;
      const auto& s = contributions_[seq];
      return std::all_of(s.begin(), s.end(), [](const auto& v) { return v.has_value(); });
    });
    if (!trouble.empty()) {
      lock.unlock();
      ThrowTrouble(trouble);
    }
    std::vector<std::string> all;
    for (auto& v : contributions_[seq]) all.push_back(std::move(*v));
    contributions_.erase(seq);
    std::string body;
    ByteCodec c(&body);
    Code(c, all);
    SendToPeers(Pack(Msg::kGatherAll, seq, body));
    return all;
  }
  if (root_finish_code_) throw RootEnded(*root_finish_code_);
  Send(0, Pack(Msg::kGather, seq, mine));
  cv_main_.wait(lock, [&] { return gathered_.count(seq) || RootGone(); });
  if (!gathered_.count(seq)) {
    if (root_finish_code_) throw RootEnded(*root_finish_code_);
    throw RankLost(lost_message_);
  }
  std::vector<std::string> all = std::move(gathered_[seq]);
  gathered_.erase(seq);
  return all;
}

int MpiExecutor::Finish(int exit_code, const std::string& error) {
  if (size_ == 1) return exit_code;
  Busy busy(this);
  std::unique_lock<std::mutex> lock(mu_);
  int code = exit_code;
  if (rank_ == 0) {
    if (any_lost_) {
      code = 1;
      Note("rank 0 ends the run with exit code 1 (" + lost_message_ + ")");
    }
    std::string body;
    ByteCodec c(&body);
    Code(c, code);
    SendToPeers(Pack(Msg::kFinish, 0, body));
    // Every rank's last message (kFinished), so that nothing is in flight
    // when MPI is finalised; not from a lost one.
    cv_main_.wait_for(lock, std::chrono::duration<double>(kFinishWaitSeconds), [&] {
      for (int p = 1; p < size_; ++p) {
        const std::size_t q = static_cast<std::size_t>(p);
        if (!lost_peer_[q] && !finished_[q]) return false;
      }
      return true;
    });
    for (int p = 1; p < size_; ++p) {
      const std::size_t q = static_cast<std::size_t>(p);
      if (!finished_[q] && !lost_peer_[q]) {
        lost_peer_[q] = true;
        any_lost_ = true;
        if (lost_message_.empty()) lost_message_ = "rank " + std::to_string(p) + " did not end with the others";
      }
    }
    heartbeats_ = false;
  } else {
    if (!root_finish_code_) {
      std::string body;
      ByteCodec c(&body);
      std::string message = error;
      CodeAll(c, exit_code, message);
      Send(0, Pack(Msg::kLeave, 0, body));
      cv_main_.wait(lock, [&] { return root_finish_code_.has_value() || root_lost_; });
    }
    if (root_finish_code_) {
      code = *root_finish_code_;
      heartbeats_ = false;
      Send(0, Pack(Msg::kFinished, 0));
    } else {
      Note("rank " + std::to_string(rank_) + ": " + lost_message_);
      code = 1;
    }
  }
  lock.unlock();
  StopCommThread();
  return code;
}

// ---------------------------------------------------------------------------

class MpiSession final : public DistributedSession {
 public:
  MpiSession(MPI_Comm comm, int rank, int size, int diag_fd)
      : comm_(comm), rank_(rank), size_(size), diag_fd_(diag_fd),
        executor_(std::make_unique<MpiExecutor>(comm, rank, size, diag_fd)) {}
  ~MpiSession() override {
    if (!finished_) Finish(1, "ended without Finish");
  }
  int rank() const override { return rank_; }
  int ranks() const override { return size_; }
  TaskExecutor& executor() override { return *executor_; }
  void Note(const std::string& line) override { executor_->Note(line); }

  int Finish(int exit_code, const std::string& error) override {
    if (finished_) return exit_code;
    finished_ = true;
    const int code = executor_->Finish(exit_code, error);
    const bool lost = executor_->AnyLost();
    executor_.reset();
    std::fflush(stdout);
    std::fflush(stderr);
    if (lost) {
      // MPI_Finalize would wait for the lost rank: leave at once; the
      // launcher reports the lost rank and ends the job.
      _exit(code == 0 ? 1 : code);
    }
    MPI_Comm_free(&comm_);
    MPI_Finalize();
    return code;
  }

 private:
  MPI_Comm comm_;
  int rank_;
  int size_;
  int diag_fd_;
  std::unique_ptr<MpiExecutor> executor_;
  bool finished_ = false;
};

bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

}  // namespace

bool DistributedSession::Available() { return true; }

std::unique_ptr<DistributedSession> DistributedSession::Start(int* argc, char*** argv) {
  if (!LaunchedByMpi()) {
    // srun without an MPI plugin starts independent copies that would all
    // run the whole study: refuse.
    const char* tasks = std::getenv("SLURM_STEP_NUM_TASKS");
    if (tasks && std::atoi(tasks) > 1)
      throw std::runtime_error("srun started " + std::string(tasks) +
                               " tasks without MPI (no PMI in the environment): use srun --mpi=pmix, or mpirun");
    return nullptr;
  }
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  if (provided < MPI_THREAD_SERIALIZED)
    throw std::runtime_error("the MPI library does not support MPI_THREAD_SERIALIZED");
  MPI_Comm comm;
  MPI_Comm_dup(MPI_COMM_WORLD, &comm);
  MPI_Comm_set_errhandler(comm, MPI_ERRORS_RETURN);
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int diag_fd = STDERR_FILENO;
  if (rank != 0) {
    // Only rank 0 prints: the others' stdout and stderr go to /dev/null;
    // their own diagnostics (a lost rank 0) to a copy of stderr.
    diag_fd = dup(STDERR_FILENO);
    const int null_fd = open("/dev/null", O_WRONLY);
    if (null_fd >= 0) {
      dup2(null_fd, STDOUT_FILENO);
      dup2(null_fd, STDERR_FILENO);
      close(null_fd);
    }
  }
  return std::make_unique<MpiSession>(comm, rank, size, diag_fd);
}

}  // namespace cleggtune
