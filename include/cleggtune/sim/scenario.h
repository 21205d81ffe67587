// Everything that defines a closed-loop experiment except the controller:
// plant, sampling, integrator, reference, disturbances, noise, input limits
// (SPEC §3, §5). Plain structs with the paper's defaults.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/model/parameters.h"
#include "cleggtune/runtime/actuator_limits.h"
#include "cleggtune/task/reference.h"

namespace cleggtune {

enum class IntegratorMethod {
  kAdams,  // CVODE Adams-Moulton (default, as the design asks)
  kBdf,    // CVODE BDF
  kErk,    // in-house Dormand-Prince 5(4), a step size per batch member
};
template <>
struct EnumTable<IntegratorMethod> {
  static constexpr EnumEntry<IntegratorMethod> kEntries[] = {
      {IntegratorMethod::kAdams, "adams", "CVODE Adams-Moulton, restarted at every sample"},
      {IntegratorMethod::kBdf, "bdf", "CVODE BDF, restarted at every sample"},
      {IntegratorMethod::kErk, "erk", "Dormand-Prince 5(4), in-house, a step size per batch member: one-step, fastest here"},
  };
};

struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::kAdams;
  double rtol = 1e-8;
  double atol = 1e-10;
  long max_steps = 100000;  // per sample interval
  bool IsValid(std::string* error) const;
  bool operator==(const IntegratorOptions&) const = default;
  template <typename Archive>
  void Serialize(Archive* a);
};

struct SimulationOptions {
  double sample_time = 0.01;      // Ts (s)
  double duration = 40.0;         // s; N = duration / Ts samples, a whole number
  double divergence_error = 2.0;  // m: ||e|| beyond this stops the run as diverged
  // Upper bound on N: a duration or sample time that asks for more samples
  // is an error, not a run that silently does something else.
  long max_samples = 100000000;
  IntegratorOptions integrator;
  // N; meaningful when SampleCountError() is empty.
  long NumSamples() const;
  // Why N = duration / Ts cannot be honoured ("" when it can): not a whole
  // number of samples, fewer than 1, more than max_samples, or not finite.
  std::string SampleCountError() const;
  bool IsValid(std::string* error) const;
  template <typename Archive>
  void Serialize(Archive* a);
};

// Added to the applied input U on [start, end).
struct Disturbance {
  double start = 15.0;
  double end = 15.5;
  Input input = (Input() << 0.3, 0.5, 0.3, -0.3, 0.3).finished();
  template <typename Archive>
  void Serialize(Archive* a);
};

struct NoiseOptions {
  double position_std = 0.0;  // m, Gaussian noise on the measured h_ee
  std::uint64_t seed = 1;
  template <typename Archive>
  void Serialize(Archive* a);
};

struct Scenario {
  std::string name = "paper";
  ManipulatorParameters plant;
  State initial_state = (State() << 0, 0, 0, 0, 0, 0, 0.7853981633974483, -1.5707963267948966)
                            .finished();
  SimulationOptions simulation;
  ReferenceOptions reference;
  std::vector<Disturbance> disturbances{Disturbance{}};
  NoiseOptions noise;
  // Per-input saturation of the controller output [u, omega, dth1, dth2, dth3]
  // (symmetric, > 0); none by default.
  std::optional<Input> limits;
  // The native-unit limits of the map form (none by default).
  ActuatorLimits actuator_limits;

  bool IsValid(std::string* error) const;
  // Every key but `name` and `controllers` (StudyConfig adds those).
  template <typename Archive>
  void Serialize(Archive* a);
};

}  // namespace cleggtune
