// Private: the key declaration of one constraint of a recipe ({metric, max
// and/or min}), read and written with the recipe (recipe.cc) and written into
// summary.json's `constraints` through the JSON archive (report/tuning_json.cc).
#pragma once

#include <string>

#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/tuning/front_search.h"
#include "schema/yaml_reader.h"

namespace cleggtune::tuning {

// "IAE | ISE | ...": the metrics a constraint may name.
inline std::string MetricChoices() {
  std::string s;
  for (const std::string& m : MetricNames()) s += (s.empty() ? "" : " | ") + m;
  return s;
}

// A constraint item: {metric, max and/or min}.
struct ConstraintKeys {
  MetricConstraint c;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("metric", &c.metric, Key().Choices(MetricNames()).Doc("a run metric"));
    a->Visit("max", &c.max, Key().OmitDefault().Doc("metric <= max"));
    a->Visit("min", &c.min, Key().OmitDefault().Doc("metric >= min"));
    a->Check({"metric"}, [this]() -> std::string {
      return c.metric.empty() ? "a constraint needs a metric (one of " + MetricChoices() + ")" : "";
    });
    a->Check({"max", "min"}, [this]() -> std::string {
      if (c.metric.empty()) return "";
      return !c.max && !c.min ? "a constraint needs max and/or min" : "";
    });
    a->Check({"min"}, [this]() -> std::string {
      if (c.max && c.min && !(*c.min <= *c.max))
        return "must be <= max (" + yaml::FormatNumber(*c.max) + "), got " + yaml::FormatNumber(*c.min);
      return "";
    });
  }
};

}  // namespace cleggtune::tuning
