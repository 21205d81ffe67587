// The C API of cleggtune/runtime.h but the loader (cleggtune_controller_load
// reads YAML: app/runtime_loader.cc, in the main library).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include "cleggtune/common/number_format.h"
#include "cleggtune/runtime.h"
#include "cleggtune/runtime/measured_step.h"
#include "runtime/runtime_controller.h"

namespace cleggtune {
namespace {

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// q as the C API gives it (x, y, psi, theta1..3) in the simulator's state
// vector (u, omega are not read by the kinematics).
State StateOf(const double q[6]) {
  State s = State::Zero();
  s[kX] = q[0];
  s[kY] = q[1];
  s[kPsi] = q[2];
  s[kTheta1] = q[3];
  s[kTheta2] = q[4];
  s[kTheta3] = q[5];
  return s;
}

int Finish(const Input& U, double command[5]) {
  if (!U.allFinite()) {
    std::fill(command, command + kInputSize, 0.0);
    return CLEGGTUNE_NON_FINITE_OUTPUT;
  }
  for (int i = 0; i < kInputSize; ++i) command[i] = U[i];
  return CLEGGTUNE_OK;
}

}  // namespace

void CopyMessage(const std::string& message, char* error, std::size_t error_size) noexcept {
  if (!error || error_size == 0) return;
  const std::size_t n = std::min(message.size(), error_size - 1);
  std::memcpy(error, message.data(), n);
  error[n] = '\0';
}

cleggtune_controller* CreateRuntimeController(const RuntimeSpec& spec, std::string* error) noexcept {
  try {
    std::string why;
    if (!(spec.sample_time > 0) || !std::isfinite(spec.sample_time)) {
      *error = "sample time = " + YamlNumber(spec.sample_time) + " must be > 0 and finite (s)";
      return nullptr;
    }
    if (!CheckControllerConfig(spec.controller, &why) || !CheckManipulatorParameters(spec.plant, &why) ||
        !CheckReferenceOptions(spec.reference, &why)) {
      *error = why;
      return nullptr;
    }
    if (spec.limits && !(spec.limits->array() > 0).all()) {
      *error = "limits must be > 0 (one per input: u, omega, theta1_dot, theta2_dot, theta3_dot)";
      return nullptr;
    }
    if (const ActuatorLimits& a = spec.actuator; a.IsSet()) {
      if (a.wheel_speed && !(*a.wheel_speed > 0 && a.wheel_radius > 0 && a.track_width > 0 &&
                             std::isfinite(*a.wheel_speed) && std::isfinite(a.wheel_radius) &&
                             std::isfinite(a.track_width))) {
        *error = "wheel_speed needs wheel_speed, wheel_radius and track_width > 0 and finite";
        return nullptr;
      }
      if (a.joint_velocity && !(a.joint_velocity->array() > 0).all()) {
        *error = "joint_velocity limits must be > 0 (rad/s, one per joint)";
        return nullptr;
      }
    }
    if (!spec.reference_start.allFinite()) {
      *error = "the reference's start point must be finite";
      return nullptr;
    }
    std::unique_ptr<const Controller> law = MakeController(spec.controller, spec.sample_time);
    return new cleggtune_controller(std::move(law), spec);
  } catch (const std::bad_alloc&) {
    *error = "out of memory";
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown error";
  }
  return nullptr;
}

}  // namespace cleggtune

using cleggtune::Input;
using cleggtune::TaskVector;

extern "C" {

int cleggtune_controller_step(cleggtune_controller* c, const double q[6], const double h_ref[3],
                              const double v_ref[3], double command[5]) {
  if (!command) return CLEGGTUNE_NULL_ARGUMENT;
  if (!c || !q || !h_ref || !v_ref) {
    std::fill(command, command + cleggtune::kInputSize, 0.0);
    return CLEGGTUNE_NULL_ARGUMENT;
  }
  if (!cleggtune::AllFinite(q, 6) || !cleggtune::AllFinite(h_ref, 3) || !cleggtune::AllFinite(v_ref, 3)) {
    std::fill(command, command + cleggtune::kInputSize, 0.0);
    return CLEGGTUNE_NON_FINITE_INPUT;
  }
  const cleggtune::MeasuredSample m = cleggtune::StepAtMeasurement(
      *c->law, c->state, c->plant, cleggtune::StateOf(q), Eigen::Map<const TaskVector>(h_ref),
      Eigen::Map<const TaskVector>(v_ref), nullptr, c->has_limits ? &c->limits : nullptr, &c->actuator);
  return cleggtune::Finish(m.output.U, command);
}

int cleggtune_controller_step_error(cleggtune_controller* c, const double q[6], const double e[3],
                                    const double v_ref[3], double command[5]) {
  if (!command) return CLEGGTUNE_NULL_ARGUMENT;
  if (!c || !q || !e || !v_ref) {
    std::fill(command, command + cleggtune::kInputSize, 0.0);
    return CLEGGTUNE_NULL_ARGUMENT;
  }
  if (!cleggtune::AllFinite(q, 6) || !cleggtune::AllFinite(e, 3) || !cleggtune::AllFinite(v_ref, 3)) {
    std::fill(command, command + cleggtune::kInputSize, 0.0);
    return CLEGGTUNE_NON_FINITE_INPUT;
  }
  const cleggtune::ControlOutput out = cleggtune::StepOnMeasuredError(
      *c->law, c->state, c->plant, cleggtune::StateOf(q), Eigen::Map<const TaskVector>(e),
      Eigen::Map<const TaskVector>(v_ref), c->has_limits ? &c->limits : nullptr, &c->actuator);
  return cleggtune::Finish(out.U, command);
}

void cleggtune_controller_reference(const cleggtune_controller* c, double t, double h_ref[3], double v_ref[3]) {
  if (!c) return;
  const cleggtune::ReferenceSample r = c->reference.At(t);
  for (int i = 0; i < 3; ++i) {
    if (h_ref) h_ref[i] = r.position[i];
    if (v_ref) v_ref[i] = r.velocity[i];
  }
}

void cleggtune_controller_reset(cleggtune_controller* c) {
  if (c) c->law->ResetState(c->state);
}

double cleggtune_controller_sample_time(const cleggtune_controller* c) { return c ? c->law->sample_time() : 0.0; }

void cleggtune_controller_free(cleggtune_controller* c) { delete c; }

void cleggtune_controller_params_init(cleggtune_controller_params* p) {
  if (!p) return;
  const cleggtune::RuntimeSpec spec;
  cleggtune::ControllerConfig c;  // the paper's gains
  std::memset(p, 0, sizeof *p);
  p->type = "smc_clegg";
  p->lambda1 = c.lambda1;
  p->k_d = c.k_d;
  p->delta = c.delta;
  p->k_cl = c.k_cl;
  p->pole = c.pole;
  p->gamma = c.gamma;
  p->k1 = c.k1;
  p->k2 = c.k2;
  p->reset_filter_window = c.reset_filter_window;
  p->sigma_min = c.sigma_min;
  p->damping = c.damping;
  p->sample_time = spec.sample_time;
  p->l1 = spec.plant.l1;
  p->l2 = spec.plant.l2;
  p->l3 = spec.plant.l3;
  p->lm = spec.plant.lm;
  p->a = spec.plant.a;
  p->b = spec.plant.b;
  p->has_limits = 0;
  p->reset_dwell = c.reset_dwell;
  p->reset_deadband = c.reset_deadband;
  p->side = spec.reference.side;
  p->tilt_deg = spec.reference.tilt_deg;
  p->edge_time = spec.reference.edge_time;
}

cleggtune_controller* cleggtune_controller_create(const cleggtune_controller_params* p, char* error,
                                                  size_t error_size) {
  std::string why;
  cleggtune_controller* c = nullptr;
  try {
    if (!p || !p->type) {
      cleggtune::CopyMessage("no parameters (or no type)", error, error_size);
      return nullptr;
    }
    cleggtune::RuntimeSpec spec;
    cleggtune::ControllerConfig& k = spec.controller;
    k.name = p->type;
    k.type = p->type;
    k.lambda1 = p->lambda1;
    k.k_d = p->k_d;
    k.delta = p->delta;
    k.k_cl = p->k_cl;
    k.pole = p->pole;
    k.gamma = p->gamma;
    k.k1 = p->k1;
    k.k2 = p->k2;
    k.reset_filter_window = p->reset_filter_window;
    k.sigma_min = p->sigma_min;
    k.damping = p->damping;
    k.reset_dwell = p->reset_dwell;
    k.reset_deadband = p->reset_deadband;
    spec.sample_time = p->sample_time;
    spec.plant.l1 = p->l1;
    spec.plant.l2 = p->l2;
    spec.plant.l3 = p->l3;
    spec.plant.lm = p->lm;
    spec.plant.a = p->a;
    spec.plant.b = p->b;
    if (p->has_limits) spec.limits = Eigen::Map<const Input>(p->limits);
    if (p->wheel_speed_limit > 0) {
      spec.actuator.wheel_speed = p->wheel_speed_limit;
      spec.actuator.wheel_radius = p->wheel_radius;
      spec.actuator.track_width = p->track_width;
    }
    if (p->joint_velocity_limit[0] > 0 || p->joint_velocity_limit[1] > 0 || p->joint_velocity_limit[2] > 0)
      spec.actuator.joint_velocity = Eigen::Map<const Eigen::Vector3d>(p->joint_velocity_limit);
    if (p->points && p->point_count > 0) {
      spec.reference.type = "waypoints";
      if (p->interpolation < 0 || p->interpolation > 2) {
        cleggtune::CopyMessage("interpolation must be 0 (pchip), 1 (linear) or 2 (cubic)", error, error_size);
        return nullptr;
      }
      spec.reference.interpolation = static_cast<cleggtune::ReferenceInterpolation>(p->interpolation);
      spec.reference.points.resize(p->point_count);
      for (size_t i = 0; i < p->point_count; ++i)
        for (int j = 0; j < 4; ++j) spec.reference.points[i][static_cast<std::size_t>(j)] = p->points[4 * i + j];
    }
    spec.reference.side = p->side;
    spec.reference.tilt_deg = p->tilt_deg;
    spec.reference.edge_time = p->edge_time;
    spec.reference_start = Eigen::Map<const TaskVector>(p->reference_start);
    c = cleggtune::CreateRuntimeController(spec, &why);
  } catch (...) {
    why = "out of memory";
  }
  if (!c) cleggtune::CopyMessage(why, error, error_size);
  return c;
}

}  // extern "C"
