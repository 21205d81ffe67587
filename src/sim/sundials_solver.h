// Private (sim/): the batched plant integrator's SUNDIALS set-up for `adams`
// and `bdf` (a standalone run is a batch of one; `erk` is the in-house
// stepper of plant_integrator.cc): the SUNDIALS objects over one N_Vector that
// wraps the caller's array (CVODE Adams with a fixed-point corrector, CVODE
// BDF with Newton and a direct solver), the first-step guess
// carried from interval to interval, and the run's counters. Every SUNDIALS
// return flag is checked and reported with the call's name.
#pragma once

#include <string>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>

#include "cleggtune/sim/closed_loop.h"
#include "sim/sundials_plumbing.h"

namespace cleggtune::sundials {

struct Solver {
  IntegratorOptions options;
  std::string* error = nullptr;  // where the callbacks put their messages
  // Optional: the right-hand side's own message, kept apart from `error`
  // (which SUNDIALS' error handler overwrites) and appended to a failure.
  std::string* rhs_error = nullptr;
  double last_step = 0.0;  // last accepted step: the next interval's first guess
  IntegratorStats total;   // over the whole run
  // Declaration order is destruction order reversed: the context outlives
  // every object created in it.
  ContextPtr ctx;
  VectorPtr y;
  MatrixPtr A;
  LinSolPtr LS;
  NonlinSolPtr NLS;
  CvodePtr cvode;
};

// Creates the CVODE method of `options` (adams or bdf; erk throws
// std::invalid_argument) over the n values at `data` (which the
// N_Vector wraps: the caller's array, read and written in place) with the
// right-hand side `rhs(t, y, ydot, user_data)`; callbacks and SUNDIALS 6's
// handler write their messages to *error. The n values are members of
// kPlatformSize values: the member-max norm and vector operations
// (member_vector_ops.h), and for BDF the block-diagonal matrix and solver
// (block_linear_solver.h) with the analytic Jacobian `block_jacobian`.
// Throws std::runtime_error naming the SUNDIALS call that failed.
void SetUp(Solver& m, const IntegratorOptions& options, double t0, double* data, sunindextype n,
           CVRhsFn rhs, void* user_data, std::string* error, CVLsJacFn block_jacobian);

// Integrates the wrapped array in place from t0 to t1 as a fresh
// initial-value problem. Returns false with a message (the call, its flag, t
// reached and the callbacks' messages) on failure.
bool Advance(Solver& m, double t0, double t1, std::string* error);

}  // namespace cleggtune::sundials
