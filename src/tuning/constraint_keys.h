// Private: the key declaration of one constraint of a recipe ({metric, max
// and/or min}), read and written with the recipe (recipe.cc) and written into
// summary.json's `constraints` through the JSON archive (report/tuning_json.cc).
#pragma once

#include <string>
#include <vector>

#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/sim/simulated_delay_margin.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/front_search.h"
#include "schema/yaml_reader.h"

namespace cleggtune::tuning {

// The metrics a constraint may name: the catalogue's, then delay_margin
// (closed_loop_problem.h: a bisection on full runs, not a per-sample metric).
inline const std::vector<std::string>& ConstraintMetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = MetricNames();
    n.emplace_back(kDelayMarginMetric);
    return n;
  }();
  return names;
}

// "IAE | ISE | ... | delay_margin": the metrics a constraint may name.
inline std::string MetricChoices() {
  std::string s;
  for (const std::string& m : ConstraintMetricNames()) s += (s.empty() ? "" : " | ") + m;
  return s;
}

// A constraint item: {metric, max and/or min}.
struct ConstraintKeys {
  MetricConstraint c;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("metric", &c.metric, Key().Choices(ConstraintMetricNames()).Doc("a run metric, or delay_margin (s beyond plant.input_delay)"));
    a->Visit("max", &c.max, Key().OmitDefault().Doc("metric <= max"));
    a->Visit("min", &c.min, Key().OmitDefault().Doc("metric >= min"));
    a->Check({"metric"}, [this]() -> std::string {
      return c.metric.empty() ? "a constraint needs a metric (one of " + MetricChoices() + ")" : "";
    });
    a->Check({"max", "min"}, [this]() -> std::string {
      if (c.metric.empty()) return "";
      return !c.max && !c.min ? "a constraint needs max and/or min" : "";
    });
    // The delay margin is a lower bound only, inside the bisection's bracket.
    a->Check({"max"}, [this]() -> std::string {
      return c.metric == kDelayMarginMetric && c.max
                 ? "a delay_margin constraint takes only a min (the latency the loop must tolerate, s)"
                 : "";
    });
    a->Check({"min"}, [this]() -> std::string {
      if (c.metric != kDelayMarginMetric || !c.min) return "";
      const double bracket = SimulatedDelayMarginOptions{}.max_delay;
      if (!(*c.min > 0 && *c.min < bracket))
        return "a delay_margin min must be in (0, " + yaml::FormatNumber(bracket) +
               ") s (the bisection's bracket of extra delay), got " + yaml::FormatNumber(*c.min);
      return "";
    });
    a->Check({"min"}, [this]() -> std::string {
      if (c.max && c.min && !(*c.min <= *c.max))
        return "must be <= max (" + yaml::FormatNumber(*c.max) + "), got " + yaml::FormatNumber(*c.min);
      return "";
    });
  }
};

}  // namespace cleggtune::tuning
