#include "cleggtune/sim/scenario.h"

#include <cmath>
#include <sstream>

namespace cleggtune {

const char* ToString(IntegratorMethod method) {
  switch (method) {
    case IntegratorMethod::kAdams: return "adams";
    case IntegratorMethod::kBdf: return "bdf";
    case IntegratorMethod::kErk: return "erk";
  }
  return "?";
}

bool ParseIntegratorMethod(const std::string& name, IntegratorMethod* method) {
  if (name == "adams") *method = IntegratorMethod::kAdams;
  else if (name == "bdf") *method = IntegratorMethod::kBdf;
  else if (name == "erk") *method = IntegratorMethod::kErk;
  else return false;
  return true;
}

namespace {
bool Finish(std::ostringstream& why, std::string* error) {
  const std::string s = why.str();
  if (s.empty()) return true;
  if (error) *error = s.substr(0, s.size() - 2);
  return false;
}
}  // namespace

bool IntegratorOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  if (!(rtol > 0)) why << "simulation.integrator.rtol = " << rtol << " must be > 0; ";
  if (!(atol > 0)) why << "simulation.integrator.atol = " << atol << " must be > 0; ";
  if (max_steps < 1) why << "simulation.integrator.max_steps = " << max_steps << " must be >= 1; ";
  return Finish(why, error);
}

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
  std::ostringstream why;
  if (!(sample_time > 0) || !std::isfinite(sample_time))
    why << "simulation.sample_time = " << sample_time << " must be > 0; ";
  else if (!(duration >= sample_time) || !std::isfinite(duration))
    why << "simulation.duration = " << duration << " must be >= sample_time (" << sample_time << "); ";
  else if (const std::string n = SampleCountError(); !n.empty())
    why << "simulation: " << n << "; ";
  if (max_samples < 1) why << "simulation.max_samples = " << max_samples << " must be >= 1; ";
  if (!(divergence_error > 0))
    why << "simulation.divergence_error = " << divergence_error << " must be > 0; ";
  std::string sub;
  if (!integrator.IsValid(&sub)) why << sub << "; ";
  return Finish(why, error);
}

bool ReferenceOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  if (type != "inclined_square") why << "reference.type = '" << type << "' must be inclined_square; ";
  if (!(side > 0) || !std::isfinite(side)) why << "reference.side = " << side << " must be > 0; ";
  if (!std::isfinite(tilt_deg)) why << "reference.tilt_deg = " << tilt_deg << " must be finite; ";
  if (!(edge_time > 0) || !std::isfinite(edge_time))
    why << "reference.edge_time = " << edge_time << " must be > 0; ";
  return Finish(why, error);
}

bool Scenario::IsValid(std::string* error) const {
  std::ostringstream why;
  std::string sub;
  if (!plant.IsValid(&sub)) why << sub << "; ";
  if (!simulation.IsValid(&sub)) why << sub << "; ";
  if (!reference.IsValid(&sub)) why << sub << "; ";
  for (std::size_t i = 0; i < disturbances.size(); ++i) {
    const auto& d = disturbances[i];
    if (!(d.end >= d.start))
      why << "disturbances[" << i << "]: end = " << d.end << " must be >= start = " << d.start << "; ";
    if (!d.input.allFinite()) why << "disturbances[" << i << "].input must be finite; ";
  }
  if (!(noise.position_std >= 0)) why << "noise.position_std = " << noise.position_std << " must be >= 0; ";
  if (limits && !((limits->array() > 0).all()))
    why << "limits must all be > 0; ";
  if (!initial_state.allFinite()) why << "plant.initial_state must be finite; ";
  return Finish(why, error);
}

}  // namespace cleggtune
