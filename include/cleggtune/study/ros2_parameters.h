// The ROS 2 parameter file of one controller (`cleggtune pick --ros2-params
// NODE` writes it; docs/deploy.md): everything the law and its task need,
//
//   NODE:
//     ros__parameters:
//       controller_name: SMC+Clegg        # the study's controllers[].name
//       controller_type: smc_clegg        # controllers[].type
//       lambda1: 18.4640453908            # every key of that type, as in controllers[]
//       ...
//       sample_time: 0.01                 # simulation.sample_time, the law's Ts
//       plant: {l1: 0.4, ..., b: 0.13, initial_state: {x: 0.0, ..., theta: [...]}}  # the study's key paths
//       reference: {type: inclined_square, side: 1.0, ...}
//       limits: [...]                     # only when the study saturates U
//
// read back into the study it describes. ROS 2 names nested maps with dots,
// so `plant.l1: 0.4` directly under ros__parameters is the same parameter
// as `plant: {l1: 0.4}`; both are read.
#pragma once

#include <string>

#include "cleggtune/study/study_config.h"

namespace cleggtune {

// Whether `path` holds a YAML map one of whose values has the key
// `ros__parameters` (a ROS 2 parameter file; a study file never has one).
// False for a file that cannot be read or parsed. Never throws.
bool LooksLikeRos2ParameterFile(const std::string& path);

// The study the file describes: its one controller (named controller_name,
// or its type when the file has none), sample_time as
// simulation.sample_time, the plant geometry l1, l2, l3, lm, a, b,
// plant.initial_state (from which the reference starts, by forward
// kinematics), the reference and the limits; every other key at its default
// (the study is named after the node). controller_type, every key of that
// type, sample_time and the geometry are required; the others default when
// absent. Throws ConfigError naming the file, line and parameter for a
// file of another shape, an unknown parameter ("did you mean"), a missing
// one, a value of the wrong type or outside its range (the checks of a
// study file).
StudyConfig ReadRos2ParameterFile(const std::string& path);

}  // namespace cleggtune
