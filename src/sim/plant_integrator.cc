// SUNDIALS wrapper: CVODE (Adams with a fixed-point corrector, or BDF with
// Newton + dense direct solver) and ARKODE ERKStep (Dormand-Prince 5(4)).
// Every SUNDIALS return flag is checked and reported with the call's name.
#include "sim/plant_integrator.h"

#include <cmath>
#include <cstring>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace cleggtune {
namespace {

static_assert(sizeof(sunrealtype) == sizeof(double), "cleggtune needs SUNDIALS built with double");

struct RhsData {
  const MobileManipulator* model = nullptr;
  Input U = Input::Zero();
  std::string error;  // last SUNDIALS or callback message
};

// y' = f(t, y) for the platform states under the held input. C callback:
// never lets an exception escape; a non-finite state is an unrecoverable
// failure so the run is reported as diverged instead of looping.
int PlatformRhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<RhsData*>(user_data);
  try {
    const double* z = N_VGetArrayPointer(y);
    double* dz = N_VGetArrayPointer(ydot);
    for (int i = 0; i < PlantIntegrator::kSize; ++i) {
      if (!std::isfinite(z[i])) {
        data->error = "non-finite plant state";
        return -1;
      }
    }
    const Eigen::Matrix<double, 5, 1> d = data->model->PlatformDerivative(z, data->U);
    for (int i = 0; i < PlantIntegrator::kSize; ++i) dz[i] = d[i];
    return 0;
  } catch (const std::exception& e) {
    data->error = e.what();
    return -1;
  } catch (...) {
    data->error = "unknown exception in the right-hand side";
    return -1;
  }
}

#if SUNDIALS_VERSION_MAJOR < 7
// SUNDIALS 6 prints errors to stderr by default; the library never prints,
// so capture the message for the run's status instead.
void CaptureError(int /*code*/, const char* module, const char* function, char* msg,
                  void* user_data) {
  auto* data = static_cast<RhsData*>(user_data);
  data->error = std::string(module ? module : "") + "::" + (function ? function : "") + ": " +
                (msg ? msg : "");
}
#endif

void Check(int flag, const char* call) {
  if (flag < 0) {
    std::ostringstream os;
    os << call << " failed with flag " << flag;
    throw std::runtime_error(os.str());
  }
}

template <typename T>
T* CheckPtr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string(call) + " returned NULL");
  return p;
}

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
struct ErkDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

}  // namespace

struct PlantIntegrator::Impl {
  IntegratorOptions options;
  RhsData data;
  double z[kSize] = {0, 0, 0, 0, 0};
  double last_step = 0.0;  // last accepted step: the next interval's first guess
  IntegratorStats total;   // over the whole run
  // Declaration order is destruction order reversed: the context outlives
  // every object created in it.
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> A;
  std::unique_ptr<_generic_SUNLinearSolver, LinSolDeleter> LS;
  std::unique_ptr<_generic_SUNNonlinearSolver, NonlinSolDeleter> NLS;
  std::unique_ptr<void, CvodeDeleter> cvode;
  std::unique_ptr<void, ErkDeleter> erk;
};

PlantIntegrator::PlantIntegrator(const MobileManipulator& model, const IntegratorOptions& options,
                                 double t0, const double* z0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  m.data.model = &model;
  std::memcpy(m.z, z0, sizeof(m.z));

  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  Check(SUNContext_Create(SUN_COMM_NULL, &ctx), "SUNContext_Create");
#else
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
#endif
  m.ctx.reset(ctx);
  // The N_Vector wraps impl's own array: no copies in or out per sample.
  m.y.reset(CheckPtr(N_VMake_Serial(kSize, m.z, ctx), "N_VMake_Serial"));
  // Fused vector operations: one N_VLinearCombination instead of a chain of
  // N_VLinearSum calls per stage. With 5-element vectors the per-call overhead
  // is what costs, so this is measurable (README, benchmark).
  Check(N_VEnableFusedOps_Serial(m.y.get(), SUNTRUE), "N_VEnableFusedOps_Serial");

  if (options.method == IntegratorMethod::kErk) {
    m.erk.reset(CheckPtr(ERKStepCreate(PlatformRhs, t0, m.y.get(), ctx), "ERKStepCreate"));
    void* mem = m.erk.get();
    Check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    Check(ERKStepSStolerances(mem, options.rtol, options.atol), "ERKStepSStolerances");
    Check(ERKStepSetUserData(mem, &m.data), "ERKStepSetUserData");
    Check(ERKStepSetMaxNumSteps(mem, options.max_steps), "ERKStepSetMaxNumSteps");
#if SUNDIALS_VERSION_MAJOR < 7
    Check(ERKStepSetErrHandlerFn(mem, CaptureError, &m.data), "ERKStepSetErrHandlerFn");
#endif
  } else {
    const int lmm = options.method == IntegratorMethod::kAdams ? CV_ADAMS : CV_BDF;
    m.cvode.reset(CheckPtr(CVodeCreate(lmm, ctx), "CVodeCreate"));
    void* mem = m.cvode.get();
#if SUNDIALS_VERSION_MAJOR < 7
    Check(CVodeSetErrHandlerFn(mem, CaptureError, &m.data), "CVodeSetErrHandlerFn");
#endif
    Check(CVodeInit(mem, PlatformRhs, t0, m.y.get()), "CVodeInit");
    Check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    Check(CVodeSetUserData(mem, &m.data), "CVodeSetUserData");
    Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    if (options.method == IntegratorMethod::kAdams) {
      // Non-stiff plant (time constants ~0.25 s against 10 ms samples): a
      // fixed-point corrector needs no Jacobian or linear solve.
      m.NLS.reset(CheckPtr(SUNNonlinSol_FixedPoint(m.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
      Check(CVodeSetNonlinearSolver(mem, m.NLS.get()), "CVodeSetNonlinearSolver");
    } else {
      m.A.reset(CheckPtr(SUNDenseMatrix(kSize, kSize, ctx), "SUNDenseMatrix"));
      m.LS.reset(CheckPtr(SUNLinSol_Dense(m.y.get(), m.A.get(), ctx), "SUNLinSol_Dense"));
      Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
    }
  }
}

PlantIntegrator::~PlantIntegrator() = default;

bool PlantIntegrator::Advance(double t0, double t1, const Input& U, double* z, std::string* error) {
  Impl& m = *impl_;
  m.data.U = U;
  m.data.error.clear();
  std::memcpy(m.z, z, sizeof(m.z));
  sunrealtype t_reached = t0;
  int flag = 0;
  const char* call = "";
  // First-step guess from the previous interval, capped at the interval: it
  // saves the method's own initial-step estimation (extra RHS evaluations) at
  // every restart. Measured (README): ERK takes one step per 10 ms sample;
  // CVODE with the previous interval's *initial* step has 300x fewer
  // error-test failures than with its final step.
  const double h0 = m.last_step > 0 ? std::min(m.last_step, t1 - t0) : 0.0;
  if (m.erk) {
    void* mem = m.erk.get();
    // ERKStepReset restarts the one-step method at (t0, z) with the new input
    // (the FSAL stage is recomputed) and keeps the step-size history; a full
    // ERKStepReInit also re-validates the Butcher table at every sample.
    if ((flag = ERKStepReset(mem, t0, m.y.get())) < 0) call = "ERKStepReset";
    else if ((flag = ERKStepSetInitStep(mem, h0)) < 0) call = "ERKStepSetInitStep";
    else if ((flag = ERKStepSetStopTime(mem, t1)) < 0) call = "ERKStepSetStopTime";
    else if ((flag = ERKStepEvolve(mem, t1, m.y.get(), &t_reached, ARK_NORMAL)) < 0) call = "ERKStepEvolve";
    else {
      sunrealtype h = 0;
      if (ERKStepGetCurrentStep(mem, &h) >= 0) m.last_step = h;
    }
  } else {
    void* mem = m.cvode.get();
    if ((flag = CVodeReInit(mem, t0, m.y.get())) < 0) call = "CVodeReInit";
    else if ((flag = CVodeSetInitStep(mem, h0)) < 0) call = "CVodeSetInitStep";
    else if ((flag = CVodeSetStopTime(mem, t1)) < 0) call = "CVodeSetStopTime";
    else if ((flag = CVode(mem, t1, m.y.get(), &t_reached, CV_NORMAL)) < 0) call = "CVode";
    else {
      // A restart begins at order 1, so the step the previous interval
      // *started* with is the right guess, not the high-order step it ended with.
      sunrealtype h = 0;
      if (CVodeGetActualInitStep(mem, &h) >= 0) m.last_step = h;
    }
  }
  if (flag < 0) {
    if (error) {
      std::ostringstream os;
      os << call << " failed with flag " << flag << " at t = " << t_reached;
      if (!m.data.error.empty()) os << ": " << m.data.error;
      *error = os.str();
    }
    return false;
  }
  std::memcpy(z, m.z, sizeof(m.z));
  long v = 0;
  if (m.erk) {
    // A reset keeps ERKStep's counters: they are totals already.
    void* mem = m.erk.get();
    if (ERKStepGetNumSteps(mem, &v) >= 0) m.total.steps = v;
    if (ERKStepGetNumRhsEvals(mem, &v) >= 0) m.total.rhs_evals = v;
    if (ERKStepGetNumErrTestFails(mem, &v) >= 0) m.total.error_test_failures = v;
  } else {
    // CVodeReInit zeroes CVODE's counters: sum them over the intervals.
    void* mem = m.cvode.get();
    if (CVodeGetNumSteps(mem, &v) >= 0) m.total.steps += v;
    if (CVodeGetNumRhsEvals(mem, &v) >= 0) m.total.rhs_evals += v;
    if (CVodeGetNumErrTestFails(mem, &v) >= 0) m.total.error_test_failures += v;
  }
  return true;
}

IntegratorStats PlantIntegrator::stats() const { return impl_->total; }

}  // namespace cleggtune
