// The sliding-mode family's law (paper eqs. 13-28, and the reset elements and
// super-twisting the paper names as future work), shared by the controller
// types of control/smc.h and control/super_twisting_smc.h:
//
//   U_C = J+ (hd_dot + lambda1 e)
//   s   = e + lambda1 ((1 - K_Cl) I_all + K_Cl R)        R: the reset element's state
//   U_D = J+ kD s / (||s|| + delta)                       (boundary layer), or
//   U_D = J+ w,  w = k1 sqrt|s| sat(s/delta) + v           (super-twisting, per axis)
//   U   = U_C + U_D
//
// K_Cl = 0 is plain SMC (eq. 26): its reset element still runs (the filtered
// error derivative is logged) but has weight exactly 0, so SMC+Clegg with
// K_Cl = 0 reproduces SMC bit for bit.
#pragma once

#include "cleggtune/control/controller.h"

namespace cleggtune {

enum class SwitchingTerm { kBoundaryLayer, kSuperTwisting };

struct SlidingModeLaw {
  double lambda1 = 28.0;
  double k_cl = 0.0;  // the effective reset proportion
  ResetElementParams reset;
  SwitchingTerm switching = SwitchingTerm::kBoundaryLayer;
  double k_d = 11.5;          // boundary layer
  double delta = 0.8;         // boundary layer and super-twisting
  SuperTwistingParams twisting;  // super-twisting (its delta is `delta`)
  double sigma_min = 1e-3;
  double damping = 1e-2;
};

// The family's memory between samples.
struct SlidingModeMemory : ControllerMemory {
  TaskVector integral_all = TaskVector::Zero();  // I_all_k = Ts sum_{j<k} e_j
  ResetElementState reset;      // I_reset / FORE state, filter and reset rule
  SuperTwistingState twisting;  // v of the super-twisting term
};

class SlidingModeController : public Controller {
 public:
  // Throws std::invalid_argument when the config is invalid or Ts <= 0.
  SlidingModeController(const ControllerConfig& config, const SlidingModeLaw& law, double sample_time);

  ControllerState MakeState() const override;
  void ResetState(ControllerState& state) const override;  // no allocation
  ControlOutput Step(ControllerState& state, const TaskVector& e, const TaskVector& hd_dot,
                     const TaskJacobian& J) const override;
  // I_all of the memory.
  TaskVector* SurfaceIntegral(ControllerState& state) const override;
  const SlidingModeLaw& law() const { return law_; }

 private:
  SlidingModeLaw law_;
  ResetElement reset_;
  SuperTwisting twisting_;
  bool reports_resets_;  // resets count for types with a K_Cl (they use the reset element)
};

// The keys the sliding-mode types share, each declared once.
ControllerKey Lambda1Key();
ControllerKey KdKey();
ControllerKey DeltaKey();
ControllerKey KclKey();
ControllerKey PoleKey();
ControllerKey GammaKey();
ControllerKey K1Key();
ControllerKey K2Key();
ControllerKey ResetFilterWindowKey();
ControllerKey ResetDwellKey();
ControllerKey ResetDeadbandKey();
ControllerKey SigmaMinKey();
ControllerKey DampingKey();

// Their default search bounds (ControllerTypeInfo::tunable), each declared
// once: lambda1 [1, 40] log, kD [0.1, 20] log, delta [0.05, 2] log, K_Cl
// [0, 1] linear, pole [0.05, 50] log plus pole = 0, gamma [-0.5, 1] linear;
// the reset rule's regularisation, opt-in: reset_dwell [0.02, 0.5] s log plus
// 0, reset_deadband [1e-4, 0.1] m/s log plus 0.
TunableGain Lambda1Bounds();
TunableGain KdBounds();
TunableGain DeltaBounds();
TunableGain KclBounds();
TunableGain PoleBounds();
TunableGain GammaBounds();
TunableGain ResetDwellBounds();
TunableGain ResetDeadbandBounds();

}  // namespace cleggtune
