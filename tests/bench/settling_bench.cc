// What `simulate` pays for its settle warning: a run with and without the
// tail it keeps, and ComputeEvidence on a tail of 10 s at Ts = 0.01 s
// (1000 samples: max, rms, and the O(n^2) DFT of the strongest oscillation,
// which simulate skips for a run that settles).
#include <benchmark/benchmark.h>

#include "cleggtune/sim/closed_loop.h"
#include "cleggtune/sim/settling.h"

namespace cleggtune {
namespace {

Scenario Default() {
  Scenario s;  // the paper's scenario: dynamic platform, 40 s, Ts = 0.01 s
  s.simulation.integrator = {IntegratorMethod::kErk, 1e-8, 1e-10, 100000};
  return s;
}

ControllerConfig CheckGains() {
  ControllerConfig c;
  c.name = "SMC";
  c.type = "smc";
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  return c;
}

void BM_RunWithoutTail(benchmark::State& state) {
  const ClosedLoop loop(Default());
  for (auto _ : state) benchmark::DoNotOptimize(loop.Run(CheckGains()));
}
BENCHMARK(BM_RunWithoutTail)->Unit(benchmark::kMillisecond);

void BM_RunWithTail(benchmark::State& state) {
  const ClosedLoop loop(Default());
  RunOptions o;
  o.tail_seconds = 10.0;
  for (auto _ : state) benchmark::DoNotOptimize(loop.Run(CheckGains(), o));
}
BENCHMARK(BM_RunWithTail)->Unit(benchmark::kMillisecond);

void BM_ComputeEvidence(benchmark::State& state) {
  RunOptions o;
  o.tail_seconds = 10.0;
  const RunResult r = ClosedLoop(Default()).Run(CheckGains(), o);
  for (auto _ : state) benchmark::DoNotOptimize(ComputeEvidence(r, 10.0, 0.05));
}
BENCHMARK(BM_ComputeEvidence)->Unit(benchmark::kMillisecond);

// What simulate computes for a run that settles: no DFT.
void BM_ComputeEvidenceSettled(benchmark::State& state) {
  RunOptions o;
  o.tail_seconds = 10.0;
  const RunResult r = ClosedLoop(Default()).Run(CheckGains(), o);
  for (auto _ : state) benchmark::DoNotOptimize(ComputeEvidence(r, SettleCriterion{}));
}
BENCHMARK(BM_ComputeEvidenceSettled)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cleggtune
