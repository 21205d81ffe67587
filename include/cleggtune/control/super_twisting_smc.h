// The super-twisting controller types (SPEC §2b): the sliding-mode law with
// the super-twisting term w = k1 sqrt|s| sat(s / delta) + v in place of the
// boundary layer kD s / (||s|| + delta), on SMC's surface (`sta`) or on the
// reset surface of `smc_reset` (`sta_reset`). U_C = J+ (hd_dot + lambda1 e)
// is unchanged; kD is not a key of either type.
#pragma once

#include <vector>

#include "cleggtune/control/controller.h"

namespace cleggtune {

std::vector<ControllerTypeInfo> SuperTwistingTypes();

// Default search bounds of the super-twisting gains (k1 in m^1/2/s, k2 in
// m/s^2, both log-scaled); see super_twisting_smc.cc for why these.
TunableGain K1Bounds();
TunableGain K2Bounds();

}  // namespace cleggtune
