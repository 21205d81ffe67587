#include "cleggtune/control/super_twisting_smc.h"

#include <memory>

#include "cleggtune/control/sliding_mode.h"

namespace cleggtune {
namespace {

// Both types are the sliding-mode law with the super-twisting term. sta's
// reset element is the Clegg integrator with weight K_Cl = 0 (its filtered
// error derivative is still logged); sta_reset's takes K_Cl, pole and gamma
// from the config. v is never reset.
std::unique_ptr<Controller> MakeSuperTwistingLaw(const ControllerConfig& c, double ts, double pole, double gamma) {
  SlidingModeLaw law;
  law.lambda1 = c.lambda1;
  law.k_cl = c.EffectiveKcl();
  law.reset = ResetElementParams{.pole = pole,
                                 .gamma = gamma,
                                 .window = c.reset_filter_window,
                                 .dwell = c.reset_dwell,
                                 .deadband = c.reset_deadband};
  law.switching = SwitchingTerm::kSuperTwisting;
  law.delta = c.delta;
  law.twisting = SuperTwistingParams{.k1 = c.k1, .k2 = c.k2, .delta = c.delta};
  law.sigma_min = c.sigma_min;
  law.damping = c.damping;
  return std::make_unique<SlidingModeController>(c, law, ts);
}

std::unique_ptr<Controller> MakeSta(const ControllerConfig& c, double ts) {
  return MakeSuperTwistingLaw(c, ts, 0.0, 0.0);
}

std::unique_ptr<Controller> MakeStaReset(const ControllerConfig& c, double ts) {
  return MakeSuperTwistingLaw(c, ts, c.pole, c.gamma);
}

// delta is the same config key as SMC's boundary layer (same member, same
// range), documented for what it does here.
ControllerKey StaDeltaKey() {
  ControllerKey key = DeltaKey();
  key.spec.Doc("half-width of the linear zone of sat(s / delta) in the super-twisting term");
  return key;
}

}  // namespace

// k1 sqrt(|s|) is a velocity (m/s): k1 in [0.01, 30] spans, for |s| from
// 1 mm to 0.1 m (sqrt 0.03 .. 0.3 m^1/2), commands from 0.3 mm/s to ~10 m/s.
// The top matches kD's 20 m/s; the bottom lets the term fade as far as SMC's
// does at kD = 0.1 (0.1 s / (|s| + delta) is a few mm/s at delta = 2), so
// that where a front wants almost no switching term the two laws are limited
// alike (with k1 >= 0.1 super-twisting's weakest term was ten times SMC's,
// and its knee sat on that bound). k2 is the rate (m/s^2) at which v learns a
// persistent offset: over [0.01, 30], from v moving at most 0.4 m/s in the
// whole 40-s run to 0.3 m/s per sample; plus k2 = 0 (zero band, as the
// pole's), the sqrt law without its integral term, which the tuner would
// otherwise approach only as k2 -> 0.01. The check gains (k1 1, k2 0.5) lie
// inside, away from the bounds in log units.
TunableGain K1Bounds() { return {"k1", 0.01, 30.0, true, false}; }
TunableGain K2Bounds() { return {"k2", 0.01, 30.0, true, true}; }

std::vector<ControllerTypeInfo> SuperTwistingTypes() {
  ControllerTypeInfo sta;
  sta.name = "sta";
  sta.doc = "super-twisting on SMC's surface: s = e + lambda1 I_all, U_D = J+ w, w = k1 sqrt|s| sat(s/delta) + v, "
            "v' = k2 sat(s/delta)";
  sta.keys = {Lambda1Key(), K1Key(), K2Key(), StaDeltaKey(), ResetFilterWindowKey(), SigmaMinKey(), DampingKey()};
  sta.tunable = {Lambda1Bounds(), K1Bounds(), K2Bounds(), DeltaBounds()};
  sta.make = MakeSta;
  sta.baselines = {"smc"};  // the other switching term on the same surface
  sta.resets = false;

  ControllerTypeInfo reset;
  reset.name = "sta_reset";
  reset.doc = "super-twisting on the reset surface of smc_reset (K_Cl, pole, gamma); v is never reset";
  reset.keys = {Lambda1Key(), K1Key(),    K2Key(),    StaDeltaKey(),          KclKey(),        PoleKey(),
                GammaKey(),   ResetFilterWindowKey(), ResetDwellKey(), ResetDeadbandKey(), SigmaMinKey(), DampingKey()};
  reset.tunable = {Lambda1Bounds(), K1Bounds(),    K2Bounds(),         DeltaBounds(),
                   KclBounds(),     PoleBounds(),  GammaBounds(),      ResetDwellBounds(), ResetDeadbandBounds()};
  reset.make = MakeStaReset;
  reset.baselines = {"sta"};
  reset.resets = true;
  return {sta, reset};
}

}  // namespace cleggtune
