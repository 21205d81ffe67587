#include "cleggtune/control/smc.h"

#include <memory>

#include "cleggtune/control/sliding_mode.h"

namespace cleggtune {
namespace {

// The three types are the sliding-mode law with the boundary layer. The
// reset element of smc and smc_clegg is the Clegg integrator (pole = 0,
// gamma = 0; for smc its weight K_Cl is 0); smc_reset takes its pole and
// gamma from the config, so smc_reset with pole = gamma = 0 builds exactly
// smc_clegg's law and reproduces it bit for bit.
std::unique_ptr<Controller> MakeBoundaryLayerLaw(const ControllerConfig& c, double ts, double pole, double gamma) {
  SlidingModeLaw law;
  law.lambda1 = c.lambda1;
  law.k_cl = c.EffectiveKcl();
  law.reset = ResetElementParams{.pole = pole,
                                 .gamma = gamma,
                                 .window = c.reset_filter_window,
                                 .dwell = c.reset_dwell,
                                 .deadband = c.reset_deadband};
  law.switching = SwitchingTerm::kBoundaryLayer;
  law.k_d = c.k_d;
  law.delta = c.delta;
  law.sigma_min = c.sigma_min;
  law.damping = c.damping;
  return std::make_unique<SlidingModeController>(c, law, ts);
}

std::unique_ptr<Controller> MakeSmc(const ControllerConfig& c, double ts) {
  return MakeBoundaryLayerLaw(c, ts, 0.0, 0.0);
}

std::unique_ptr<Controller> MakeSmcReset(const ControllerConfig& c, double ts) {
  return MakeBoundaryLayerLaw(c, ts, c.pole, c.gamma);
}

}  // namespace

std::vector<ControllerTypeInfo> SmcTypes() {
  ControllerTypeInfo smc;
  smc.name = "smc";
  smc.doc = "sliding-mode control, eq. 26: s = e + lambda1 I_all, U_D = J+ kD s / (||s|| + delta)";
  smc.keys = {Lambda1Key(), KdKey(), DeltaKey(), ResetFilterWindowKey(), SigmaMinKey(), DampingKey()};
  smc.tunable = {Lambda1Bounds(), KdBounds(), DeltaBounds()};
  smc.make = MakeSmc;
  smc.baselines = {};  // the base law
  smc.resets = false;

  ControllerTypeInfo clegg;
  clegg.name = "smc_clegg";
  clegg.doc = "SMC+Clegg, eqs. 27-28: s = e + lambda1 ((1 - K_Cl) I_all + K_Cl I_reset), I_reset reset per axis";
  clegg.keys = {Lambda1Key(),      KdKey(),          DeltaKey(),  KclKey(),    ResetFilterWindowKey(),
                ResetDwellKey(),   ResetDeadbandKey(), SigmaMinKey(), DampingKey()};
  clegg.tunable = {Lambda1Bounds(), KdBounds(), DeltaBounds(), KclBounds(), ResetDwellBounds(), ResetDeadbandBounds()};
  clegg.make = MakeSmc;
  clegg.baselines = {"smc"};
  clegg.resets = true;

  ControllerTypeInfo reset;
  reset.name = "smc_reset";
  reset.doc = "SMC with a reset element: s = e + lambda1 ((1 - K_Cl) I_all + K_Cl R), R = 1/(s + pole) reset to "
              "gamma R; pole = gamma = 0 is smc_clegg";
  reset.keys = {Lambda1Key(), KdKey(),         DeltaKey(),         KclKey(),      PoleKey(),   GammaKey(),
                ResetFilterWindowKey(), ResetDwellKey(), ResetDeadbandKey(), SigmaMinKey(), DampingKey()};
  reset.tunable = {Lambda1Bounds(), KdBounds(),    DeltaBounds(),      KclBounds(),
                   PoleBounds(),    GammaBounds(), ResetDwellBounds(), ResetDeadbandBounds()};
  reset.make = MakeSmcReset;
  reset.baselines = {"smc", "smc_clegg"};  // the base law, then the Clegg integrator it generalises
  reset.resets = true;
  return {smc, clegg, reset};
}

}  // namespace cleggtune
