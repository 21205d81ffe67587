// Private: reading the `from:` file of a recipe's robust.plant_uncertainty.
#pragma once

#include "cleggtune/tuning/robust.h"
#include "schema/yaml_reader.h"

namespace cleggtune::tuning {

// Reads the identified.yaml that `from_node` names (relative to its file):
// its plant.B becomes the mean and its identification.covariance (6 rows of
// 6 numbers) the covariance; `from` is cleared and `source` set. A file
// without a covariance, marked `usable: false`, or whose covariance is not
// one, is a ConfigError at `from_node` (file:line of the recipe) or at the
// offending key of the file.
void LoadUncertaintyFile(const yaml::ConfigNode& from_node, PlantUncertainty* uncertainty);

}  // namespace cleggtune::tuning
