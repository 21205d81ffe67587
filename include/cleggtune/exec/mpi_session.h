// The life of a distributed run, for main() (docs/distributed.md).
//
// When cleggtune is started by an MPI launcher (mpirun / mpiexec / srun) in
// a build with MPI, Start initialises MPI and returns a session whose
// executor (exec/task_executor.h) spreads the rounds of `tune` and the
// task list of `reproduce` over the ranks. Every rank runs the same
// command; only rank 0 writes files and prints (the other ranks' stdout
// and stderr go to /dev/null). Without a launcher, or in a build without
// MPI, Start returns null and cleggtune is the single-process program.
//
// Ending: every rank calls Finish with its exit code; the ranks agree on
// rank 0's (the launcher reports it) and MPI is finalised. A rank that
// stops answering (killed, its node lost) is noticed by the others: rank 0
// ends with exit code 1 after keeping what is on disk.
#pragma once

#include <memory>
#include <string>

#include "cleggtune/exec/task_executor.h"

namespace cleggtune {

class DistributedSession {
 public:
  // Whether this build has MPI (CMake found MPI::MPI_CXX).
  static bool Available();
  // Null when not launched by an MPI launcher or without MPI. Throws
  // std::runtime_error when MPI cannot be started.
  static std::unique_ptr<DistributedSession> Start(int* argc, char*** argv);

  virtual ~DistributedSession() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  virtual TaskExecutor& executor() = 0;
  // Ends the run on this rank: `exit_code` and, for an error, its message
  // (which a rank other than 0 sends to rank 0, its own stderr being
  // closed). Returns the code this process should exit with: rank 0's, or
  // 1 when a rank was lost. Call once, last.
  virtual int Finish(int exit_code, const std::string& error) = 0;
  // A line on this rank's own stderr (also on ranks whose stderr is closed).
  virtual void Note(const std::string& line) = 0;
};

}  // namespace cleggtune
