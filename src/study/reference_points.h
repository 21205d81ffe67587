// Private (study/): the reference's points of a study's user path, read from
// the file `reference.file` names (the task/ classes take points, never a
// file: they run on the robot).
#pragma once

#include "cleggtune/sim/scenario.h"
#include "schema/yaml_reader.h"

namespace cleggtune {

// For reference.type waypoints / from_log with a `file`: reads it (relative
// to the study file that names it) into reference.points and clears `file`,
// so the resolved config carries the path inline. Throws ConfigError naming
// the CSV file, its line and column. Also the rule of an absent
// `disturbances:` for these types: none (the paper's default pulse belongs
// to the paper's square).
void ResolveReferencePoints(const yaml::ConfigNode& root, Scenario* scenario);

}  // namespace cleggtune
