// Identification of B1..B6 from a 60-s log at 100 Hz (6000 samples; the
// issue's target: under 1 s). The log is a synthetic `excite` experiment on
// the paper's platform with 1 % noise; counters report the Ceres iterations
// (all passes), the passes and the largest relative error against the truth.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "cleggtune/ident/excitation.h"
#include "cleggtune/ident/identification.h"

namespace cleggtune {
namespace {

const PlatformLog& Log(double outlier_fraction) {
  static const auto make = [](double fraction) {
    ExcitationConfig c;  // paper B
    c.duration = 60.0;
    c.sample_time = 0.01;
    c.u_ref.amplitude = 1.0;
    c.u_ref.f_max = 1.0;
    c.omega_ref.amplitude = 1.5;
    c.relative_noise = true;
    c.u_noise_std = c.omega_noise_std = 0.01;
    c.outlier_fraction = fraction;
    c.outlier_amplitude = 3.0;
    return GenerateExcitation(c).log;
  };
  static const PlatformLog clean = make(0.0), outliers = make(0.02);
  return outlier_fraction > 0 ? outliers : clean;
}

// range(0): loss 0 none, 1 huber; range(1): 2 % outliers in the log;
// range(2): 1 estimates the input delay (the default), 0 fixes it at 0 (the
// figures of docs/identification.md's Performance table).
void BM_Identify60sAt100Hz(benchmark::State& state) {
  const PlatformLog& log = Log(state.range(1) ? 0.02 : 0.0);
  IdentificationOptions options;
  options.loss = state.range(0) ? LossType::kHuber : LossType::kNone;
  options.estimate_input_delay = state.range(2) != 0;
  IdentificationResult r;
  for (auto _ : state) {
    r = IdentifyPlatform({log}, options);
    benchmark::DoNotOptimize(r.B.data());
  }
  const ExcitationConfig truth;
  double worst = 0.0;
  for (int i : {0, 1, 3, 5}) worst = std::max(worst, std::abs(r.B[i] - truth.B[i]) / truth.B[i]);
  state.counters["iterations"] = r.iterations;
  state.counters["passes"] = r.passes;
  state.counters["samples"] = static_cast<double>(log.size());
  state.counters["max_rel_err_B1246"] = worst;
  state.SetLabel(r.termination);
}

BENCHMARK(BM_Identify60sAt100Hz)
    ->ArgNames({"huber", "outliers", "delay"})
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({1, 1, 0})
    ->Args({0, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace cleggtune
