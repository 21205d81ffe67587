// Private: integrates the platform states [x, y, psi, u, omega] over one
// sample interval with a held input, for S plant variants in lockstep
// (BatchedPlantIntegrator; a standalone run is a batch of one, so this is
// the only plant integrator). SUNDIALS is called
// only behind this header (sim/sundials_solver.h and the plumbing it uses);
// no SUNDIALS type leaks out of it.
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
// but each have their own B (eq. 9), integrated as ONE SUNDIALS system of 5 S
// states: member m's [x, y, psi, u, omega] are state()[5 m .. 5 m + 4] (the
// standalone layout, member after member). Same method, rtol, atol and
// max_steps for every S; BDF's Newton matrix is block diagonal (one 5 x 5
// block per member, the model's analytic PlatformJacobian).
//
// The error norm is the largest of the members' own weighted RMS norms
// (max_m sqrt(sum_{i<5} (v_{5m+i} w_{5m+i})^2 / 5)), not the RMS over all 5 S
// values: a step is accepted only when every member's local error passes the
// test its standalone run would apply, so batching never loosens a member's
// accuracy (the plain RMS over S members would let one member's error be up
// to sqrt(S) times its tolerance).
//
// An inactive member has a zero derivative, hence a zero error estimate: it
// neither moves nor constrains the step of the others.
//
// The right-hand side is the model's (PlatformRhs, model/platform_rhs.h),
// with cos psi and sin psi from their values at the interval's start by the
// angle-addition formulas (within 2.2e-16). With S = 1 this is the
// standalone run's integrator; a member of a larger batch agrees with its
// standalone run within the tolerance (the batch's steps are shared).
class BatchedPlantIntegrator {
 public:
  static constexpr int kMemberSize = kPlatformSize;

  // `B` has one entry per member (S = B.size() >= 1); z0 holds 5 S values.
  // Throws std::runtime_error naming the SUNDIALS call if set-up fails, and
  // std::invalid_argument if a member's parameters are invalid.
  BatchedPlantIntegrator(const ManipulatorParameters& shared,
                         const std::vector<std::array<double, 6>>& B,
                         const IntegratorOptions& options, double t0, const double* z0);
  ~BatchedPlantIntegrator();
  BatchedPlantIntegrator(const BatchedPlantIntegrator&) = delete;
  BatchedPlantIntegrator& operator=(const BatchedPlantIntegrator&) = delete;

  int size() const;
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

  // Integrates every member from t0 to t1 under its held input, as one
  // fresh initial-value problem (the input jumps at every sample, so each interval restarts the
  // method). Returns false
  // with a message on failure; state() is then unspecified.
  bool Advance(double t0, double t1, std::string* error);

  IntegratorStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cleggtune
