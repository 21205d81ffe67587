// One full 40-s default run (SPEC §3 scenario) per controller, integrator
// method, tolerance and gain set. Counters give the accuracy: the relative
// deviation of IAE / TVu from a run with the same method at rtol 1e-12.
// SMC+Clegg's reset decisions flip under round-off-level changes, so its
// metrics move whatever the tolerance (and much more in the paper gains'
// oscillation); read SMC's for accuracy.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <mutex>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

// Paper gains (lambda1 28, kD 11.5, delta 0.8, K_Cl 0.5), which oscillate on
// the dynamic platform, or SPEC §4's check gains (10, 1, 0.2, 0.5), which settle.
ControllerConfig Controller(bool clegg, bool check_gains) {
  ControllerConfig c;
  c.name = clegg ? "SMC+Clegg" : "SMC";
  c.type = clegg ? "smc_clegg" : "smc";
  if (check_gains) {
    c.lambda1 = 10;
    c.k_d = 1;
    c.delta = 0.2;
  }
  return c;
}

Scenario MakeScenario(IntegratorMethod method, double rtol) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = rtol;
  sc.simulation.integrator.atol = rtol * 1e-2;
  return sc;
}

const Metrics& Reference(bool clegg, bool check_gains) {
  static std::mutex mu;
  static std::map<std::pair<bool, bool>, Metrics> cache;
  std::lock_guard<std::mutex> lock(mu);
  const auto key = std::make_pair(clegg, check_gains);
  auto it = cache.find(key);
  if (it == cache.end()) {
    // The reference is CVODE BDF at 1e-12 for every method, so the counters
    // compare methods on one yardstick.
    const ClosedLoop loop(MakeScenario(IntegratorMethod::kBdf, 1e-12));
    it = cache.emplace(key, loop.Run(Controller(clegg, check_gains)).metrics).first;
  }
  return it->second;
}

void BM_FullRun(benchmark::State& state) {
  const auto method = static_cast<IntegratorMethod>(state.range(0));
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(1)));
  const bool clegg = state.range(2) != 0;
  const bool check_gains = state.range(3) != 0;
  const ClosedLoop loop(MakeScenario(method, rtol));
  const ControllerConfig c = Controller(clegg, check_gains);
  RunResult r;
  for (auto _ : state) {
    r = loop.Run(c);
    // The const overload: the "+m,r" non-const one lets GCC clobber a double
    // held in a general register (seen here: garbage IAE).
    const double iae = r.metrics[Metric::kIAE];
    benchmark::DoNotOptimize(iae);
  }
  const Metrics& ref = Reference(clegg, check_gains);
  state.counters["relerr_IAE"] = std::abs(r.metrics[Metric::kIAE] - ref[Metric::kIAE]) / ref[Metric::kIAE];
  state.counters["relerr_TVu"] = std::abs(r.metrics[Metric::kTVu] - ref[Metric::kTVu]) / ref[Metric::kTVu];
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.counters["ok"] = r.status == RunStatus::kOk ? 1 : 0;
  state.SetLabel(std::string(ToString(method)) + (clegg ? " SMC+Clegg" : " SMC") +
                 (check_gains ? " check gains" : " paper gains"));
}

BENCHMARK(BM_FullRun)
    ->ArgsProduct({{static_cast<int>(IntegratorMethod::kAdams), static_cast<int>(IntegratorMethod::kBdf),
                    static_cast<int>(IntegratorMethod::kErk)},
                   {6, 8},
                   {0, 1},
                   {0, 1}})
    ->ArgNames({"method", "rtol_exp", "clegg", "check_gains"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);

// The cost of plant.input_delay on one full run (ERK, rtol 1e-8, SMC, check
// gains): arg = d in tenths of Ts. 0 takes the loop without a delay line;
// 15 splits every interval at the arrival (two integrations per sample); 20
// is a whole number of samples (one). The physics changes with d too: read
// steps and rhs beside the time.
void BM_DelayedRun(benchmark::State& state) {
  Scenario sc = MakeScenario(IntegratorMethod::kErk, 1e-8);
  sc.plant.input_delay = 0.1 * static_cast<double>(state.range(0)) * sc.simulation.sample_time;
  const ClosedLoop loop(sc);
  const ControllerConfig c = Controller(false, true);
  RunResult r;
  for (auto _ : state) {
    r = loop.Run(c);
    const double iae = r.metrics[Metric::kIAE];
    benchmark::DoNotOptimize(iae);
  }
  state.counters["IAE"] = r.metrics[Metric::kIAE];
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.counters["ok"] = r.status == RunStatus::kOk ? 1 : 0;
}

BENCHMARK(BM_DelayedRun)->Arg(0)->Arg(15)->Arg(20)->ArgNames({"d_tenths_Ts"})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cleggtune
