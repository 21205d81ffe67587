#include "cleggtune/sim/input_delay.h"

#include <algorithm>
#include <cmath>

namespace cleggtune {

DelaySplit SplitDelay(double delay, double sample_time) {
  DelaySplit s;
  if (!(delay > 0.0)) return s;
  const double tol = 1e-9 * sample_time;
  double m = std::floor(delay / sample_time);
  double f = delay - m * sample_time;
  // delay / Ts may round either way at a multiple of Ts.
  if (f < 0.0) {
    m -= 1.0;
    f += sample_time;
  }
  if (f >= sample_time - tol) {
    m += 1.0;
    f = 0.0;
  } else if (f <= tol) {
    f = 0.0;
  }
  // Beyond any run's length: the loops cap it (InputDelayLine).
  s.whole_samples = m > 4e18 ? static_cast<long>(4e18) : static_cast<long>(m);
  s.fraction = f;
  return s;
}

InputDelayLine::InputDelayLine(double delay, double sample_time, long samples)
    : split_(SplitDelay(delay, sample_time)),
      m_(std::min(split_.whole_samples, std::max(samples, 0L))),
      size_(m_ + 2),
      ring_(static_cast<std::size_t>(size_), Input::Zero()) {}

}  // namespace cleggtune
