#include "cleggtune/sim/scenario.h"

#include <cmath>
#include <sstream>

#include "schema/archives.h"
#include "schema/json_archive.h"

namespace cleggtune {


bool IntegratorOptions::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "simulation.integrator", &why)) return true;
  if (error) *error = why;
  return false;
}

template <typename Archive>
void IntegratorOptions::Serialize(Archive* a) {
  a->Visit("method", &method, Key().Doc("the ODE solver between samples"));
  a->Visit("rtol", &rtol, Key().In(Range::Positive()).Doc("relative tolerance"));
  a->Visit("atol", &atol, Key().In(Range::Positive()).Doc("absolute tolerance"));
  a->Visit("max_steps", &max_steps, Key().In(Range::AtLeast(1)).Doc("internal steps allowed per sample interval"));
}
CLEGGTUNE_SERIALIZE(IntegratorOptions);

template <typename Archive>
void SimulationOptions::Serialize(Archive* a) {
  a->Visit("sample_time", &sample_time, Key().Unit("s").In(Range::Positive()).Doc("Ts, the control period"));
  // At least one sample: N = duration / Ts >= 1.
  a->Visit("duration", &duration,
           Key().Unit("s").In(Range::AtLeast(sample_time, "simulation.sample_time")).Doc("N = duration / Ts samples, a whole number"));
  // With the default duration, the offending key is the sample time.
  a->Check({"sample_time"}, [this]() -> std::string {
    if (duration >= sample_time) return "";
    return "must be <= simulation.duration (" + yaml::FormatNumber(duration) + "), got " +
           yaml::FormatNumber(sample_time);
  });
  a->Visit("divergence_error", &divergence_error,
           Key().Unit("m").In(Range::Positive()).Doc("a run stops as diverged when ||e|| exceeds it"));
  a->Visit("max_samples", &max_samples,
           Key().In(Range::AtLeast(1)).Doc("N above this is an error (guards against absurd durations)"));
  a->Visit("integrator", &integrator, Key().Flow().Doc("how the plant is integrated between samples"));
  // N = duration / Ts must be a whole number the run can honour (a duration
  // of 1e17 s once ran one sample and reported all metrics 0 as "ok"); it is
  // reported at the key written in the file being read.
  a->Check({"duration", "sample_time", "max_samples"}, [this] { return SampleCountError(); });
}
CLEGGTUNE_SERIALIZE(SimulationOptions);

long SimulationOptions::NumSamples() const {
  // N = duration / Ts, rounded so that 40 / 0.01 gives 4000 and not 3999.
  const double n = std::floor(duration / sample_time + 1e-9);
  return n >= 0 && n <= static_cast<double>(max_samples) ? static_cast<long>(n) : 0;
}

std::string SimulationOptions::SampleCountError() const {
  std::ostringstream why;
  why.precision(10);
  if (!(sample_time > 0) || !std::isfinite(sample_time) || !std::isfinite(duration)) {
    why << "duration " << duration << " s and sample_time " << sample_time << " s must be finite and > 0";
    return why.str();
  }
  const double ratio = duration / sample_time;
  if (!std::isfinite(ratio) || ratio > static_cast<double>(max_samples) * (1 + 1e-9)) {
    why << "duration " << duration << " s at sample_time " << sample_time << " s is " << ratio
        << " samples, more than simulation.max_samples (" << max_samples << ")";
    return why.str();
  }
  const double n = std::round(ratio);
  if (n < 1) {
    why << "duration " << duration << " s is shorter than one sample_time (" << sample_time << " s)";
    return why.str();
  }
  // A ratio off a whole number by more than round-off would drop (or invent)
  // part of a sample: say so rather than simulate a different duration.
  if (std::abs(ratio - n) > 1e-9 * std::max(1.0, n)) {
    why << "duration " << duration << " s is not a whole number of sample times (" << sample_time
        << " s): " << ratio << " samples; use e.g. duration " << std::floor(ratio) * sample_time
        << " or " << std::ceil(ratio) * sample_time;
    return why.str();
  }
  return "";
}

bool SimulationOptions::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "simulation", &why)) return true;
  if (error) *error = why;
  return false;
}

template <typename Archive>
void ReferenceOptions::Serialize(Archive* a) {
  // Only the paper's square exists so far ("later: waypoints").
  a->Visit("type", &type, Key().Choices({"inclined_square"}).Doc("the reference path"));
  a->Visit("side", &side, Key().Unit("m").In(Range::Positive()).Doc("side of the square"));
  a->Visit("tilt_deg", &tilt_deg, Key().Unit("deg").Doc("tilt of edge 2 out of the horizontal plane"));
  a->Visit("edge_time", &edge_time, Key().Unit("s").In(Range::Positive()).Doc("time per edge (constant speed)"));
}
CLEGGTUNE_SERIALIZE(ReferenceOptions);

bool ReferenceOptions::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "reference", &why)) return true;
  if (error) *error = why;
  return false;
}

template <typename Archive>
void Disturbance::Serialize(Archive* a) {
  a->Visit("start", &start, Key().Unit("s").Doc("window [start, end) in which `input` is added to U"));
  // [start, end): end == start is an empty window, not an error.
  a->Visit("end", &end, Key().Unit("s").In(Range::AtLeast(start, "start")).Doc("end of the window (excluded)"));
  a->Check({"start"}, [this]() -> std::string {
    if (end >= start) return "";
    return "must be <= end (" + yaml::FormatNumber(end) + "), got " + yaml::FormatNumber(start);
  });
  a->Visit("input", &input, Key().Unit("m/s, rad/s x4").Doc("added to the applied input [u, omega, dth1, dth2, dth3]"));
}
CLEGGTUNE_SERIALIZE(Disturbance);

template <typename Archive>
void NoiseOptions::Serialize(Archive* a) {
  a->Visit("position_std", &position_std,
           Key().Unit("m").In(Range::NonNegative()).Doc("std of Gaussian noise on the measured h_ee"));
  a->Visit("seed", &seed, Key().Doc("seed of the noise (std::mt19937_64)"));
}
CLEGGTUNE_SERIALIZE(NoiseOptions);

namespace {

// The `initial_state:` map over the State vector q0.
struct InitialStateKeys {
  State* q = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("x", &(*q)[kX], Key().Unit("m").Doc("platform position (the point a ahead of the wheel axis)"));
    a->Visit("y", &(*q)[kY], Key().Unit("m").Doc("platform position"));
    a->Visit("psi", &(*q)[kPsi], Key().Unit("rad").Doc("platform heading"));
    a->Visit("u", &(*q)[kU], Key().Unit("m/s").Doc("linear velocity"));
    a->Visit("omega", &(*q)[kOmega], Key().Unit("rad/s").Doc("angular velocity"));
    Eigen::Vector3d theta = q->segment<3>(kTheta1);
    a->Visit("theta", &theta, Key().Unit("rad").Doc("arm joints theta1..3"));
    q->segment<3>(kTheta1) = theta;  // a reader's value
  }
};

// The `plant:` block: the manipulator's parameters and q0.
struct PlantKeys {
  ManipulatorParameters* p = nullptr;
  State* q0 = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    p->Serialize(a);
    InitialStateKeys q{q0};
    a->Visit("initial_state", &q, Key().Flow().Unit("m, rad, m/s, rad/s").Doc("q0 = [x, y, psi, u, omega, theta1..3]"));
  }
};

}  // namespace

template <typename Archive>
void Scenario::Serialize(Archive* a) {
  PlantKeys plant_keys{&plant, &initial_state};
  // `include` is consumed by composition; accepted for its "did you mean".
  a->Visit("plant", &plant_keys,
           Key().AlsoAllowed({"include"}).Doc("the mobile manipulator (or the path of a file with a top-level plant: block)"));
  a->Visit("simulation", &simulation, Key().Doc("sampling, duration and integrator"));
  a->Visit("reference", &reference, Key().Doc("the reference path"));
  a->Visit("disturbances", &disturbances, Key().Doc("inputs added on time windows; [] for none"));
  a->Visit("noise", &noise, Key().Flow().Doc("measurement noise on h_ee"));
  // Symmetric saturation |U_i| <= limit_i, so each must be > 0.
  a->Visit("limits", &limits,
           Key().In(Range::Positive()).Unit("m/s, rad/s x4").Doc("per-input saturation of U; null for none"));
}
CLEGGTUNE_SERIALIZE(Scenario);

bool Scenario::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "", &why)) return true;
  if (error) *error = why;
  return false;
}

}  // namespace cleggtune
