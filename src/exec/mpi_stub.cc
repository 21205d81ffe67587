// DistributedSession in a build without MPI (CMake did not find
// MPI::MPI_CXX): cleggtune is the single-process program.
#include "cleggtune/exec/mpi_session.h"

#include <cstdlib>
#include <stdexcept>

namespace cleggtune {

bool DistributedSession::Available() { return false; }

std::unique_ptr<DistributedSession> DistributedSession::Start(int*, char***) {
  // Several copies started by a launcher would each run the whole study.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    const char* n = std::getenv(v);
    if (n && std::atoi(n) > 1)
      throw std::runtime_error(std::string("started as one of ") + n + " processes (" + v +
                               "), but this cleggtune was built without MPI: rebuild with libopenmpi-dev installed");
  }
  return nullptr;
}

}  // namespace cleggtune
