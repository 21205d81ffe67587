#include "cleggtune/analysis/sweeps.h"

#include <functional>
#include <memory>

#include "analysis/analysis_codec.h"

namespace cleggtune {
namespace {

// One run per value, each on the scenario and controller as `apply` changes
// them for that value.
void AddParameterSweep(const Scenario& scenario, const ControllerConfig& controller, const std::string& name,
                       const std::string& parameter, const std::vector<double>& values,
                       const std::function<void(Scenario&, ControllerConfig&, double)>& apply, Sweep* sweep,
                       TaskList* tasks) {
  sweep->name = name;
  sweep->parameter = parameter;
  sweep->points.assign(values.size(), SweepPoint{});
  for (std::size_t v = 0; v < values.size(); ++v) {
    SweepPoint* point = &sweep->points[v];
    point->value = values[v];
    Scenario s = scenario;
    ControllerConfig c = controller;
    apply(s, c, values[v]);
    tasks->Add(
        name + " sweep",
        [point, s, c] {
          const ClosedLoop loop(s);
          point->run = ToRecord(ToString(s.plant.platform), loop.Run(c));
        },
        [point](ByteCodec& codec) { Code(codec, point->run); });
  }
}

template <typename AddFn>
Sweep RunNow(int threads, AddFn add) {
  Sweep sweep;
  TaskList tasks;
  add(&sweep, &tasks);
  tasks.Run(threads);
  return sweep;
}

}  // namespace

void AddKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg, const std::vector<double>& values,
                 Sweep* sweep, TaskList* tasks) {
  sweep->name = "k_cl";
  sweep->parameter = "K_Cl";
  sweep->points.assign(values.size(), SweepPoint{});
  // Only the controller changes: one loop serves every run.
  const auto loop = std::make_shared<const ClosedLoop>(scenario);
  const std::string platform = ToString(scenario.plant.platform);
  for (std::size_t v = 0; v < values.size(); ++v) {
    SweepPoint* point = &sweep->points[v];
    point->value = values[v];
    ControllerConfig c = smc_clegg;
    c.k_cl = values[v];
    tasks->Add(
        "K_Cl sweep", [point, loop, platform, c] { point->run = ToRecord(platform, loop->Run(c)); },
        [point](ByteCodec& codec) { Code(codec, point->run); });
  }
}

Sweep RunKclSweep(const Scenario& scenario, const ControllerConfig& smc_clegg, const std::vector<double>& values,
                  int threads) {
  return RunNow(threads, [&](Sweep* s, TaskList* t) { AddKclSweep(scenario, smc_clegg, values, s, t); });
}

void AddSampleTimeSweep(const Scenario& scenario, const ControllerConfig& controller,
                        const std::vector<double>& values, Sweep* sweep, TaskList* tasks) {
  AddParameterSweep(
      scenario, controller, "sample_time", "Ts (s)", values,
      [](Scenario& s, ControllerConfig&, double v) { s.simulation.sample_time = v; }, sweep, tasks);
}

Sweep RunSampleTimeSweep(const Scenario& scenario, const ControllerConfig& controller,
                         const std::vector<double>& values, int threads) {
  return RunNow(threads, [&](Sweep* s, TaskList* t) { AddSampleTimeSweep(scenario, controller, values, s, t); });
}

void AddNoiseSweep(const Scenario& scenario, const ControllerConfig& controller, const std::vector<double>& values,
                   Sweep* sweep, TaskList* tasks) {
  AddParameterSweep(
      scenario, controller, "noise", "position noise std (m)", values,
      [](Scenario& s, ControllerConfig&, double v) { s.noise.position_std = v; }, sweep, tasks);
}

Sweep RunNoiseSweep(const Scenario& scenario, const ControllerConfig& controller, const std::vector<double>& values,
                    int threads) {
  return RunNow(threads, [&](Sweep* s, TaskList* t) { AddNoiseSweep(scenario, controller, values, s, t); });
}

void AddSaturationSweep(const Scenario& scenario, const ControllerConfig& controller,
                        const std::vector<double>& levels, const std::array<double, kInputSize>& base,
                        Sweep* sweep, TaskList* tasks) {
  AddParameterSweep(
      scenario, controller, "saturation", "saturation level", levels,
      [base](Scenario& s, ControllerConfig&, double level) {
        if (level > 0) {
          Input limits;
          for (int i = 0; i < kInputSize; ++i) limits[i] = level * base[static_cast<std::size_t>(i)];
          s.limits = limits;
        } else {
          s.limits.reset();
        }
      },
      sweep, tasks);
}

Sweep RunSaturationSweep(const Scenario& scenario, const ControllerConfig& controller,
                         const std::vector<double>& levels, const std::array<double, kInputSize>& base,
                         int threads) {
  return RunNow(threads,
                [&](Sweep* s, TaskList* t) { AddSaturationSweep(scenario, controller, levels, base, s, t); });
}

}  // namespace cleggtune
