// Private (sim/): the SUNDIALS plumbing the plant integrators share: flag
// checks that throw with the call's name, the SUNDIALS 6 error handler that
// captures instead of printing, and RAII owners of every SUNDIALS object.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>

namespace cleggtune::sundials {

static_assert(sizeof(sunrealtype) == sizeof(double), "cleggtune needs SUNDIALS built with double");

// Throws std::runtime_error "<call> failed with flag <flag>" for a negative flag.
void Check(int flag, const char* call);

// p, or throws std::runtime_error "<call> returned NULL".
template <typename T>
T* CheckPtr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string(call) + " returned NULL");
  return p;
}

#if SUNDIALS_VERSION_MAJOR < 7
// SUNDIALS 6 prints errors to stderr by default; the library never prints,
// so capture the message (user_data: the std::string to write) for the run's
// status instead.
void CaptureError(int code, const char* module, const char* function, char* msg, void* user_data);
#endif

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct NonlinSolDeleter {
  void operator()(_generic_SUNNonlinearSolver* s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;
using MatrixPtr = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter>;
using NonlinSolPtr = std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

}  // namespace cleggtune::sundials
