#include "cleggtune/control/reset_element.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cleggtune {

bool ResetElementParams::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(pole >= 0) || !std::isfinite(pole)) why << "pole = " << pole << " must be >= 0 and finite (1/s); ";
  if (!(gamma >= -1 && gamma <= 1)) why << "gamma = " << gamma << " must be in [-1, 1]; ";
  if (window < 1) why << "reset_filter_window = " << window << " must be >= 1; ";
  if (!(dwell >= 0) || !std::isfinite(dwell)) why << "reset_dwell = " << dwell << " must be >= 0 and finite (s); ";
  if (!(deadband >= 0) || !std::isfinite(deadband))
    why << "reset_deadband = " << deadband << " must be >= 0 and finite (m/s); ";
  const std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}

ResetElement::ResetElement(const ResetElementParams& params, double sample_time)
    : params_(params), sample_time_(sample_time) {
  std::string error;
  if (!params.IsValid(&error)) throw std::invalid_argument("reset element: " + error);
  if (!(sample_time > 0) || !std::isfinite(sample_time)) {
    std::ostringstream why;
    why << "reset element: sample time = " << sample_time << " must be > 0 and finite (s)";
    throw std::invalid_argument(why.str());
  }
  // The dwell in whole samples: resets happen only at sample instants, so a
  // dwell of D s forbids the next N_D - 1 samples. The 1e-9 keeps a dwell
  // that is a multiple of Ts in decimal (0.05 s at Ts = 0.01 s: 5.000...01
  // in binary) at that multiple.
  if (params.dwell > 0) dwell_samples_ = static_cast<long>(std::ceil(params.dwell / sample_time - 1e-9));
  if (params.pole == 0.0) {
    a_ = 1.0;
    b_ = sample_time;
  } else {
    // Exact ZOH discretisation of 1/(s + pole): with e held on [t_k, t_k+1),
    // R(t_k+1) = exp(-pole Ts) R(t_k) + (1 - exp(-pole Ts)) / pole e_k.
    // expm1 keeps b accurate when pole Ts << 1, where 1 - exp(-pole Ts)
    // cancels (at pole Ts = 1e-14 the naive form is off by up to 0.5 %).
    a_ = std::exp(-params.pole * sample_time);
    b_ = -std::expm1(-params.pole * sample_time) / params.pole;
  }
}

ResetElementState ResetElement::MakeState() const {
  ResetElementState st;
  st.history.assign(static_cast<std::size_t>(params_.window), TaskVector::Zero());
  return st;
}

void ResetElement::ResetState(ResetElementState& st) const {
  std::vector<TaskVector> history = std::move(st.history);
  std::fill(history.begin(), history.end(), TaskVector::Zero());
  st = ResetElementState{};  // every other member to its initial value
  st.history = std::move(history);
}

unsigned ResetElement::Step(ResetElementState& st, const TaskVector& e) const {
  unsigned fired = 0;
  if (st.k >= 1) {
    // R_k from the errors before k. The pole = 0 branch performs exactly the
    // floating-point operations of the plain Clegg integral (R += Ts e), so
    // that pole = gamma = 0 reproduces it bit for bit whatever the compiler
    // does with a * R + b * e (1.0 * R is exact, but a contracted FMA is not).
    if (params_.pole == 0.0) {
      st.value += b_ * st.e_prev;
    } else {
      st.value = a_ * st.value + b_ * st.e_prev;
    }
    const TaskVector d = (e - st.e_prev) / sample_time_;
    st.history[static_cast<std::size_t>((st.k - 1) % params_.window)] = d;
    const long count = std::min<long>(st.k, params_.window);
    // Summed in ring-buffer order (not time order), as the Clegg integral
    // always has: a running sum would change dbar in the last bits and with
    // it, near dbar = 0, the reset instants.
    TaskVector sum = TaskVector::Zero();
    for (long j = 0; j < count; ++j) sum += st.history[static_cast<std::size_t>(j)];
    st.dbar_prev = st.dbar;
    st.dbar = sum / static_cast<double>(count);
    // The side of each axis' dbar. With b = 0 it is the sign test of the
    // plain rule (dbar > 0 against dbar <= 0), so side_{k-1} != side_k is
    // exactly (dbar_{k-1} > 0) != (dbar_k > 0).
    const double band = params_.deadband;
    for (int i = 0; i < kTaskSize; ++i) {
      const std::size_t a = static_cast<std::size_t>(i);
      const double x = st.dbar[i];
      const int was = st.side[a];
      const int now = band == 0.0 ? (x > 0.0 ? 1 : -1) : (x > band ? 1 : (x < -band ? -1 : was));
      st.side[a] = now;
      if (st.k < 2 || was == 0 || now == was) continue;
      if (st.last_reset[a] >= 0 && st.k - st.last_reset[a] < dwell_samples_) continue;  // within the dwell
      // gamma = 0 stores +0.0 (gamma * R would give -0.0 for R < 0).
      st.value[i] = params_.gamma == 0.0 ? 0.0 : params_.gamma * st.value[i];
      st.last_reset[a] = st.k;
      fired |= 1u << i;
      ++st.resets;
    }
  }
  st.e_prev = e;
  ++st.k;
  return fired;
}

}  // namespace cleggtune
