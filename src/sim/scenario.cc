#include "cleggtune/sim/scenario.h"

#include <cmath>
#include <sstream>
#include <type_traits>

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
  a->Visit("type", &type,
           Key().Choices({"inclined_square", "waypoints", "from_log"})
               .Doc("the reference path: the paper's square, the user's waypoints, or a recorded run's path"));
  a->Visit("side", &side, Key().Unit("m").In(Range::Positive()).Doc("side of the square (inclined_square)"));
  a->Visit("tilt_deg", &tilt_deg, Key().Unit("deg").Doc("tilt of edge 2 out of the horizontal plane (inclined_square)"));
  a->Visit("edge_time", &edge_time,
           Key().Unit("s").In(Range::Positive()).Doc("time per edge, constant speed (inclined_square)"));
  // The keys of the user's paths: omitted when unset, so that a written
  // inclined_square config is what it was before they existed.
  a->Visit("interpolation", &interpolation,
           Key().OmitDefault().Doc("how waypoints / a log's samples are joined; velocity from the same interpolant"));
  a->Visit("file", &file,
           Key().OmitDefault().Doc("CSV relative to the study file: waypoints t,x,y,z; from_log a simulate --out "
                                   "log (its hd columns) or t,x,y,z"));
  a->Visit("points", &points,
           Key().OmitDefault().Unit("s, m, m, m")
               .Doc("waypoints [t, x, y, z] of the end effector (absolute), t strictly increasing"));
  a->Check({"points", "file"}, [this]() -> std::string {
    if (type == "inclined_square" && (!points.empty() || !file.empty()))
      return "points and file belong to type waypoints or from_log, not " + type;
    return "";
  });
  a->Check({"file", "points"}, [this]() -> std::string {
    return !points.empty() && !file.empty() ? "give points or file, not both" : "";
  });
  a->Check({"type"}, [this]() -> std::string {
    if (type == "inclined_square" || !points.empty() || !file.empty()) return "";
    return type == "from_log" ? "type from_log needs a file (the recorded run)"
                              : "type waypoints needs points [[t, x, y, z], ...] or a file";
  });
  a->Check({"points"}, [this]() -> std::string {
    long row = -1;
    return points.empty() ? "" : WaypointsProblem(points, &row);
  });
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

// `limits:`: the list of 5 (per-input clip of U, the short form, as before)
// or a map that adds limits in the robot's units.
struct LimitsKeys {
  std::optional<Input>* input = nullptr;
  ActuatorLimits* actuator = nullptr;
  std::optional<Input>* ShortForm() { return input; }
  bool IsShortForm() const { return !actuator->IsSet(); }
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("input", input,
             Key().OmitDefault().In(Range::Positive()).Unit("m/s, rad/s x4")
                 .Doc("per-input clip |U_i| <= input_i of [u, omega, dth1..3] (what the list form gives)"));
    a->Visit("wheel_speed", &actuator->wheel_speed,
             Key().OmitDefault().In(Range::Positive()).Unit("rad/s")
                 .Doc("|omega_R|, |omega_L| <= it: (u, omega) scaled together (keeps the curvature)"));
    a->Visit("wheel_radius", &actuator->wheel_radius,
             Key().OmitDefault().In(Range::NonNegative()).Unit("m").Doc("wheel radius r (with wheel_speed)"));
    a->Visit("track_width", &actuator->track_width,
             Key().OmitDefault().In(Range::NonNegative()).Unit("m")
                 .Doc("distance between the wheels (with wheel_speed): omega_R,L = (u +- omega track_width / 2) / r"));
    // A scalar is the same limit for the three joints.
    bool scalar = false;
    if constexpr (std::is_same_v<Archive, config::ReadArchive>) {
      const yaml::ConfigNode joints = a->node()["joint_velocity"];
      if (joints.IsScalar()) {
        actuator->joint_velocity = Eigen::Vector3d::Constant(joints.AsDouble(Range::Positive()));
        scalar = true;
      }
    }
    if (!scalar) {
      a->Visit("joint_velocity", &actuator->joint_velocity,
               Key().OmitDefault().In(Range::Positive()).Unit("rad/s")
                   .Doc("|dtheta_i| <= it, each joint clipped (one number: the same for the three)"));
    }
    a->Check({"wheel_speed", "wheel_radius", "track_width"}, [this]() -> std::string {
      const bool geometry = actuator->wheel_radius > 0 || actuator->track_width > 0;
      if (!actuator->wheel_speed) return geometry ? "wheel_radius and track_width need wheel_speed" : "";
      if (!(actuator->wheel_radius > 0) || !(actuator->track_width > 0))
        return "wheel_speed needs wheel_radius > 0 and track_width > 0 (m)";
      return "";
    });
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
  // Symmetric saturation |U_i| <= limit_i, so each must be > 0. The list is
  // the short form; the map adds wheel-speed and joint-velocity limits.
  LimitsKeys limit_keys{&limits, &actuator_limits};
  a->Visit("limits", &limit_keys,
           Key().In(Range::Positive()).Unit("m/s, rad/s x4")
               .Doc("per-input saturation of U (a list of 5), or a map with input, wheel_speed, joint_velocity; null for none"));
}
CLEGGTUNE_SERIALIZE(Scenario);

bool Scenario::IsValid(std::string* error) const {
  std::string why;
  if (config::ValidateStruct(*this, "", &why)) return true;
  if (error) *error = why;
  return false;
}

}  // namespace cleggtune
