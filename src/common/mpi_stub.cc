// DistributedSession in a build without MPI (CMake did not find
// MPI::MPI_CXX): cleggtune is the single-process program.
#include "cleggtune/common/mpi_session.h"

namespace cleggtune {

bool DistributedSession::Available() { return false; }

std::unique_ptr<DistributedSession> DistributedSession::Start(int*, char***) { return nullptr; }

}  // namespace cleggtune
