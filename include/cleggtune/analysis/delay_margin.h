// The delay margin of a controller on a plant (docs/failure.md, "Delay
// margin"): how much input latency, beyond the plant's own
// plant.input_delay, the loop tolerates. Two readings:
//
//  - simulated: bisection on full closed-loop runs (sim/simulated_delay_margin.h,
//    where it lives so that a tuning recipe may constrain it): the largest
//    extra delay at which the run still tracks.
//
//  - linearised: the sampled loop's one-step map at the operating point of
//    the stability map (analysis/stability.h: at rest at the initial
//    configuration, the reference held), lifted with the commands in flight:
//    with d = m Ts + f the state is [q, I_all, I_reset, U_{k-1}, ...,
//    U_{k-m-1}] (14 + 5 (m + 1) values). The margin is the smallest extra
//    delay at which the spectral radius of the non-neutral modes reaches 1,
//    found by a scan in steps of scan_step Ts (the radius need not be
//    monotone in d) and a bisection of the first crossing to `tolerance`.
//    The commands' shift-register columns are known exactly; only the
//    columns of q, the integrals and the two commands that reach the plant
//    within the sample are finite differences, so one map costs 24 central
//    differences whatever m.
//
// A reset law has two frozen-decision readings (ResetMode): both are
// computed and the linearised margin is the smaller.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "cleggtune/analysis/stability.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/sim/scenario.h"
#include "cleggtune/sim/simulated_delay_margin.h"

namespace cleggtune {

struct DelayMarginOptions {
  double max_delay = 0.25;        // s: the bracket [0, max_delay] of extra delay
  double tolerance = 1e-3;        // s: the final bracket's width
  double max_error_bound = 0.2;   // m: the simulated runs' tracking criterion
  double scan_step = 0.5;         // in Ts: the linearised scan's step
  StabilityOptions stability;     // the linearisation (epsilon, tight integrator)
  bool IsValid(std::string* error) const;
  // The simulated reading's options (max_delay, tolerance, max_error_bound).
  SimulatedDelayMarginOptions Simulated() const;
};

struct LinearisedDelayMargin {
  ResetMode mode = ResetMode::kFlow;
  double margin = 0.0;         // s of extra delay
  bool stable_without = true;  // radius < 1 at the plant's own delay
  bool beyond_bracket = false;
  double radius_without = 0.0;  // the non-neutral spectral radius there
  int maps = 0;                 // linearisations computed
};

struct DelayMargin {
  double plant_delay = 0.0;  // s, plant.input_delay (the margins are beyond it)
  SimulatedDelayMargin simulated;
  // Empty for a law without a surface integral (no one-step map).
  std::optional<LinearisedDelayMargin> flow;
  std::optional<LinearisedDelayMargin> reset_every_sample;  // reset laws only
  std::string linearised_note;  // why there is no linearised reading
  // The smaller of the linearised readings; nullopt without one.
  std::optional<double> Linearised() const;
};

// The lifted one-step map's Jacobian at rest with a total input delay
// `delay` (s) and its size 14 + 5 (m + 1).
Eigen::MatrixXd LineariseDelayedOneStepMap(const Scenario& scenario, const ControllerConfig& controller,
                                           ResetMode mode, double delay, const StabilityOptions& options = {});
// The largest |z| of the lifted map's eigenvalues not at z = 1.
double DelayedSpectralRadius(const Scenario& scenario, const ControllerConfig& controller, ResetMode mode,
                             double delay, const StabilityOptions& options = {});

// Throw std::invalid_argument for invalid options or an invalid controller.
SimulatedDelayMargin ComputeSimulatedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                 const DelayMarginOptions& options = {});
LinearisedDelayMargin ComputeLinearisedDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                                                   ResetMode mode, const DelayMarginOptions& options = {});
// Both readings (the reset mode only for a law with K_Cl > 0).
DelayMargin ComputeDelayMargin(const Scenario& scenario, const ControllerConfig& controller,
                               const DelayMarginOptions& options = {});

}  // namespace cleggtune
