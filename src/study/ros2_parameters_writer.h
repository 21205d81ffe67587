// The writer of the ROS 2 parameter file (cleggtune/study/ros2_parameters.h),
// beside its reader so that the two keep one format.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/study/study_config.h"

namespace cleggtune {

// NODE: {ros__parameters: {controller_name, controller_type, <every key of
// the type>, sample_time, plant geometry and initial_state,
// reference.*, limits (when set)}} for `controller` on `study`'s task.
// Doubles always carry a '.' or an exponent (ROS 2 types a parameter from
// its YAML literal), integers none; every number is the shortest text that
// reads back to the same bits; units are trailing comments. `comment_lines`
// (without '#') head the file. `node` is written as given (the caller checks
// that it is a ROS 2 node name). Throws std::invalid_argument for an
// unregistered controller type.
std::string Ros2ParameterYaml(const StudyConfig& study, const ControllerConfig& controller, const std::string& node,
                              const std::vector<std::string>& comment_lines);

}  // namespace cleggtune
