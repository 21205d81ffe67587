// cleggtune_controller_load (cleggtune/runtime.h): a study file through the
// study reader (a YAML reader: the main library, not the runtime), then the
// runtime's own construction from plain data. Not real-time.
#include <exception>
#include <stdexcept>
#include <string>

#include "cleggtune/model/kinematics.h"
#include "cleggtune/runtime.h"
#include "cleggtune/study/ros2_parameters.h"
#include "cleggtune/study/study_config.h"
#include "runtime/runtime_controller.h"

namespace cleggtune {
namespace {

// What the runtime needs of a study: the named controller (empty: the
// first), the sample time, the plant's geometry, the limits and the
// reference from the initial end-effector position, as the simulator
// builds them.
RuntimeSpec SpecOf(const StudyConfig& study, const std::string& controller_name) {
  if (study.controllers.empty()) throw std::invalid_argument(study.path + ": the study has no controllers");
  const ControllerConfig* chosen = &study.controllers.front();
  if (!controller_name.empty()) {
    chosen = nullptr;
    std::string names;
    for (const ControllerConfig& c : study.controllers) {
      if (c.name == controller_name) chosen = &c;
      names += (names.empty() ? "" : ", ") + c.name;
    }
    if (!chosen)
      throw std::invalid_argument(study.path + ": no controller named '" + controller_name + "' (it has " + names +
                                  ")");
  }
  const Scenario& sc = study.scenario;
  RuntimeSpec spec;
  spec.controller = *chosen;
  spec.sample_time = sc.simulation.sample_time;
  spec.plant = sc.plant;
  spec.limits = sc.limits;
  spec.actuator = sc.actuator_limits;
  spec.reference = sc.reference;
  spec.reference_start = ForwardKinematics<double>(sc.plant, sc.initial_state);
  return spec;
}

}  // namespace
}  // namespace cleggtune

extern "C" cleggtune_controller* cleggtune_controller_load(const char* study_path, const char* controller_name,
                                                           char* error, size_t error_size) {
  std::string why;
  try {
    if (!study_path) {
      cleggtune::CopyMessage("no study path", error, error_size);
      return nullptr;
    }
    // A study file (picked.yaml, ...) or the ROS 2 parameter file `pick`
    // writes, told apart by content: two readers, one StudyConfig.
    const cleggtune::StudyConfig study = cleggtune::LooksLikeRos2ParameterFile(study_path)
                                             ? cleggtune::ReadRos2ParameterFile(study_path)
                                             : cleggtune::LoadStudyConfig(study_path);
    const cleggtune::RuntimeSpec spec = cleggtune::SpecOf(study, controller_name ? controller_name : "");
    if (cleggtune_controller* c = cleggtune::CreateRuntimeController(spec, &why)) return c;
    why = std::string(study_path) + ": " + why;
  } catch (const std::exception& e) {
    why = e.what();
  } catch (...) {
    why = "unknown error";
  }
  cleggtune::CopyMessage(why, error, error_size);
  return nullptr;
}
