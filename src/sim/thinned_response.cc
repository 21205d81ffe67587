#include "cleggtune/sim/thinned_response.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace cleggtune {
namespace {

// The signal value(k), k < n, as `intervals` min/max pairs.
ThinnedSignal Thin(std::string name, std::string unit, double limit, std::size_t n, int intervals,
                   const std::function<double(std::size_t)>& value) {
  ThinnedSignal s;
  s.name = std::move(name);
  s.unit = std::move(unit);
  s.limit = limit;
  const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, intervals)));
  for (std::size_t b = 0; b < m; ++b) {
    const std::size_t k0 = b * n / m, k1 = std::max(k0 + 1, (b + 1) * n / m);
    double lo = value(k0), hi = lo;
    for (std::size_t k = k0 + 1; k < k1; ++k) {
      const double v = value(k);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    s.lo.push_back(lo);
    s.hi.push_back(hi);
  }
  return s;
}

}  // namespace

ThinnedResponse ThinResponse(const Scenario& scenario, const RunLog& log, int intervals) {
  ThinnedResponse r;
  const std::size_t n = std::min({log.t.size(), log.e.size(), log.U.size()});
  if (n == 0) return r;
  r.t0 = log.t.front();
  r.t1 = log.t[n - 1];
  static const char* kAxes[] = {"e_x", "e_y", "e_z"};
  for (int a = 0; a < kTaskSize; ++a)
    r.errors.push_back(Thin(kAxes[a], "m", std::nan(""), n, intervals, [&](std::size_t k) { return log.e[k][a]; }));
  static const char* kInputs[] = {"u", "omega", "dth1", "dth2", "dth3"};
  const ActuatorLimits& al = scenario.actuator_limits;
  for (int i = 0; i < kInputSize; ++i) {
    double limit = scenario.limits ? (*scenario.limits)[i] : std::nan("");
    if (i >= 2 && al.joint_velocity) limit = std::isnan(limit) ? (*al.joint_velocity)[i - 2] : std::min(limit, (*al.joint_velocity)[i - 2]);
    r.inputs.push_back(Thin(kInputs[i], i == 0 ? "m/s" : "rad/s", limit, n, intervals,
                            [&](std::size_t k) { return log.U[k][i]; }));
  }
  if (al.wheel_speed) {
    for (int w = 0; w < 2; ++w)
      r.inputs.push_back(Thin(w == 0 ? "wheel_R" : "wheel_L", "rad/s", *al.wheel_speed, n, intervals,
                              [&](std::size_t k) { return al.WheelSpeeds(log.U[k][0], log.U[k][1])[w]; }));
  }
  return r;
}

}  // namespace cleggtune
