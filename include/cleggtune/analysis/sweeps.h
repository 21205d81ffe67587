// One controller on one scenario with one parameter swept: the paper's
// future work measured (issue 5).
//
//   K_Cl         the reset proportion of SMC+Clegg (K_Cl = 0 is SMC exactly);
//   sample time  Ts (s): the duration and the disturbance window stay in
//                seconds, the reset filter window stays W samples;
//   noise        the standard deviation (m) of the Gaussian noise on each
//                measured end-effector coordinate (seed: scenario.noise.seed);
//   saturation   |U_i| <= level base_i on every input (m/s, rad/s); level 0
//                is the unsaturated loop.
//
// Each sweep comes in two forms: Add* puts its runs on a TaskList (results
// land in *sweep when the list runs; *sweep must stay where it is until
// then), so a workflow can run many studies on one pool; Run* is Add* on a
// list of its own, run at once. Either way point v is values[v] and the
// result does not depend on the thread count.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "cleggtune/analysis/run_record.h"
#include "cleggtune/exec/task_list.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct SweepPoint {
  double value = 0.0;  // the swept parameter
  RunRecord run;
};

struct Sweep {
  std::string name;       // k_cl | sample_time | noise | saturation
  std::string parameter;  // "K_Cl", "Ts (s)", ...: the axis label
  std::vector<SweepPoint> points;  // one per value, in the order given
};

// `smc_clegg` with each K_Cl of `values` (in [0, 1]).
void AddKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg,
                 const std::vector<double>& values, Sweep* sweep, TaskList* tasks);
Sweep RunKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg,
                  const std::vector<double>& values, int threads);

// `controller` at each sample time (s) of `values`.
void AddSampleTimeSweep(const Scenario& scenario, const ControllerConfig& controller,
                        const std::vector<double>& values, Sweep* sweep, TaskList* tasks);
Sweep RunSampleTimeSweep(const Scenario& scenario, const ControllerConfig& controller,
                         const std::vector<double>& values, int threads);

// `controller` with each position-noise standard deviation (m) of `values`.
void AddNoiseSweep(const Scenario& scenario, const ControllerConfig& controller,
                   const std::vector<double>& values, Sweep* sweep, TaskList* tasks);
Sweep RunNoiseSweep(const Scenario& scenario, const ControllerConfig& controller,
                    const std::vector<double>& values, int threads);

// `controller` with the input limits level * base for each level of
// `levels` (0: none, whatever limits the scenario had).
void AddSaturationSweep(const Scenario& scenario, const ControllerConfig& controller,
                        const std::vector<double>& levels, const std::array<double, kInputSize>& base,
                        Sweep* sweep, TaskList* tasks);
Sweep RunSaturationSweep(const Scenario& scenario, const ControllerConfig& controller,
                         const std::vector<double>& levels, const std::array<double, kInputSize>& base,
                         int threads);

}  // namespace cleggtune
