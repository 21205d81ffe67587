// The plant's input latency (plant.input_delay = d >= 0, docs/model.md): the
// command U_k computed at t_k = k Ts reaches the platform and the arm at
// t_k + d and is held from then until the next command arrives; before the
// first arrival the plant receives zeros. With d = m Ts + f (m whole
// samples, 0 <= f < Ts), the sample interval [t_k, t_{k+1}) sees
//   U_{k-m-1} on [t_k, t_k + f)   (only when f > 0)
//   U_{k-m}   on [t_k + f, t_{k+1})
// so the loops integrate the interval in two parts split at the arrival
// instant t_k + f, and the result does not depend on where d falls inside a
// sample. An f within 1e-9 Ts of 0 or of Ts counts as a whole number of
// samples (d given as 1.5 * 0.01 must not become a 1e-18 s first part).
//
// InputDelayLine is the per-run memory of the commands on their way: a ring
// of the last m + 2 commands, zeros before the first; no allocation after
// construction.
#pragma once

#include <vector>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

// d = whole_samples Ts + fraction, as the loops split it.
struct DelaySplit {
  long whole_samples = 0;  // m
  double fraction = 0.0;   // f (s), 0 <= f < Ts; 0 when d is (within 1e-9 Ts) a multiple of Ts
};
DelaySplit SplitDelay(double delay, double sample_time);

class InputDelayLine {
 public:
  // `samples`: the run's N. A delay of N samples or more is held as N (no
  // command arrives within the run either way), so the ring never exceeds
  // N + 2 commands whatever d is.
  InputDelayLine(double delay, double sample_time, long samples);

  const DelaySplit& split() const { return split_; }
  // True when the interval has two parts (f > 0).
  bool splits_interval() const { return split_.fraction > 0.0; }

  // Shifts in sample k's command U_k (the controller's output after the
  // limits, before any disturbance).
  void Push(const Input& U) {
    head_ = head_ + 1 == size_ ? 0 : head_ + 1;
    ring_[static_cast<std::size_t>(head_)] = U;
  }
  // After Push(U_k): U_{k-i}, i in [0, m + 1] (zero for k - i < 0). Mutable:
  // the linearised delay margin perturbs the commands in flight.
  Input& Command(long i) { return ring_[Index(i)]; }
  const Input& Command(long i) const { return ring_[Index(i)]; }
  // After Push(U_k): the command on [t_k, t_k + f) and the one on
  // [t_k + f, t_{k+1}) (the whole interval when f = 0).
  const Input& Early() const { return Command(m_ + 1); }
  const Input& Late() const { return Command(m_); }
  long held_samples() const { return m_; }  // m, capped at N

 private:
  std::size_t Index(long i) const {
    long j = head_ - i;
    if (j < 0) j += size_;
    return static_cast<std::size_t>(j);
  }
  DelaySplit split_;
  long m_ = 0;
  long size_ = 2;
  long head_ = 0;
  std::vector<Input> ring_;
};

}  // namespace cleggtune
