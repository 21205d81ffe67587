#include "cleggtune/control/super_twisting.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cleggtune {

bool SuperTwistingParams::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(k1 > 0) || !std::isfinite(k1)) why << "k1 = " << k1 << " must be > 0 and finite (m^1/2/s); ";
  if (!(k2 >= 0) || !std::isfinite(k2)) why << "k2 = " << k2 << " must be >= 0 and finite (m/s^2); ";
  if (!(delta > 0) || !std::isfinite(delta)) why << "delta = " << delta << " must be > 0 and finite (m); ";
  const std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}

SuperTwisting::SuperTwisting(const SuperTwistingParams& params, double sample_time)
    : params_(params), sample_time_(sample_time), ts_k2_(sample_time * params.k2) {
  std::string error;
  if (!params.IsValid(&error)) throw std::invalid_argument("super-twisting: " + error);
  if (!(sample_time > 0) || !std::isfinite(sample_time)) {
    std::ostringstream why;
    why << "super-twisting: sample time = " << sample_time << " must be > 0 and finite (s)";
    throw std::invalid_argument(why.str());
  }
}

TaskVector SuperTwisting::Step(SuperTwistingState& st, const TaskVector& s) const {
  TaskVector w;
  for (int i = 0; i < kTaskSize; ++i) {
    // std::clamp returns a NaN argument unchanged; std::min/std::max would
    // turn it into -1.
    const double sat = std::clamp(s[i] / params_.delta, -1.0, 1.0);
    w[i] = params_.k1 * std::sqrt(std::abs(s[i])) * sat + st.v[i];
    st.v[i] += ts_k2_ * sat;
  }
  return w;
}

}  // namespace cleggtune
