// Private (runtime/ and the loaders above it): the C API's controller and
// the plain data it is made from. A loader (app/runtime_loader.cc reads a
// study file) fills a RuntimeSpec; CreateRuntimeController builds the
// handle the C functions of cleggtune/runtime.h take.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "cleggtune/control/controller.h"
#include "cleggtune/model/parameters.h"
#include "cleggtune/runtime.h"
#include "cleggtune/runtime/actuator_limits.h"
#include "cleggtune/task/reference.h"

namespace cleggtune {

// Everything a runtime controller is made of.
struct RuntimeSpec {
  ControllerConfig controller;
  double sample_time = 0.01;  // s
  ManipulatorParameters plant;  // the geometry J is formed from (the dynamics are not read)
  std::optional<Input> limits;  // per-input saturation of the command
  ActuatorLimits actuator;      // wheel-speed and joint-velocity limits (unset: none)
  ReferenceOptions reference;
  TaskVector reference_start = TaskVector::Zero();  // hd(0), m
};

// The handle, or nullptr with the reason in *error (plain checks, no
// schema reader: CheckControllerConfig, CheckManipulatorParameters,
// CheckReferenceOptions, Ts > 0 and finite, limits > 0). Not real-time.
cleggtune_controller* CreateRuntimeController(const RuntimeSpec& spec, std::string* error) noexcept;

// `message` into the caller's buffer, truncated and NUL-terminated (nothing
// when error is null or error_size is 0).
void CopyMessage(const std::string& message, char* error, std::size_t error_size) noexcept;

}  // namespace cleggtune

// Defined here (in the global namespace, as the C header declares it) for
// the runtime's own files.
struct cleggtune_controller {
  cleggtune_controller(std::unique_ptr<const cleggtune::Controller> law_in, const cleggtune::RuntimeSpec& spec)
      : law(std::move(law_in)),
        state(law->MakeState()),
        plant(spec.plant),
        has_limits(spec.limits.has_value()),
        limits(spec.limits.value_or(cleggtune::Input::Zero())),
        actuator(spec.actuator),
        reference(spec.reference, spec.reference_start) {}

  std::unique_ptr<const cleggtune::Controller> law;
  cleggtune::ControllerState state;  // allocated here, once
  cleggtune::ManipulatorParameters plant;
  bool has_limits;
  cleggtune::Input limits;
  cleggtune::ActuatorLimits actuator;
  cleggtune::Reference reference;  // any reference type of a study
};
