// Wall time for the `wall_ms` fields of results and the budgets of searches:
// a monotonic clock, so a change of the system time never makes a run look
// negative or a budget expire early.
#pragma once

#include <chrono>

namespace cleggtune {

// Milliseconds on the steady clock (an arbitrary origin: use differences).
inline double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace cleggtune
