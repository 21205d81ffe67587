#include "sim/sundials_solver.h"

#include <algorithm>
#include <stdexcept>
#include <sstream>

#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "cleggtune/model/platform_rhs.h"
#include "sim/block_linear_solver.h"
#include "sim/member_vector_ops.h"

namespace cleggtune::sundials {

void SetUp(Solver& m, const IntegratorOptions& options, double t0, double* data, sunindextype n,
           CVRhsFn rhs, void* user_data, std::string* error, CVLsJacFn block_jacobian) {
  m.options = options;
  m.error = error;
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  Check(SUNContext_Create(SUN_COMM_NULL, &ctx), "SUNContext_Create");
#else
  Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
#endif
  m.ctx.reset(ctx);
  // The N_Vector wraps the caller's own array: no copies in or out per sample.
  m.y.reset(CheckPtr(N_VMake_Serial(n, data, ctx), "N_VMake_Serial"));
  // Fused vector operations: one N_VLinearCombination instead of a chain of
  // N_VLinearSum calls per stage. With 5-element vectors the per-call overhead
  // is what costs, so this is measurable (README, benchmark).
  Check(N_VEnableFusedOps_Serial(m.y.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
  // Every vector the integrator clones from y copies these operations.
  UseMemberVectorOps(m.y.get());

  if (options.method == IntegratorMethod::kErk) {
    throw std::invalid_argument("erk is the in-house Dormand-Prince stepper, not a SUNDIALS method");
  }
  {
    const int lmm = options.method == IntegratorMethod::kAdams ? CV_ADAMS : CV_BDF;
    m.cvode.reset(CheckPtr(CVodeCreate(lmm, ctx), "CVodeCreate"));
    void* mem = m.cvode.get();
#if SUNDIALS_VERSION_MAJOR < 7
    Check(CVodeSetErrHandlerFn(mem, CaptureError, error), "CVodeSetErrHandlerFn");
#endif
    Check(CVodeInit(mem, rhs, t0, m.y.get()), "CVodeInit");
    Check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
    Check(CVodeSetUserData(mem, user_data), "CVodeSetUserData");
    Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    if (options.method == IntegratorMethod::kAdams) {
      // Non-stiff plant (time constants ~0.25 s against 10 ms samples): a
      // fixed-point corrector needs no Jacobian or linear solve.
      m.NLS.reset(CheckPtr(SUNNonlinSol_FixedPoint(m.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
      Check(CVodeSetNonlinearSolver(mem, m.NLS.get()), "CVodeSetNonlinearSolver");
    } else {
      m.A.reset(CheckPtr(NewBlockMatrix(n / kPlatformSize, ctx), "NewBlockMatrix"));
      m.LS.reset(CheckPtr(NewBlockSolver(ctx), "NewBlockSolver"));
      Check(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(mem, block_jacobian), "CVodeSetJacFn");
    }
  }
}

// Integrates m.y (in place) from t0 to t1 as a fresh initial-value problem.
bool Advance(Solver& m, double t0, double t1, std::string* error) {
  m.error->clear();
  if (m.rhs_error) m.rhs_error->clear();
  sunrealtype t_reached = t0;
  int flag = 0;
  const char* call = "";
  // First-step guess from the previous interval, capped at the interval: it
  // saves the method's own initial-step estimation (extra RHS evaluations) at
  // every restart. Measured (README): CVODE with the previous interval's
  // *initial* step has 300x fewer error-test failures than with its final
  // step.
  const double h0 = m.last_step > 0 ? std::min(m.last_step, t1 - t0) : 0.0;
  {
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
      if (!m.error->empty()) os << ": " << *m.error;
      if (m.rhs_error && !m.rhs_error->empty()) os << " (" << *m.rhs_error << ")";
      *error = os.str();
    }
    return false;
  }
  long v = 0;
  {
    // CVodeReInit zeroes CVODE's counters: sum them over the intervals.
    void* mem = m.cvode.get();
    if (CVodeGetNumSteps(mem, &v) >= 0) m.total.steps += v;
    if (CVodeGetNumRhsEvals(mem, &v) >= 0) m.total.rhs_evals += v;
    if (CVodeGetNumErrTestFails(mem, &v) >= 0) m.total.error_test_failures += v;
  }
  return true;
}

}  // namespace cleggtune::sundials
