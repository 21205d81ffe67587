#include "cleggtune/control/sliding_mode.h"

#include <bit>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <utility>

#include "cleggtune/control/sliding_surface.h"

namespace cleggtune {
namespace {

SuperTwistingParams TwistingOf(const SlidingModeLaw& law) {
  if (law.switching != SwitchingTerm::kSuperTwisting) return SuperTwistingParams{};
  SuperTwistingParams p = law.twisting;
  p.delta = law.delta;
  return p;
}

}  // namespace

SlidingModeController::SlidingModeController(const ControllerConfig& config, const SlidingModeLaw& law,
                                             double sample_time)
    : Controller(config, sample_time),
      law_(law),
      reset_(law.reset, sample_time),
      twisting_(TwistingOf(law), sample_time),
      reports_resets_(config.HasKey("K_Cl")) {
  if (!(sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
}

ControllerState SlidingModeController::MakeState() const {
  auto memory = std::make_unique<SlidingModeMemory>();
  memory->reset = reset_.MakeState();
  memory->twisting = twisting_.MakeState();
  return ControllerState(std::move(memory));
}

void SlidingModeController::ResetState(ControllerState& state) const {
  SlidingModeMemory& st = state.memory<SlidingModeMemory>();
  st.integral_all.setZero();
  reset_.ResetState(st.reset);
  st.twisting = twisting_.MakeState();
}

TaskVector* SlidingModeController::SurfaceIntegral(ControllerState& state) const {
  return &state.memory<SlidingModeMemory>().integral_all;
}

ControlOutput SlidingModeController::Step(ControllerState& state, const TaskVector& e, const TaskVector& hd_dot,
                                          const TaskJacobian& J) const {
  SlidingModeMemory& st = state.memory<SlidingModeMemory>();
  ControlOutput out;
  // The reset element advances for every law (its resets count only where
  // K_Cl is a key of the type); with K_Cl = 0 its weight is exactly zero, so
  // SMC+Clegg with K_Cl = 0 reproduces SMC bit for bit.
  const unsigned fired = reset_.Step(st.reset, e);
  if (reports_resets_) out.resets = std::popcount(fired);
  out.dbar = st.reset.dbar;

  // eq. 27 (weights as in the paper's text):
  //   s_Cl = e + lambda1 ((1 - K_Cl) I_all + K_Cl R);  K_Cl = 0 gives eq. 13.
  const double l1 = law_.lambda1;
  out.s = SlidingSurface(e, st.integral_all, st.reset.value, l1, law_.k_cl);

  const Pseudoinverse pinv = ComputePseudoinverse(J, law_.sigma_min, law_.damping);
  out.damped = pinv.damped;
  out.sigma_min = pinv.sigma_min;

  // eq. 18 (typo fixed: hd_dot) and eq. 22, or super-twisting's w.
  out.U_C = pinv.matrix * (hd_dot + l1 * e);
  if (law_.switching == SwitchingTerm::kBoundaryLayer) {
    out.U_D = pinv.matrix * BoundaryLayer(out.s, law_.k_d, law_.delta);
  } else {
    out.U_D = pinv.matrix * twisting_.Step(st.twisting, out.s);
  }
  out.U = out.U_C + out.U_D;

  // I_all_{k+1} = I_all_k + Ts e_k.
  st.integral_all += sample_time() * e;
  return out;
}

// ---- the shared keys ---------------------------------------------------

ControllerKey Lambda1Key() {
  return {"lambda1", &ControllerConfig::lambda1,
          Key().Unit("1/s").In(Range::Positive()).Doc("sliding-surface slope (eq. 13); U_C = J+ (hd_dot + lambda1 e)")};
}
ControllerKey KdKey() {
  return {"kD", &ControllerConfig::k_d,
          Key().Unit("m/s").In(Range::NonNegative()).Doc("switching gain of kD s / (||s|| + delta) (eq. 22)")};
}
ControllerKey DeltaKey() {
  return {"delta", &ControllerConfig::delta,
          Key().Unit("m").In(Range::Positive()).Doc("boundary-layer width: smooths the switching term near s = 0")};
}
ControllerKey KclKey() {
  return {"K_Cl", &ControllerConfig::k_cl,
          Key().In(Range::UnitInterval()).Doc("reset proportion: 0 plain SMC, 1 only the reset element (eq. 27, text's weights)")};
}
ControllerKey PoleKey() {
  return {"pole", &ControllerConfig::pole,
          Key().Unit("1/s").In(Range::NonNegative()).Doc("reset element 1/(s + pole): 0 is the Clegg integrator, > 0 a FORE")};
}
ControllerKey GammaKey() {
  return {"gamma", &ControllerConfig::gamma,
          Key().In(Range::Closed(-1.0, 1.0)).Doc("reset value factor: R <- gamma R at a reset (0 full reset, 1 none)")};
}
ControllerKey K1Key() {
  return {"k1", &ControllerConfig::k1,
          Key().Unit("m^1/2/s").In(Range::Positive()).Doc("super-twisting gain of sqrt(|s|) sat(s / delta)")};
}
ControllerKey K2Key() {
  return {"k2", &ControllerConfig::k2,
          Key().Unit("m/s^2").In(Range::NonNegative()).Doc("super-twisting integral gain: v += Ts k2 sat(s / delta)")};
}
ControllerKey ResetFilterWindowKey() {
  return {"reset_filter_window", &ControllerConfig::reset_filter_window,
          Key().Unit("samples").In(Range::AtLeast(1)).Doc("moving-average window W of the error derivative that times the resets")};
}
// The reset rule's regularisation (reset_element.h). OmitDefault: a written
// config of a law without it is the one written before the keys existed.
ControllerKey ResetDwellKey() {
  return {"reset_dwell", &ControllerConfig::reset_dwell,
          Key().OmitDefault().Unit("s").In(Range::NonNegative()).Doc(
              "least time between two resets of one axis (temporal regularisation); 0: none")};
}
ControllerKey ResetDeadbandKey() {
  return {"reset_deadband", &ControllerConfig::reset_deadband,
          Key().OmitDefault().Unit("m/s").In(Range::NonNegative()).Doc(
              "an axis resets only when its filtered error derivative goes from beyond +b to beyond -b or back; 0: "
              "the sign test")};
}
ControllerKey SigmaMinKey() {
  return {"sigma_min", &ControllerConfig::sigma_min,
          Key().In(Range::NonNegative()).Doc("below this singular value of J the damped pseudoinverse is used")};
}
ControllerKey DampingKey() {
  return {"damping", &ControllerConfig::damping,
          Key().Unit("m").In(Range::Positive()).Doc("mu of the damped pseudoinverse J^T (J J^T + mu^2 I)^-1")};
}

// ---- the shared default search spaces ----------------------------------

// The default search space of the paper's gains (SPEC §7's recipe).
TunableGain Lambda1Bounds() { return {"lambda1", 1.0, 40.0, true, false}; }
TunableGain KdBounds() { return {"kD", 0.1, 20.0, true, false}; }
TunableGain DeltaBounds() { return {"delta", 0.05, 2.0, true, false}; }
TunableGain KclBounds() { return {"K_Cl", 0.0, 1.0, false, false}; }
// The reset element's: the pole log-scaled over [0.05, 50] 1/s (time
// constants 1/pole from 20 s, half the run, down to 20 ms, two samples)
// plus the pole = 0 case, the Clegg integrator, which a log scale cannot
// reach (search_space.h: the zero band); the reset value factor linear over
// [-0.5, 1]: 0 is the full reset, 1 no reset at all (with pole = 0 the
// surface is then SMC's), negative values reverse part of the state.
TunableGain PoleBounds() { return {"pole", 0.05, 50.0, true, true}; }
TunableGain GammaBounds() { return {"gamma", -0.5, 1.0, false, false}; }
// The regularisation, opt-in (searched only when a recipe names it). The
// dwell log-scaled over [0.02, 0.5] s (2 to 50 samples at Ts = 0.01 s: below
// 2 samples it changes nothing, above 0.5 s the Clegg integral can no longer
// follow the square's 10-s edges with its disturbance) plus 0. The deadband
// over [1e-4, 0.1] m/s plus 0: dbar is the mean of W differences, so white
// position noise of std sigma gives it a std of sqrt(2) sigma / (W Ts),
// 5.7 mm/s for sigma = 0.2 mm and 28 mm/s for 1 mm at W = 5, Ts = 0.01 s; a
// band of 2-3 of those stds keeps such noise from crossing, and the range
// covers that for sigma from 5 um to 1.7 mm.
TunableGain ResetDwellBounds() { return {"reset_dwell", 0.02, 0.5, true, true, true}; }
TunableGain ResetDeadbandBounds() { return {"reset_deadband", 1e-4, 0.1, true, true, true}; }

}  // namespace cleggtune
