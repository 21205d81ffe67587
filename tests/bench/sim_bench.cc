// One full 40-s default run (SPEC §3 scenario, paper gains) per controller,
// integrator method and tolerance. Counters give the accuracy: the relative
// deviation of IAE / TVu from a run with the same method at rtol 1e-12.
// SMC+Clegg's reset decisions flip under round-off-level changes, so its
// metrics move by ~1e-5 whatever the tolerance; read SMC's for accuracy.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <mutex>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

ControllerConfig Controller(bool clegg) {
  ControllerConfig c;
  c.name = clegg ? "SMC+Clegg" : "SMC";
  c.type = clegg ? ControllerType::kSmcClegg : ControllerType::kSmc;
  return c;  // paper gains: lambda1 28, kD 11.5, delta 0.8, K_Cl 0.5
}

Scenario MakeScenario(IntegratorMethod method, double rtol) {
  Scenario sc;
  sc.simulation.integrator.method = method;
  sc.simulation.integrator.rtol = rtol;
  sc.simulation.integrator.atol = rtol * 1e-2;
  return sc;
}

const Metrics& Reference(IntegratorMethod method, bool clegg) {
  static std::mutex mu;
  static std::map<std::pair<int, bool>, Metrics> cache;
  std::lock_guard<std::mutex> lock(mu);
  const auto key = std::make_pair(static_cast<int>(method), clegg);
  auto it = cache.find(key);
  if (it == cache.end()) {
    // The reference is CVODE BDF at 1e-12 for every method, so the counters
    // compare methods on one yardstick.
    const ClosedLoop loop(MakeScenario(IntegratorMethod::kBdf, 1e-12));
    it = cache.emplace(key, loop.Run(Controller(clegg)).metrics).first;
  }
  return it->second;
}

void BM_FullRun(benchmark::State& state) {
  const auto method = static_cast<IntegratorMethod>(state.range(0));
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(1)));
  const bool clegg = state.range(2) != 0;
  const ClosedLoop loop(MakeScenario(method, rtol));
  const ControllerConfig c = Controller(clegg);
  RunResult r;
  for (auto _ : state) {
    r = loop.Run(c);
    // The const overload: the "+m,r" non-const one lets GCC clobber a double
    // held in a general register (seen here: garbage IAE).
    const double iae = r.metrics.IAE;
    benchmark::DoNotOptimize(iae);
  }
  const Metrics& ref = Reference(method, clegg);
  state.counters["relerr_IAE"] = std::abs(r.metrics.IAE - ref.IAE) / ref.IAE;
  state.counters["relerr_TVu"] = std::abs(r.metrics.TVu - ref.TVu) / ref.TVu;
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.counters["ok"] = r.status == RunStatus::kOk ? 1 : 0;
  state.SetLabel(std::string(ToString(method)) + (clegg ? " SMC+Clegg" : " SMC"));
}

BENCHMARK(BM_FullRun)
    ->ArgsProduct({{static_cast<int>(IntegratorMethod::kAdams), static_cast<int>(IntegratorMethod::kBdf),
                    static_cast<int>(IntegratorMethod::kErk)},
                   {6, 8},
                   {0, 1}})
    ->ArgNames({"method", "rtol_exp", "clegg"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);

}  // namespace
}  // namespace cleggtune
