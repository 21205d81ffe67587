// Private: integrates the platform states [x, y, psi, u, omega] over one
// sample interval with a held input, for S plant variants in lockstep
// (BatchedPlantIntegrator; a standalone run is a batch of one, so this is
// the only plant integrator). `erk` is the in-house Dormand-Prince 5(4)
// stepper with a step size per member; `adams` and `bdf` are SUNDIALS'
// CVODE, called only behind this header (sim/sundials_solver.h and the
// plumbing it uses); no SUNDIALS type leaks out of it.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/model/platform_rhs.h"
#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

// S platforms that share the geometry, the platform mode and kv of `shared`
// but each have their own B (eq. 9): member m's [x, y, psi, u, omega] are
// state()[5 m .. 5 m + 4] (the standalone layout, member after member). Same
// method, rtol, atol and max_steps for every member.
//
// `erk` (per_member_steps()): an embedded Dormand-Prince 5(4) pair (DOPRI5,
// FSAL, 5th-order solution, 4th-order error estimate) where EACH member has
// its own step size, error norm (the weighted RMS of its own 5 components,
// weights 1 / (atol + rtol max(|y_old|, |y_new|))), accept / reject decisions
// and PI controller (Hairer's: safety 0.9, facmin 0.2, facmax 10, beta
// 0.04), its own span [a, b] (SetSpan) and its own failure: a member's
// trajectory, counters and failure depend on its own state, input and
// options only, bit for bit, whoever its batch-mates are. The first step of
// a member's first span is Hairer's initial-step estimate, of every later
// span the controller's last proposal (capped at the span); the last step
// of a span lands on b exactly; max_steps bounds the steps tried per span.
//
// `adams`, `bdf`: ONE SUNDIALS system of 5 S states, shared steps (every
// active member must have the same span). The error norm is the largest of
// the members' own weighted RMS norms (max_m sqrt(sum_{i<5} (v_{5m+i}
// w_{5m+i})^2 / 5)), not the RMS over all 5 S values: a step is accepted only
// when every member's local error passes the test its standalone run would
// apply. BDF's Newton matrix is block diagonal (one 5 x 5 block per member,
// the model's analytic PlatformJacobian). An inactive member has a zero
// derivative, hence a zero error estimate: it neither moves nor constrains
// the step of the others; a member of a larger batch agrees with its
// standalone run within the tolerance (the batch's steps are shared).
//
// The right-hand side is the model's (PlatformRhs, model/platform_rhs.h),
// with cos psi and sin psi from their values at the span's start by the
// angle-addition formulas (within 2.2e-16).
class BatchedPlantIntegrator {
 public:
  static constexpr int kMemberSize = kPlatformSize;

  // `B` has one entry per member (S = B.size() >= 1); z0 holds 5 S values.
  // Throws std::runtime_error naming the SUNDIALS call if set-up fails, and
  // std::invalid_argument if a member's parameters (or `erk`'s options) are
  // invalid.
  BatchedPlantIntegrator(const ManipulatorParameters& shared,
                         const std::vector<std::array<double, 6>>& B,
                         const IntegratorOptions& options, double t0, const double* z0);
  ~BatchedPlantIntegrator();
  BatchedPlantIntegrator(const BatchedPlantIntegrator&) = delete;
  BatchedPlantIntegrator& operator=(const BatchedPlantIntegrator&) = delete;

  int size() const;
  // True for `erk`: every member steps on its own (see above).
  bool per_member_steps() const;
  // The 5 S platform states, member after member; read and written in place.
  double* state();
  const double* state() const;
  // The held input of member m for the next Advance (only U[0], U[1] enter the
  // platform's derivative).
  void SetInput(int member, const Input& U);
  // An inactive member's derivative is zero. A non-finite state of a member
  // made inactive is replaced by zeros so that the error weights stay finite.
  void SetActive(int member, bool active);
  bool active(int member) const;

  // Member m's next span [a, b] (a == b: it does not move).
  void SetSpan(int member, double a, double b);
  // Integrates every active member over its span under its held input, as
  // one fresh initial-value problem (the input jumps at every sample, so each
  // span restarts the method). Returns false with a message (naming the
  // first failed member when S > 1) if a member failed; with `erk` only the
  // members with failed(m) did (their state is unspecified, the others
  // finished their spans), with CVODE the whole batch did (state()
  // unspecified). Throws std::logic_error if CVODE members' spans differ.
  bool AdvanceSpans(std::string* error);
  // Every member's span [t0, t1], then AdvanceSpans.
  bool Advance(double t0, double t1, std::string* error);
  // After AdvanceSpans: did member m fail, and why (its own words, no member
  // index). CVODE: true for every member when the batch failed.
  bool failed(int member) const;
  std::string failure(int member) const;

  // The counters over the whole run: summed over the members (`erk`), the
  // shared system's (CVODE).
  IntegratorStats stats() const;
  // Member m's own counters (`erk`); CVODE: the shared system's.
  IntegratorStats stats(int member) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cleggtune
