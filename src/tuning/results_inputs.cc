#include "tuning/results_inputs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/metrics/metrics.h"
#include "schema/yaml_reader.h"

namespace cleggtune::tuning {

using nlohmann::json;

CsvTable ReadResultsCsv(const std::string& dir, const std::string& name, const std::string& kind) {
  InputFile file = InputFile::OpenInside(dir, name, kind, kMaxResultsCsvBytes);
  return ReadCsvTable(file);
}

StudyConfig LoadResultsStudy(const std::string& dir) {
  const std::string path = dir + "/study.yaml";
  const std::string text = InputFile::OpenInside(dir, "study.yaml", "study file", kMaxConfigFileBytes).ReadAll();
  yaml::ComposeOptions none;  // no base file, no includes
  none.kind = "study file";
  const yaml::ConfigNode root = yaml::ParseComposed(text, path, none);
  if (root.IsMap()) {
    const auto refuse = [&](const yaml::ConfigNode& node) {
      node.Fail("a results directory's study.yaml is resolved and names no other file (tune writes it so); "
                "this one does: not read");
    };
    if (root.Has("scenario")) refuse(root["scenario"]);
    if (root.Has("plant")) {
      const yaml::ConfigNode plant = root["plant"];
      if (plant.IsScalar()) refuse(plant);
      if (plant.IsMap() && plant.Has("include")) refuse(plant["include"]);
    }
  }
  return ReadStudyConfig(root);
}

TuningRecipe LoadResultsRecipe(const std::string& dir) {
  const std::string path = dir + "/recipe.yaml";
  const std::string text = InputFile::OpenInside(dir, "recipe.yaml", "recipe", kMaxConfigFileBytes).ReadAll();
  const yaml::ConfigNode root = yaml::LoadString(text, path);
  if (root.IsMap() && root.Has("include"))
    root["include"].Fail("a results directory's recipe.yaml is resolved and names no other file (tune writes it so); "
                         "this one does: not read");
  return ParseTuningRecipe(text, path);
}

json ReadResultsJson(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/" + name;
  const std::string text = InputFile::OpenInside(dir, name, "results file", kMaxResultsJsonBytes).ReadAll();
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.what() names the byte and never quotes the file's text at length.
    throw ConfigError(path, 0, "", std::string("not a JSON file: ") + EscapeForMessage(e.what(), 200));
  }
}

namespace {

std::string TypeOf(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string " + QuoteExcerpt(v.get_ref<const std::string&>());
  if (v.is_array()) return "a list";
  if (v.is_object()) return "an object";
  return "a value of another type";
}

}  // namespace

std::string JsonString(const json& value, const std::string& file, const std::string& key) {
  if (!value.is_string()) throw ConfigError(file, 0, key, "expected a string, got " + TypeOf(value));
  return value.get<std::string>();
}

double JsonNumber(const json& value, const std::string& file, const std::string& key) {
  if (!value.is_number()) throw ConfigError(file, 0, key, "expected a number, got " + TypeOf(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw ConfigError(file, 0, key, "expected a finite number");
  return v;
}

int JsonInt(const json& value, const std::string& file, const std::string& key) {
  if (!value.is_number_integer()) throw ConfigError(file, 0, key, "expected an integer, got " + TypeOf(value));
  const bool fits = value.is_number_unsigned()
                        ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                        : value.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                              value.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) throw ConfigError(file, 0, key, "the integer " + value.dump() + " is out of range");
  return value.get<int>();
}

const json* JsonMember(const json& object, const std::string& key, const std::string& file,
                       const std::string& where) {
  if (!object.is_object())
    throw ConfigError(file, 0, where, "expected an object, got " + TypeOf(object));
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::array<std::string, 2> CheckObjectives(const std::vector<std::string>& names, const std::string& file, int line,
                                           const std::string& key) {
  if (names.size() != 2)
    throw ConfigError(file, line, key,
                      "expected a list of 2 metric names, got " + std::to_string(names.size()) + " item(s)");
  const std::vector<std::string>& metrics = MetricNames();
  for (std::size_t i = 0; i < 2; ++i) {
    if (std::find(metrics.begin(), metrics.end(), names[i]) == metrics.end()) {
      std::string known;
      for (const std::string& m : metrics) known += (known.empty() ? "" : ", ") + m;
      throw ConfigError(file, line, key + "[" + std::to_string(i) + "]",
                        "unknown metric " + QuoteExcerpt(names[i]) + " (one of " + known + ")");
    }
  }
  if (names[0] == names[1])
    throw ConfigError(file, line, key + "[1]", "the two objectives must differ, both are '" + names[0] + "'");
  return {names[0], names[1]};
}

}  // namespace cleggtune::tuning
