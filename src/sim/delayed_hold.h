// Private (sim/): the inputs the plant receives over one sample interval
// under a latency (sim/input_delay.h), shared by the standalone and the
// batched loop.
#pragma once

#include <vector>

#include "cleggtune/sim/input_delay.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

// The held inputs of [t_k, t_k + f) and [t_k + f, t_{k+1}) (equal when the
// interval is not split).
struct DelayedInputs {
  Input early = Input::Zero();
  Input late = Input::Zero();
};

// A disturbance acts on the plant's input at its own time: it is added to
// the delayed command, not delayed with it (the order of the sums is
// TakeSample's, so a line of zero delay gives its U_applied bit for bit).
inline Input WithDisturbances(const Input& U, const std::vector<const Disturbance*>& disturbances) {
  Input applied = U;
  for (const Disturbance* d : disturbances) applied += d->input;
  return applied;
}

// Shifts sample k's command U (after the limits) into the line and returns
// what the plant receives over [t_k, t_{k+1}) with the disturbances active
// at t_k.
inline DelayedInputs DelayedInputsAfterPush(InputDelayLine& line, const Input& U,
                                            const std::vector<const Disturbance*>& disturbances) {
  line.Push(U);
  DelayedInputs in;
  in.late = WithDisturbances(line.Late(), disturbances);
  in.early = line.splits_interval() ? WithDisturbances(line.Early(), disturbances) : in.late;
  return in;
}

}  // namespace cleggtune
