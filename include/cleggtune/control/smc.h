// The paper's two controller types: `smc` (eq. 26) and `smc_clegg` (eqs.
// 27-28, the Clegg integrator with the text's K_Cl weights).
#pragma once

#include <vector>

#include "cleggtune/control/controller.h"

namespace cleggtune {

std::vector<ControllerTypeInfo> SmcTypes();

}  // namespace cleggtune
