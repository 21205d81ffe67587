#include "cleggtune/report/delay_margin_report.h"

#include <nlohmann/json.hpp>

#include "cleggtune/common/number_format.h"
#include "cleggtune/report/run_output.h"
#include "report/delay_margin_json.h"

namespace cleggtune {
namespace {

nlohmann::json LinearisedJson(const LinearisedDelayMargin& m) {
  return {{"margin", m.margin},
          {"stable_without", m.stable_without},
          {"beyond_bracket", m.beyond_bracket},
          {"radius_without", m.radius_without},
          {"maps", m.maps}};
}

}  // namespace

nlohmann::json DelayMarginJson(const DelayMargin& m) {
  nlohmann::json j;
  j["plant_input_delay"] = m.plant_delay;
  const SimulatedDelayMargin& s = m.simulated;
  j["simulated"] = {{"margin", s.margin},           {"tracks_without", s.tracks_without},
                    {"beyond_bracket", s.beyond_bracket}, {"max_error_bound", s.max_error_bound},
                    {"lost", s.lost},               {"runs", s.runs}};
  const std::optional<double> lin = m.Linearised();
  j["linearised"] = lin ? nlohmann::json(*lin) : nlohmann::json(nullptr);
  if (m.flow) j["flow"] = LinearisedJson(*m.flow);
  if (m.reset_every_sample) j["reset_every_sample"] = LinearisedJson(*m.reset_every_sample);
  if (!m.linearised_note.empty()) j["linearised_note"] = m.linearised_note;
  return j;
}

namespace {

std::string Ms(double seconds) { return Significant(1e3 * seconds, 3) + " ms"; }

std::string LinearisedText(const LinearisedDelayMargin& m) {
  if (!m.stable_without) return "unstable without extra delay (radius " + Fixed(m.radius_without, 4) + ")";
  return (m.beyond_bracket ? ">= " : "") + Ms(m.margin);
}

}  // namespace

std::string SimulationJsonWithDelayMargins(const SimulationResult& result, const std::vector<DelayMargin>& margins,
                                           const DelayMarginOptions& options, int indent) {
  // The runs' JSON as simulate writes it, with one object added per run
  // (the dump round-trips every double exactly).
  nlohmann::json j = nlohmann::json::parse(SimulationJson(result));
  for (std::size_t i = 0; i < margins.size() && i < j["runs"].size(); ++i) {
    j["runs"][i]["delay_margin"] = DelayMarginJson(margins[i]);
  }
  j["delay_margin_criterion"] = {{"max_delay", options.max_delay},
                                 {"tolerance", options.tolerance},
                                 {"max_error_bound", options.max_error_bound},
                                 {"scan_step_samples", options.scan_step}};
  return j.dump(indent) + "\n";
}

std::string DelayMarginJsonText(const DelayMargin& margin, int indent) { return DelayMarginJson(margin).dump(indent); }

std::string DelayMarginLine(const DelayMargin& m) {
  std::string s = "delay margin beyond plant.input_delay " + Ms(m.plant_delay) + ": simulated ";
  if (!m.simulated.tracks_without) {
    s += "none (does not track without extra delay: " + m.simulated.lost + ")";
  } else {
    s += (m.simulated.beyond_bracket ? ">= " : "") + Ms(m.simulated.margin) + " (max_error <= " +
         Significant(m.simulated.max_error_bound, 3) + " m)";
  }
  if (m.flow) {
    s += ", linearised " + LinearisedText(*m.flow) + " (flow)";
    if (m.reset_every_sample) s += " and " + LinearisedText(*m.reset_every_sample) + " (reset_every_sample)";
  } else {
    s += ", no linearised reading (" + m.linearised_note + ")";
  }
  return s;
}

}  // namespace cleggtune
