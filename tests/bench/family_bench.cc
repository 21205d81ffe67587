// One full 40-s closed-loop run (default scenario, dynamic platform, the
// erk at rtol 1e-6, atol 1e-8) per controller type of the reset family,
// against SMC+Clegg: the per-run cost a tuner pays for each evaluation.
// Each type runs at the check gains (SMC and SMC+Clegg at SPEC §4's, the
// new types at SPEC §2b's), and at the knee of its tuned front in
// results/reset_family, so that a cheap check run does not hide an
// expensive regime. Counters: steps and right-hand-side
// evaluations of the integrator, resets.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

Scenario MakeScenario() {
  Scenario sc;
  sc.simulation.integrator.method = IntegratorMethod::kErk;
  sc.simulation.integrator.rtol = 1e-6;
  sc.simulation.integrator.atol = 1e-8;
  return sc;
}

ControllerConfig Make(const std::string& type, const std::string& name) {
  ControllerConfig c;
  c.name = name;
  c.type = type;
  c.lambda1 = 10;
  c.k_d = 1;
  c.delta = 0.2;
  c.k_cl = 0.5;
  return c;
}

// 0 SMC+Clegg (SPEC §4), 1 SMC, 2 SMC+FORE (pole 2), 3 partial reset
// (gamma 0.5), 4 STA, 5 STA+reset (SPEC §2b's second check value).
ControllerConfig CheckGains(int which) {
  switch (which) {
    case 0:
      return Make("smc_clegg", "SMC+Clegg");
    case 1:
      return Make("smc", "SMC");
    case 2: {
      ControllerConfig c = Make("smc_reset", "SMC+FORE");
      c.pole = 2;
      return c;
    }
    case 3: {
      ControllerConfig c = Make("smc_reset", "SMC+partial");
      c.gamma = 0.5;
      return c;
    }
    case 4:
    case 5: {
      ControllerConfig c = Make(which == 4 ? "sta" : "sta_reset", which == 4 ? "STA" : "STA+reset");
      c.k1 = 1;
      c.k2 = 0.5;
      c.delta = 0.5;
      return c;
    }
  }
  return Make("smc_clegg", "SMC+Clegg");
}

void BM_FamilyRun(benchmark::State& state) {
  const ClosedLoop loop(MakeScenario());
  const ControllerConfig c = CheckGains(static_cast<int>(state.range(0)));
  RunResult r;
  for (auto _ : state) {
    r = loop.Run(c);
    const double iae = r.metrics[Metric::kIAE];
    benchmark::DoNotOptimize(iae);
  }
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.counters["resets"] = static_cast<double>(r.metrics.resets());
  state.counters["ok"] = r.status == RunStatus::kOk ? 1 : 0;
  state.SetLabel(c.name + " (" + c.type + ")");
}

BENCHMARK(BM_FamilyRun)->DenseRange(0, 5)->ArgName("type")->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The knees of the committed study's fronts (results/reset_family/knee.yaml,
// in the study's order: SMC, SMC+Clegg, SMC+FORE, SMC+partial, STA,
// STA+reset), on the same integrator settings.
void BM_KneeRun(benchmark::State& state) {
  std::vector<ControllerConfig> knees;
  try {
    for (const ControllerConfig& c :
         LoadStudyConfig(std::string(CLEGGTUNE_SOURCE_DIR) + "/results/reset_family/knee.yaml").controllers)
      if (c.name.size() > 5 && c.name.substr(c.name.size() - 5) == " knee") knees.push_back(c);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::size_t which = static_cast<std::size_t>(state.range(0));
  if (which >= knees.size()) {
    state.SkipWithError("no such knee in results/reset_family/knee.yaml");
    return;
  }
  const ClosedLoop loop(MakeScenario());
  const ControllerConfig& c = knees[which];
  RunResult r;
  for (auto _ : state) {
    r = loop.Run(c);
    const double iae = r.metrics[Metric::kIAE];
    benchmark::DoNotOptimize(iae);
  }
  state.counters["steps"] = static_cast<double>(r.integrator.steps);
  state.counters["rhs"] = static_cast<double>(r.integrator.rhs_evals);
  state.counters["ok"] = r.status == RunStatus::kOk ? 1 : 0;
  state.SetLabel(c.name + " (" + c.type + ")");
}

BENCHMARK(BM_KneeRun)->DenseRange(0, 5)->ArgName("knee")->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace cleggtune
