// Local stability of the sampled-data loop (issue 5): the one-step map
//   x_{k+1} = F(x_k),   x = [q (8), I_all (3), I_reset (3)]
// over one sample period Ts, linearised by central finite differences through
// the real closed-loop step (controller law + CVODE or erk interval), at rest
// at the initial configuration with the reference held still (e = 0, U = 0).
//
// The controller's memory enters U only through the sliding surface
//   s_k = e_k + lambda1 w_k,   w_k = (1 - K_Cl) I_all_k + K_Cl I_reset_k   (eq. 27)
// and, between resets, both integrals integrate the same error:
//   I_all_{k+1} = I_all_k + Ts e_k,   I_reset_{k+1} = I_reset_k + Ts e_k.
// The reset rule (a sign change of the moving-average-filtered error
// derivative) is a discrete decision, not differentiable; the filter's own
// state is a finite shift register of past derivatives (a nilpotent block,
// eigenvalues 0) that reaches U only through that decision. So the map is
// linearised with the decision frozen, in one of two modes:
//   kFlow:            no reset fires (the loop between resets);
//   kResetEverySample: every axis resets at every sample, I_reset = 0
//                     (the limit of very frequent resets).
// The true loop switches between the two; stability of both is evidence, not
// a proof, for the switched system.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/common/grid.h"
#include "cleggtune/exec/task_list.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

inline constexpr int kMapSize = kStateSize + 2 * kTaskSize;  // 14
using MapMatrix = Eigen::Matrix<double, kMapSize, kMapSize>;
using MapVector = Eigen::Matrix<double, kMapSize, 1>;

// "x", "y", "psi", "u", "omega", "theta1".."theta3", "I_all_x".."I_all_z",
// "I_reset_x".."I_reset_z".
const std::array<std::string, kMapSize>& MapStateNames();

enum class ResetMode { kFlow, kResetEverySample };
const char* ToString(ResetMode mode);  // "flow" | "reset_every_sample"

struct StabilityOptions {
  // Central-difference step for state j: epsilon * max(1, |x_j|).
  double epsilon = 1e-6;
  // The interval integration for the linearisation only: tight, because the
  // finite-difference noise is about tolerance / epsilon.
  IntegratorOptions integrator{IntegratorMethod::kErk, 1e-12, 1e-14, 100000};
  // |z - 1| below this: a neutral direction (a family of equilibria or an
  // integral the law does not use); ||z| - 1| below this: on the unit circle.
  double neutral_tolerance = 1e-6;
  bool IsValid(std::string* error) const;
};

// One evaluation of the one-step map F (no linearisation): the real loop step
// from state x at rest (reference held at its start, no disturbance, no
// noise). Throws std::runtime_error when the step fails.
MapVector OneStepMap(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                     const MapVector& x, const IntegratorOptions& integrator);

// dF/dx at the rest point x = [q0, 0, 0] by central differences.
MapMatrix LineariseOneStepMap(const Scenario& scenario, const ControllerConfig& controller,
                              ResetMode mode, const StabilityOptions& options = {});

enum class StabilityVerdict {
  kStable,    // every eigenvalue strictly inside the unit circle
  kMarginal,  // none outside; those on it are semisimple (bounded, not decaying)
  kUnstable,  // some eigenvalue outside (or a Jordan block on the circle)
};
const char* ToString(StabilityVerdict verdict);  // "stable" | "marginal" | "unstable"

struct StabilityMode {
  std::complex<double> eigenvalue{0.0, 0.0};
  double modulus = 0.0;
  double frequency_hz = 0.0;    // |arg z| / (2 pi Ts)
  double growth_per_s = 0.0;    // ln|z| / Ts (< 0 decays)
  // The states carrying the mode: |v_i| / max |v| >= 0.25, largest first
  // (states in their own units: m, rad, m/s, rad/s, m s).
  std::vector<std::pair<std::string, double>> states;
  std::string Describe() const;  // "z = 0.72 (|z| 0.72, 0 Hz) in x, theta1"
};

struct StabilityResult {
  ResetMode mode = ResetMode::kFlow;
  double sample_time = 0.0;
  std::vector<std::complex<double>> eigenvalues;  // sorted by modulus, largest first
  double spectral_radius = 0.0;        // over all eigenvalues
  double radius_excluding_neutral = 0.0;  // over those not at z = 1
  int neutral_count = 0;               // eigenvalues at z = 1 (algebraic)
  int neutral_plant_directions = 0;    // of those: moving the plant along them keeps e = 0
  int neutral_integral_directions = 0; // of those: integrals only (not used by the law)
  bool neutral_semisimple = true;      // as many eigenvectors as eigenvalues at z = 1
  StabilityVerdict verdict = StabilityVerdict::kStable;
  // radius_excluding_neutral < 1: every non-neutral mode decays (what a user
  // means by "these gains are locally stable").
  bool decays_except_neutral = true;
  StabilityMode dominant;  // the largest non-neutral eigenvalue
  MapMatrix A;
};

StabilityResult AnalyseOneStepMap(const MapMatrix& A, double sample_time, ResetMode mode,
                                  const StabilityOptions& options = {});

// LineariseOneStepMap + AnalyseOneStepMap.
StabilityResult AnalyseLocalStability(const Scenario& scenario, const ControllerConfig& controller,
                                      ResetMode mode, const StabilityOptions& options = {});

struct GridAxis {
  double min = 1.0;
  double max = 100.0;
  int points = 21;
  bool log = true;  // logarithmic spacing
  std::vector<double> Values() const;
  bool IsValid(std::string* error) const;
};

// Stability over (lambda1, kD) for a fixed delta (and K_Cl in the reset mode).
struct StabilityMap {
  ResetMode mode = ResetMode::kFlow;
  double delta = 0.0;
  double k_cl = 0.0;
  // Rows: lambda1 (1/s), columns: kD (m/s).
  Grid2D<double> radius;  // radius_excluding_neutral
  Grid2D<StabilityVerdict> verdict;

  const std::vector<double>& lambda1() const { return radius.row_values(); }
  const std::vector<double>& k_d() const { return radius.col_values(); }
  // The share of the grid where every non-neutral mode decays (radius < 1);
  // 0 for an empty grid.
  double StableShare() const;
};

// `controller` supplies delta, K_Cl, the filter window and the pseudoinverse
// settings; its lambda1 and kD are replaced by the grid's. AddStabilityMap
// puts one linearisation per grid point on `tasks` (phase "stability map";
// *map must stay where it is until the list has run); ComputeStabilityMap
// runs them at once and calls `done` with the number of points finished.
void AddStabilityMap(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                     const GridAxis& lambda1, const GridAxis& k_d, const StabilityOptions& options,
                     StabilityMap* map, TaskList* tasks);
StabilityMap ComputeStabilityMap(const Scenario& scenario, const ControllerConfig& controller,
                                 ResetMode mode, const GridAxis& lambda1, const GridAxis& k_d,
                                 const StabilityOptions& options, int threads,
                                 const std::function<void(std::size_t)>& done = {});

}  // namespace cleggtune
