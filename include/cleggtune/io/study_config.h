// The YAML study config of SPEC §5: a scenario plus the controllers to run.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct StudyConfig {
  std::string path;  // the file it was read from ("" when parsed from text)
  Scenario scenario;  // scenario.name is the study's `name`
  std::vector<ControllerConfig> controllers;
};

// Reads and validates a study. Every key has the default of SPEC §5; unknown
// keys, wrong types and out-of-range values throw ConfigError naming the
// file, line and key (with a "did you mean" for misspelt keys).
StudyConfig LoadStudyConfig(const std::string& path);
StudyConfig ParseStudyConfig(const std::string& yaml_text, const std::string& file_label);

// The fully resolved config (every default written out) as YAML that
// LoadStudyConfig accepts again.
std::string ToYaml(const StudyConfig& study);

}  // namespace cleggtune
