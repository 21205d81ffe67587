// Uses only installed headers: a short closed-loop run at SPEC §4's check gains.
#include <cstdio>

#include <cleggtune/sim/closed_loop.h>

int main() {
  cleggtune::Scenario scenario;
  scenario.simulation.duration = 40.0;
  cleggtune::ControllerConfig smc;
  smc.lambda1 = 10;
  smc.k_d = 1;
  smc.delta = 0.2;
  const cleggtune::ClosedLoop loop(scenario);
  const cleggtune::RunResult r = loop.Run(smc);
  std::printf("%s IAE=%.5f\n", cleggtune::ToString(r.status), r.metrics[cleggtune::Metric::kIAE]);
  return r.status == cleggtune::RunStatus::kOk ? 0 : 1;
}
