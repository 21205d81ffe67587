// The study config, read strictly through the structs' one key declaration
// (schema/schema.h, schema/archives.h).
//
// Every key is optional: a value absent from the file keeps the default that
// the struct (Scenario, ControllerConfig, ...) has in code, so the defaults
// live in one place. Rules between controllers (unique names, file names) are
// checked here, where the file and line are known; the structs' IsValid() is
// called afterwards as a backstop.
#include "cleggtune/study/study_config.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/schema/names.h"
#include "schema/archives.h"
#include "schema/json_archive.h"
#include "schema/yaml_reader.h"
#include "study/reference_points.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;

void CheckPrintable(const ConfigNode& node, const std::string& name) {
  if (const std::string problem = PrintableNameProblem(name); !problem.empty()) node.Fail(problem);
}

void CheckName(const ConfigNode& node, const std::string& name) {
  if (const std::string problem = StudyNameProblem(name); !problem.empty()) node.Fail(problem);
}

// Rules between the items of `controllers:` (the keys of each item are the
// type's declaration's business): names unique, printable, and distinct as
// file names; the filter window within the run.
void CheckControllers(const ConfigNode& list, const StudyConfig& study) {
  const std::vector<ConfigNode> items = list.IsPresent() ? list.Items() : std::vector<ConfigNode>{};
  std::map<std::string, int> first_line;
  // Per-controller files are named SafeFileName(name): two names that map to
  // the same file (A/B and A_B) would overwrite each other's results.
  std::map<std::string, std::string> by_file_name;
  const long n = study.scenario.simulation.NumSamples();
  for (std::size_t i = 0; i < items.size() && i < study.controllers.size(); ++i) {
    const ConfigNode& item = items[i];
    const ControllerConfig& c = study.controllers[i];
    const ConfigNode at = item.Has("name") ? item["name"] : item;
    if (item.Has("name")) {
      if (c.name.empty()) at.Fail("must be a non-empty name");
      CheckPrintable(at, c.name);
    }
    const auto [where, inserted] = first_line.emplace(c.name, item.line());
    if (!inserted) {
      // Results and `tune:` refer to controllers by name.
      at.Fail("duplicate controller name '" + c.name + "' (first used on line " +
              std::to_string(where->second) + "); names must be unique");
    }
    const auto [same, fresh] = by_file_name.emplace(SafeFileName(c.name), c.name);
    if (!fresh) {
      at.Fail("controller names '" + same->second + "' and '" + c.name +
              "' both give the file name '" + same->first +
              "' (characters other than letters, digits, '-', '_' and '.' become '_'); rename one");
    }
    // The moving-average window is allocated per run: it cannot exceed the
    // run's N samples (a window of 1e9 once aborted with std::bad_alloc).
    if (c.reset_filter_window > n) {
      const ConfigNode w = item.Has("reset_filter_window") ? item["reset_filter_window"] : at;
      w.Fail("must be at most the run's " + std::to_string(n) + " samples (duration / sample_time), got " +
             std::to_string(c.reset_filter_window));
    }
  }
}

}  // namespace

// A NUL, newline or other control character in a name reaches file names,
// CSV cells and terminal output; refuse it where the name is read.
std::string PrintableNameProblem(const std::string& name) {
  for (unsigned char c : name) {
    if (c < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", c);
      return std::string("must not contain control characters (found ") + code + ")";
    }
  }
  return "";
}

// Results go to results/<name>/, so a name must be one path component.
std::string StudyNameProblem(const std::string& name) {
  if (std::string problem = PrintableNameProblem(name); !problem.empty()) return problem;
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\\') != std::string::npos)
    return "must be a non-empty name without '/' (it names the results directory), got '" + name + "'";
  return "";
}

std::vector<ControllerConfig> DefaultControllers() {
  ControllerConfig smc;
  smc.name = "SMC";
  smc.type = "smc";
  ControllerConfig clegg;
  clegg.name = "SMC+Clegg";
  clegg.type = "smc_clegg";
  return {smc, clegg};
}

template <typename Archive>
void StudyConfig::Serialize(Archive* a) {
  a->Visit("name", &scenario.name, Key().Doc("study name; results go to results/<name>/"));
  scenario.Serialize(a);
  a->Visit("controllers", &controllers, Key().Doc("the controllers to run (default: the paper's SMC and SMC+Clegg)"));
  a->Check({"controllers"}, [this]() -> std::string {
    return controllers.empty() ? "expected at least one controller, got an empty list" : "";
  });
}
CLEGGTUNE_SERIALIZE(StudyConfig);

yaml::ComposeOptions StudyComposeOptions() {
  yaml::ComposeOptions options;
  options.base_key = "scenario";
  options.include_keys = {"plant"};
  options.kind = "study file";
  return options;
}

yaml::ConfigNode LoadStudyDocument(const std::string& path) {
  return yaml::LoadComposed(path, StudyComposeOptions());
}

yaml::ConfigNode ParseStudyDocument(const std::string& text, const std::string& file_label) {
  return yaml::ParseComposed(text, file_label, StudyComposeOptions());
}

StudyConfig ReadStudyConfig(const yaml::ConfigNode& root,
                            const std::vector<std::string>& extra_top_level_keys) {
  if (root.IsNull()) throw ConfigError(root.file(), 0, "", "the study file is empty");
  if (!root.IsMap())
    root.Fail("expected a map of study keys (name, plant, simulation, ...), got " +
              root.Describe());
  // `scenario` is consumed by composition before reading; allowed so that a
  // misspelling of it gets a "did you mean".
  std::vector<std::string> extra = {"scenario"};
  extra.insert(extra.end(), extra_top_level_keys.begin(), extra_top_level_keys.end());

  StudyConfig study;
  study.path = root.file();
  study.controllers = DefaultControllers();
  config::ReadArchive::ReadStruct(root, &study, extra);
  if (const ConfigNode name = root["name"]; name.IsPresent()) CheckName(name, study.scenario.name);
  CheckControllers(root["controllers"], study);
  ResolveReferencePoints(root, &study.scenario);

  // Backstop: the declaration's checks should have caught everything IsValid knows.
  std::string error;
  if (!study.scenario.IsValid(&error)) throw ConfigError(root.file(), 0, "", error);
  for (const ControllerConfig& c : study.controllers) {
    if (!c.IsValid(&error)) throw ConfigError(root.file(), 0, "controllers", error);
  }
  return study;
}

StudyConfig LoadStudyConfig(const std::string& path) { return LoadStudyConfig(path, {}); }

StudyConfig LoadStudyConfig(const std::string& path,
                            const std::vector<std::string>& extra_top_level_keys) {
  return ReadStudyConfig(LoadStudyDocument(path), extra_top_level_keys);
}

StudyConfig ParseStudyConfig(const std::string& yaml_text, const std::string& file_label) {
  StudyConfig study = ReadStudyConfig(ParseStudyDocument(yaml_text, file_label));
  study.path.clear();  // not read from a file
  return study;
}

std::string ToYaml(const StudyConfig& study) {
  StudyConfig copy = study;
  return "# Fully resolved study config (every default written out); cleggtune reads it back.\n" +
         config::WriteYaml(copy);
}

std::vector<KeyDoc> StudyKeys() {
  StudyConfig defaults;
  defaults.controllers = DefaultControllers();
  return config::DocumentStruct(defaults);
}

}  // namespace cleggtune
