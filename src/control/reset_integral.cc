#include "cleggtune/control/reset_integral.h"

#include <algorithm>
#include <stdexcept>

namespace cleggtune {

ResetIntegral::ResetIntegral(int window, double sample_time)
    : window_(window), sample_time_(sample_time) {
  if (window < 1) throw std::invalid_argument("reset_filter_window must be >= 1");
  if (!(sample_time > 0)) throw std::invalid_argument("sample time must be > 0");
  history_.assign(static_cast<std::size_t>(window), TaskVector::Zero());
}

unsigned ResetIntegral::Step(const TaskVector& e) {
  unsigned fired = 0;
  if (k_ >= 1) {
    // I_reset_k = I_reset_{k-1} + Ts e_{k-1}: the integral uses the errors before k.
    integral_ += sample_time_ * e_prev_;
    const TaskVector d = (e - e_prev_) / sample_time_;
    history_[static_cast<std::size_t>((k_ - 1) % window_)] = d;
    const long count = std::min<long>(k_, window_);
    TaskVector sum = TaskVector::Zero();
    for (long j = 0; j < count; ++j) sum += history_[static_cast<std::size_t>(j)];
    dbar_prev_ = dbar_;
    dbar_ = sum / static_cast<double>(count);
    if (k_ >= 2) {
      for (int i = 0; i < kTaskSize; ++i) {
        if ((dbar_prev_[i] > 0.0) != (dbar_[i] > 0.0)) {
          integral_[i] = 0.0;
          fired |= 1u << i;
          ++resets_;
        }
      }
    }
  }
  e_prev_ = e;
  ++k_;
  return fired;
}

}  // namespace cleggtune
