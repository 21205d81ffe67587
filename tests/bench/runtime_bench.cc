// ns per control sample of the controller runtime's C API
// (cleggtune_controller_step: kinematics, Jacobian, pseudoinverse, the law,
// the limits), per registered type. The samples are a 40-s closed loop of
// the type against a kinematic platform, recorded first and then replayed
// in order (reset at the end of each 4000), so the law sees what it sees on
// a robot; the plant's cost is not in the time.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/runtime.h"

namespace cleggtune {
namespace {

struct Sample {
  std::array<double, 6> q;
  std::array<double, 3> h, v;
};

cleggtune_controller* Make(const std::string& type) {
  cleggtune_controller_params p;
  cleggtune_controller_params_init(&p);
  p.type = type.c_str();
  p.reference_start[0] = 0.13 + 0.5 * std::cos(0.7853981633974483);
  p.reference_start[2] = 0.6;
  char error[256];
  return cleggtune_controller_create(&p, error, sizeof error);
}

std::vector<Sample> Record(cleggtune_controller* c) {
  std::vector<Sample> out(4000);
  std::array<double, 6> q{0, 0, 0, 0, 0.7853981633974483, -1.5707963267948966};
  const double ts = cleggtune_controller_sample_time(c);
  double command[5];
  for (int k = 0; k < 4000; ++k) {
    Sample& s = out[static_cast<std::size_t>(k)];
    cleggtune_controller_reference(c, k * ts, s.h.data(), s.v.data());
    s.q = q;
    cleggtune_controller_step(c, q.data(), s.h.data(), s.v.data(), command);
    q[0] += ts * (command[0] * std::cos(q[2]) - 0.13 * command[1] * std::sin(q[2]));
    q[1] += ts * (command[0] * std::sin(q[2]) + 0.13 * command[1] * std::cos(q[2]));
    q[2] += ts * command[1];
    for (int i = 0; i < 3; ++i) q[3 + static_cast<std::size_t>(i)] += ts * command[2 + i];
  }
  cleggtune_controller_reset(c);
  return out;
}

void BM_RuntimeStep(benchmark::State& state) {
  const std::string type = ControllerTypeNames()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(type);
  cleggtune_controller* c = Make(type);
  if (!c) {
    state.SkipWithError("cannot create the controller");
    return;
  }
  const std::vector<Sample> samples = Record(c);
  double command[5];
  std::size_t k = 0;
  for (auto _ : state) {
    const Sample& s = samples[k];
    benchmark::DoNotOptimize(cleggtune_controller_step(c, s.q.data(), s.h.data(), s.v.data(), command));
    benchmark::DoNotOptimize(command);
    if (++k == samples.size()) {
      k = 0;
      cleggtune_controller_reset(c);
    }
  }
  state.SetItemsProcessed(state.iterations());
  cleggtune_controller_free(c);
}
BENCHMARK(BM_RuntimeStep)->DenseRange(0, 4);

}  // namespace
}  // namespace cleggtune
