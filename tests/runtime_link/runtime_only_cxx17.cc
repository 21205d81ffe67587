// Every public header of the controller runtime compiles as C++17 and the
// law runs from cleggtune_runtime alone.
#include <cstdio>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/control/gain_value.h"
#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/control/reset_element.h"
#include "cleggtune/control/reset_integral.h"
#include "cleggtune/control/sliding_mode.h"
#include "cleggtune/control/sliding_surface.h"
#include "cleggtune/control/smc.h"
#include "cleggtune/control/super_twisting.h"
#include "cleggtune/control/super_twisting_smc.h"
#include "cleggtune/model/kinematics.h"
#include "cleggtune/model/mobile_manipulator.h"
#include "cleggtune/model/parameters.h"
#include "cleggtune/model/platform_rhs.h"
#include "cleggtune/runtime.h"
#include "cleggtune/runtime/measured_step.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/task/reference.h"

int main() {
  using namespace cleggtune;
  ManipulatorParameters plant;
  State q = State::Zero();
  q[kTheta2] = 0.7853981633974483;
  q[kTheta3] = -1.5707963267948966;
  const InclinedSquareReference reference(ReferenceOptions{}, ForwardKinematics<double>(plant, q));
  for (const std::string& type : ControllerTypeNames()) {
    ControllerConfig config;
    config.type = type;
    const auto law = MakeController(config, 0.01);
    ControllerState state = law->MakeState();
    for (int k = 0; k < 100; ++k) {
      const ReferenceSample r = reference.At(k * 0.01);
      const MeasuredSample m = StepAtMeasurement(*law, state, plant, q, r.position, r.velocity, nullptr, nullptr);
      if (!m.output.U.allFinite()) return 1;
    }
    law->ResetState(state);
  }
  std::printf("runtime ok\n");
  return 0;
}
