#include "cleggtune/control/smc.h"

#include <memory>

#include "cleggtune/control/sliding_mode.h"

namespace cleggtune {
namespace {

// Both types are the sliding-mode law with the boundary layer; smc_clegg's
// reset element is the Clegg integrator (pole = 0, gamma = 0).
std::unique_ptr<Controller> MakeSmc(const ControllerConfig& c, double ts) {
  SlidingModeLaw law;
  law.lambda1 = c.lambda1;
  law.k_cl = c.EffectiveKcl();
  law.reset = ResetElementParams{.pole = 0.0, .gamma = 0.0, .window = c.reset_filter_window};
  law.switching = SwitchingTerm::kBoundaryLayer;
  law.k_d = c.k_d;
  law.delta = c.delta;
  law.sigma_min = c.sigma_min;
  law.damping = c.damping;
  return std::make_unique<SlidingModeController>(c, law, ts);
}

// The default search space of the paper's gains.
TunableGain Lambda1Bounds() { return {"lambda1", 1.0, 40.0, true, false}; }
TunableGain KdBounds() { return {"kD", 0.1, 20.0, true, false}; }
TunableGain DeltaBounds() { return {"delta", 0.05, 2.0, true, false}; }
TunableGain KclBounds() { return {"K_Cl", 0.0, 1.0, false, false}; }

}  // namespace

std::vector<ControllerTypeInfo> SmcTypes() {
  ControllerTypeInfo smc;
  smc.name = "smc";
  smc.doc = "sliding-mode control, eq. 26: s = e + lambda1 I_all, U_D = J+ kD s / (||s|| + delta)";
  smc.keys = {Lambda1Key(), KdKey(), DeltaKey(), ResetFilterWindowKey(), SigmaMinKey(), DampingKey()};
  smc.tunable = {Lambda1Bounds(), KdBounds(), DeltaBounds()};
  smc.make = MakeSmc;

  ControllerTypeInfo clegg;
  clegg.name = "smc_clegg";
  clegg.doc = "SMC+Clegg, eqs. 27-28: s = e + lambda1 ((1 - K_Cl) I_all + K_Cl I_reset), I_reset reset per axis";
  clegg.keys = {Lambda1Key(), KdKey(), DeltaKey(), KclKey(), ResetFilterWindowKey(), SigmaMinKey(), DampingKey()};
  clegg.tunable = {Lambda1Bounds(), KdBounds(), DeltaBounds(), KclBounds()};
  clegg.make = MakeSmc;
  return {smc, clegg};
}

}  // namespace cleggtune
