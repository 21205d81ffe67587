// summary.json of a tuning study (TuningJson, also the --json object).
#include "cleggtune/report/tuning_report.h"

#include <cmath>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "cleggtune/metrics/metric_catalogue.h"
#include "report/json_output.h"
#include "report/tuning_report_parts.h"
#include "schema/json_archive.h"
#include "tuning/constraint_keys.h"
#include "tuning/nlopt_search.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune::tuning {
using nlohmann::json;

namespace {

using tuning_report::ConfiguredGains;
using tuning_report::MetricValue;
using tuning_report::PointColumns;
using tuning_report::PointMetrics;

json PointJson(const TunedPoint& p, const std::vector<std::string>& parameter_names,
               const std::vector<std::string>& metric_names) {
  json j;
  // A gain the controller's type does not have is NaN: null in JSON.
  for (std::size_t i = 0; i < parameter_names.size() && i < p.gains.size(); ++i) j[parameter_names[i]] = p.gains[i];
  for (const std::string& m : PointColumns(metric_names)) {
    const double v = MetricValue(metric_names, p.metrics, m);
    const MetricInfo* info = FindMetric(m);  // null for delay_margin
    if (info && info->whole) j[m] = static_cast<long>(v);  // a count stays an integer
    else j[m] = v;
  }
  j["on_bound"] = !p.on_bound.empty();
  j["bounds"] = p.on_bound;
  return j;
}

json NormalisationJson(const HypervolumeReport& h) {
  return {{"ideal", {h.normalisation.ideal[0], h.normalisation.ideal[1]}},
          {"nadir", {h.normalisation.nadir[0], h.normalisation.nadir[1]}},
          {"reference_point_normalised", {h.reference_normalised[0], h.reference_normalised[1]}},
          {"formula", "f~_i = (f_i - ideal_i) / (nadir_i - ideal_i); hypervolume = area dominated by the front "
                      "in normalised units, bounded by reference_point_normalised"}};
}

json SampledJson(const SampledPoint& p, const std::vector<std::string>& metric_names) {
  json j;
  j["status"] = p.evaluation.status.empty() ? "ok" : p.evaluation.status;
  j["feasible"] = p.feasible;
  for (const std::string& m : PointMetrics()) j[m] = MetricValue(metric_names, p.evaluation.metrics, m);
  return j;
}

// The keys `names` of a struct's JSON (config::ToJson: values written from
// the struct's one key declaration), for a block that sets them beside
// derived values. nlohmann::json keeps members sorted, so the order of
// `names` does not show.
json KeysOf(const json& keys, std::initializer_list<const char*> names) {
  json j = json::object();
  for (const char* n : names) j[n] = keys.at(n);
  return j;
}

}  // namespace

std::string TuningJson(const TuningStudyResult& r, int indent) {
  const TuningRecipe& recipe = r.study.recipe;
  json j;
  j["study"] = r.study.study.scenario.name;
  j["study_file"] = r.study.path;
  j["recipe"] = {{"name", recipe.name}, {"file", recipe.path}};
  j["objectives"] = {recipe.objectives[0], recipe.objectives[1]};
  json constraints = json::array();
  for (const MetricConstraint& c : recipe.constraints) constraints.push_back(config::ToJson(ConstraintKeys{c}));
  j["constraints"] = constraints;
  j["early_stop"] = recipe.early_stop;
  if (recipe.robust && r.plant_samples) {
    const RobustOptions& o = *recipe.robust;
    const json options = config::ToJson(o);
    j["robust"] = KeysOf(options, {"samples", "statistic", "alpha", "seed"});
    j["robust"]["scale"] = options.at("plant_uncertainty").at("scale");
    // Not keys: what the samples were drawn from and how they came out.
    j["robust"]["source"] = o.plant_uncertainty.source;
    j["robust"]["mean"] = r.plant_samples->mean;
    j["robust"]["std"] = r.plant_samples->std;
    j["robust"]["redrawn"] = r.plant_samples->redrawn;
    j["robust"]["notes"] = o.plant_uncertainty.notes;
    j["robust"]["plant_samples"] = "plant_samples.csv";
    // robust.noise_seeds: the seeds every plant sample ran under.
    if (!r.noise_seeds.empty()) j["robust"]["noise_seeds"] = r.noise_seeds;
  }
  j["warnings"] = r.warnings;
  j["controllers"] = json::array();
  for (const ControllerTuning& c : r.controllers) {
    json jc;
    jc["controller"] = c.configured.name;
    jc["type"] = c.configured.type;
    jc["hypervolume"] = c.hypervolume.hypervolume;
    jc["reference_point"] = {c.hypervolume.reference[0], c.hypervolume.reference[1]};
    jc["normalisation"] = NormalisationJson(c.hypervolume);
    jc["common_hypervolume"] = c.common_hypervolume;
    jc["front_points"] = c.front.size();
    json front = json::array();
    for (const TunedPoint& p : c.front) front.push_back(PointJson(p, r.parameter_names, r.metric_names));
    jc["front"] = front;
    jc["knee"] = c.knee ? PointJson(*c.knee, r.parameter_names, r.metric_names) : json::object();
    jc["anchors"] = json::object();
    for (int a = 0; a < 2; ++a)
      jc["anchors"][recipe.objectives[static_cast<std::size_t>(a)]] =
          c.anchors[a] ? PointJson(*c.anchors[a], r.parameter_names, r.metric_names) : json::object();
    jc["evaluations"] = c.search.archive.size();
    jc["diverged"] = c.search.not_completed;
    jc["exceeded"] = c.search.exceeded;
    jc["stopped_early"] = c.search.stopped_early;
    {
      // Samples simulated in this session's evaluations (the early stop's saving shows here).
      double simulated = 0.0;
      for (const ArchiveEntry& e : c.search.archive)
        if (!e.replayed) simulated += MetricValue(r.metric_names, e.evaluation.metrics, "samples");
      jc["simulated_samples"] = simulated;
    }
    if (recipe.robust) {
      jc["robust"] = KeysOf(config::ToJson(*recipe.robust), {"samples", "statistic", "alpha"});
      if (c.configured_sampled) jc["configured_sampled"] = SampledJson(*c.configured_sampled, r.metric_names);
      if (c.robust) {
        const RobustComparison& rc = *c.robust;
        json nominal;
        nominal["queries"] = rc.nominal_search.queries;
        nominal["robust_hypervolume"] = rc.robust_hypervolume;
        nominal["sampled_hypervolume"] = rc.nominal_sampled_hypervolume;
        nominal["sampled_infeasible"] = rc.nominal_sampled_infeasible;
        nominal["dominated_by_robust"] = rc.nominal_dominated_by_robust;
        nominal["robust_dominated_by_nominal"] = rc.robust_dominated_by_nominal;
        // Whether the samples can matter (null: a sample did not complete).
        nominal["largest_spread"] = json::object();
        for (std::size_t o = 0; o < 2; ++o) {
          const double x = rc.largest_spread[o];
          nominal["largest_spread"][recipe.objectives[o]] = std::isfinite(x) ? json(x) : json(nullptr);
        }
        nominal["spread_threshold"] = RobustComparison::kSpreadThreshold;
        nominal["samples_cannot_matter"] = rc.samples_cannot_matter;
        nominal["front"] = json::array();
        for (std::size_t k = 0; k < rc.nominal_front.size(); ++k) {
          json p = PointJson(rc.nominal_front[k], r.parameter_names, r.metric_names);
          p["sampled"] = SampledJson(rc.nominal_sampled[k], r.metric_names);
          nominal["front"].push_back(p);
        }
        nominal["knee"] = json::object();
        if (rc.nominal_knee) {
          nominal["knee"] = PointJson(rc.nominal_front[*rc.nominal_knee], r.parameter_names, r.metric_names);
          nominal["knee"]["sampled"] = SampledJson(rc.nominal_sampled[*rc.nominal_knee], r.metric_names);
        }
        jc["nominal"] = nominal;
      }
    }
    jc["infeasible"] = c.search.infeasible;
    jc["queries"] = c.search.queries;
    jc["simulated"] = c.search.simulations;
    jc["replayed"] = c.search.replayed;
    long bound = 0;
    for (const TunedPoint& p : c.front) bound += p.on_bound.empty() ? 0 : 1;
    jc["front_points_on_bound"] = bound;
    jc["searched_gains"] = json::array();
    for (const GainRange& g : c.space.gains) {
      // `name` is the gain's map key in recipe.yaml, not a key of GainRange;
      // `zero` is written when false too (the archive leaves that default out).
      json jg = KeysOf(config::ToJson(g), {"min", "max", "scale"});
      jg["name"] = g.name;
      jg["zero"] = g.zero;
      jc["searched_gains"].push_back(jg);
    }
    jc["configured"] = json::object();
    {
      const std::vector<double> g = ConfiguredGains(c.configured, r.parameter_names);
      for (std::size_t i = 0; i < g.size(); ++i) jc["configured"][r.parameter_names[i]] = g[i];
    }
    jc["configured"]["status"] = ToString(c.configured_run.status);
    jc["configured"]["message"] = c.configured_run.message;
    jc["configured"]["feasible"] = c.configured_feasible;
    jc["configured"].update(MetricsJson(c.configured_run.metrics));
    jc["status"] = ToString(c.search.status);
    jc["message"] = c.search.message;
    jc["wall_ms"] = c.wall_ms;
    jc["search_wall_ms"] = c.search.wall_ms;
    jc["rounds"] = c.search.rounds;
    jc["seed"] = recipe.seed;
    jc["threads"] = c.search.threads;
    jc["budget"] = {{"evaluations", r.evaluations_budget}, {"seconds", r.seconds_budget}, {"starts", recipe.starts}};
    jc["search"] = ToString(recipe.search);
    jc["method"] = ToString(recipe.method);
    jc["surrogate_ms"] = c.search.surrogate_ms;
    jc["points"] = recipe.points;
    jc["nlopt"] = {{"version", internal::NloptVersion()},
                   {"algorithms", {"GN_DIRECT_L", "LN_COBYLA"}},
                   {"results", c.search.nlopt_results}};
    j["controllers"].push_back(jc);
  }
  json common;
  common["reference_point"] = {r.common.reference[0], r.common.reference[1]};
  common["normalisation"] = NormalisationJson(r.common);
  common["hypervolume"] = json::object();
  common["dominated_share"] = json::object();
  for (std::size_t i = 0; i < r.controllers.size(); ++i) {
    const std::string& name = r.controllers[i].configured.name;
    common["hypervolume"][name] = r.controllers[i].common_hypervolume;
    json shares = json::object();
    for (std::size_t j2 = 0; j2 < r.controllers.size(); ++j2)
      if (j2 != i) shares[r.controllers[j2].configured.name] = r.dominated_share[i][j2];
    common["dominated_share"][name] = shares;
  }
  j["common"] = common;
  j["status"] = ToString(r.status);
  j["preloaded_evaluations"] = r.preloaded;
  j["resume_rejected"] = r.resume_rejected;
  j["out_dir"] = r.out_dir;
  j["figure"] = r.figure;
  j["threads"] = r.threads;
  j["ranks"] = r.ranks;
  j["versions"] = {{"cleggtune", CLEGGTUNE_VERSION}, {"nlopt", internal::NloptVersion()}};
  j["wall_ms"] = r.wall_ms;
  return j.dump(indent);
}
}  // namespace cleggtune::tuning
