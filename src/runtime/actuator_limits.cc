#include "cleggtune/runtime/actuator_limits.h"

namespace cleggtune {

void ActuatorLimits::Apply(Input* U) const {
  if (wheel_speed) {
    // Scaled, not clipped per wheel: clipping one wheel would change the
    // turning radius the controller asked for (docs/model.md).
    const double fastest = WheelSpeeds((*U)[0], (*U)[1]).cwiseAbs().maxCoeff();
    if (fastest > *wheel_speed) {
      const double scale = *wheel_speed / fastest;
      (*U)[0] *= scale;
      (*U)[1] *= scale;
    }
  }
  if (joint_velocity) {
    U->tail<3>() = U->tail<3>().cwiseMax(-*joint_velocity).cwiseMin(*joint_velocity);
  }
}

}  // namespace cleggtune
