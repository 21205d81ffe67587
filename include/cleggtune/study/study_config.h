// The YAML study config of SPEC §5: a scenario plus the controllers to run.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/schema/schema.h"
#include "cleggtune/control/controller.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct StudyConfig {
  std::string path;  // the file it was read from ("" when parsed from text)
  Scenario scenario;  // scenario.name is the study's `name`
  std::vector<ControllerConfig> controllers;

  // The top-level keys: name, the scenario's keys, controllers.
  template <typename Archive>
  void Serialize(Archive* a);
};

// The paper's two controllers (SMC and SMC+Clegg with its gains): a study's
// `controllers` when it names none.
std::vector<ControllerConfig> DefaultControllers();

// Every key of a study file, for `cleggtune keys study` and the docs.
std::vector<KeyDoc> StudyKeys();

// Reads and validates a study. Every key has the default of SPEC §5; unknown
// keys, wrong types and out-of-range values throw ConfigError naming the
// file, line and key (with a "did you mean" for misspelt keys).
//
// Composition (SPEC §7): a top-level `scenario: other.yaml` loads that file
// (relative to this one) as the base, and this file's other keys override it
// key by key (maps merge recursively; lists and scalars replace). `plant:`
// may be a path to a YAML file whose top-level `plant:` block is used (e.g.
// identification's identified.yaml; its other top-level keys are ignored),
// or `{include: path, <key>: <override>, ...}`. Errors name the file in
// which the offending key was written.
StudyConfig LoadStudyConfig(const std::string& path);
// `file_label` names the text in messages and is the base of relative paths.
StudyConfig ParseStudyConfig(const std::string& yaml_text, const std::string& file_label);

// For studies that extend a scenario with keys of their own (a tuning
// study's `tuning`, `tune`): those top-level keys are accepted and ignored
// here; every other unknown key is still an error. (Loaders that need the
// values of their keys use the private io/yaml_reader.h hook
// LoadStudyDocument + ReadStudyConfig instead.)
StudyConfig LoadStudyConfig(const std::string& path,
                            const std::vector<std::string>& extra_top_level_keys);

// The fully resolved config (every default written out) as YAML that
// LoadStudyConfig accepts again.
std::string ToYaml(const StudyConfig& study);

}  // namespace cleggtune
