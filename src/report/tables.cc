#include "cleggtune/report/tables.h"

#include <sys/utsname.h>

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <sundials/sundials_config.h>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "report/delay_margin_json.h"
#include "report/json_output.h"

#ifndef CLEGGTUNE_VERSION
#define CLEGGTUNE_VERSION "unknown"
#endif

namespace cleggtune {
namespace {

using nlohmann::json;

// NaN / inf are not JSON: written as null.
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json IntegratorJson(const IntegratorOptions& o) {
  return {{"method", ToString(o.method)}, {"rtol", o.rtol}, {"atol", o.atol}};
}

json ControllerJson(const ControllerConfig& c) {
  json j = {{"name", c.name},   {"type", c.type},
            {"lambda1", c.lambda1}, {"kD", c.k_d}, {"delta", c.delta}};
  if (c.type == "smc_clegg") {
    j["K_Cl"] = c.k_cl;
    j["reset_filter_window"] = c.reset_filter_window;
  }
  return j;
}

// `wall_time`: the run's wall time too (not in tables.json: it changes from
// run to run of the same tree).
json RecordJson(const RunRecord& r, bool wall_time) {
  json j = {{"platform", r.platform}, {"controller", r.controller}, {"status", ToString(r.status)}};
  j.update(MetricsJson(r.metrics));
  j["stop_time"] = r.stop_time;
  j["damped_samples"] = r.damped_samples;
  j["message"] = r.message;
  if (wall_time) j["wall_ms"] = r.wall_ms;
  return j;
}

json ModeJson(const StabilityMode& m) {
  json states = json::array();
  for (const auto& [name, w] : m.states) states.push_back({{"state", name}, {"weight", w}});
  return {{"re", m.eigenvalue.real()},
          {"im", m.eigenvalue.imag()},
          {"modulus", m.modulus},
          {"frequency_hz", m.frequency_hz},
          {"growth_per_s", Number(m.growth_per_s)},
          {"states", states}};
}

json StabilityJson(const StabilityRow& row) {
  const StabilityResult& r = row.result;
  json eig = json::array();
  for (const auto& z : r.eigenvalues) eig.push_back({z.real(), z.imag()});
  return {{"platform", row.platform},
          {"controller", row.controller},
          {"mode", ToString(r.mode)},
          {"verdict", ToString(r.verdict)},
          {"spectral_radius", r.spectral_radius},
          {"radius_excluding_neutral", r.radius_excluding_neutral},
          {"decays_except_neutral", r.decays_except_neutral},
          {"neutral_count", r.neutral_count},
          {"neutral_plant_directions", r.neutral_plant_directions},
          {"neutral_integral_directions", r.neutral_integral_directions},
          {"neutral_semisimple", r.neutral_semisimple},
          {"dominant", ModeJson(r.dominant)},
          {"eigenvalues", eig}};
}

json MapJson(const StabilityMapRow& row, bool compact) {
  const StabilityMap& m = row.map;
  json j = {{"platform", row.platform},
            {"mode", ToString(m.mode)},
            {"delta", m.delta},
            {"K_Cl", m.k_cl},
            {"paper_point", {{"lambda1", row.paper_lambda1}, {"kD", row.paper_k_d}}},
            {"points", m.radius.size()},
            {"stable_share", m.StableShare()}};
  if (!compact) {
    j["lambda1"] = m.lambda1();
    j["kD"] = m.k_d();
    j["radius_excluding_neutral"] = m.radius.values();  // row-major [lambda1][kD]
  }
  return j;
}

// One sweep of the study: its points for every variant (and controller),
// in (platform, controller, value) order.
json SweepJson(const std::vector<const Sweep*>& sweeps, bool wall_time) {
  json points = json::array();
  for (const Sweep* s : sweeps)
    for (const SweepPoint& p : s->points) {
      json j = RecordJson(p.run, wall_time);
      j["value"] = p.value;
      points.push_back(j);
    }
  const Sweep& first = *sweeps.front();
  return {{"name", first.name}, {"parameter", first.parameter}, {"points", points}};
}

json SweepJson(const Reproduction& rep, ControllerPair<Sweep> PlatformReproduction::*sweep, bool wall_time) {
  std::vector<const Sweep*> sweeps;
  for (const PlatformReproduction& pl : rep.platforms) {
    sweeps.push_back(&(pl.*sweep).smc);
    sweeps.push_back(&(pl.*sweep).smc_clegg);
  }
  return SweepJson(sweeps, wall_time);
}

json DistributionJson(const Distribution& d) {
  return {{"count", d.count}, {"mean", d.mean},     {"std", d.std},   {"min", d.min},
          {"p05", d.p05},     {"median", d.median}, {"p95", d.p95},   {"max", d.max}};
}

json MonteCarloJson(const MonteCarloResult& mc, const MonteCarloOptions& o, bool compact) {
  json j = {{"platform", mc.platform},
            {"runs", mc.draws.size()},
            {"band", o.band},
            {"seed", o.seed},
            {"IAE", {{"SMC", DistributionJson(mc.smc_IAE)}, {"SMC+Clegg", DistributionJson(mc.clegg_IAE)}}},
            {"TVu", {{"SMC", DistributionJson(mc.smc_TVu)}, {"SMC+Clegg", DistributionJson(mc.clegg_TVu)}}},
            {"diverged", {{"SMC", mc.diverged_smc}, {"SMC+Clegg", mc.diverged_clegg}}},
            {"share_clegg_better", {{"IAE", mc.share_clegg_better_IAE},
                                    {"TVu", mc.share_clegg_better_TVu},
                                    {"both", mc.share_clegg_better_both}}}};
  if (!compact) {
    json draws = json::array();
    for (const MonteCarloDraw& d : mc.draws) {
      draws.push_back({{"index", d.index},
                       {"B", d.B},
                       {"SMC", {{"status", ToString(d.smc.status)}, {"IAE", d.smc.metrics[Metric::kIAE]},
                                {"TVu", d.smc.metrics[Metric::kTVu]}, {"max_error", d.smc.metrics[Metric::kMaxError]}}},
                       {"SMC+Clegg", {{"status", ToString(d.smc_clegg.status)},
                                      {"IAE", d.smc_clegg.metrics[Metric::kIAE]},
                                      {"TVu", d.smc_clegg.metrics[Metric::kTVu]},
                                      {"max_error", d.smc_clegg.metrics[Metric::kMaxError]}}}});
    }
    j["draws"] = draws;
  }
  return j;
}

// ---- comparison ----

// "versions": tables.json carries them since the run_info moved out; a
// fresh run on another machine may differ in them without differing in a number.
const std::set<std::string> kIgnoredKeys = {"run_info", "versions", "wall_ms", "message", "note", "states"};

void Compare(const json& a, const json& b, const std::string& path, const std::string& key,
             const TableTolerance& tol, std::vector<std::string>* out) {
  auto where = [&] { return path.empty() ? std::string("(root)") : path; };
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    const MetricInfo* metric = FindMetric(key);
    const bool resets = metric && metric->whole;  // a count: the reset tolerance
    const double rtol = resets ? tol.resets_rtol : tol.rtol;
    const double atol = resets ? tol.resets_atol : tol.atol;
    if (!(std::abs(x - y) <= atol + rtol * std::max(std::abs(x), std::abs(y)))) {
      out->push_back(where() + ": " + Significant(x, 10) + " vs " + Significant(y, 10));
    }
    return;
  }
  if (a.type() != b.type()) {
    out->push_back(where() + ": " + a.dump() + " vs " + b.dump());
    return;
  }
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (kIgnoredKeys.count(it.key())) continue;
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) {
        out->push_back(p + ": missing in the fresh tables");
        continue;
      }
      Compare(it.value(), b.at(it.key()), p, it.key(), tol, out);
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!kIgnoredKeys.count(it.key()) && !a.contains(it.key()))
        out->push_back((path.empty() ? it.key() : path + "." + it.key()) + ": not in the committed tables");
    }
    return;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) {
      out->push_back(where() + ": " + std::to_string(a.size()) + " items vs " + std::to_string(b.size()));
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i)
      Compare(a[i], b[i], path + "[" + std::to_string(i) + "]", key, tol, out);
    return;
  }
  if (a != b) out->push_back(where() + ": " + a.dump() + " vs " + b.dump());
}


}  // namespace

std::vector<std::pair<std::string, std::string>> Versions() {
  std::vector<std::pair<std::string, std::string>> v;
  v.emplace_back("cleggtune", CLEGGTUNE_VERSION);
  v.emplace_back("SUNDIALS", SUNDIALS_VERSION);
  v.emplace_back("Eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                              "." + std::to_string(EIGEN_MINOR_VERSION));
  v.emplace_back("nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_PATCH));
#if defined(__clang__)
  v.emplace_back("compiler", std::string("clang ") + __clang_version__);
#elif defined(__GNUC__)
  v.emplace_back("compiler", std::string("g++ ") + __VERSION__);
#endif
  const std::string gp = GnuplotVersion();
  v.emplace_back("gnuplot", gp.empty() ? "not found" : gp);
  return v;
}

std::string HostOs() {
  struct utsname u;
  if (uname(&u) != 0) return "unknown";
  return std::string(u.sysname) + " " + u.release + " " + u.machine;
}

std::string ReproductionJson(const Reproduction& rep, bool compact, int indent, bool host_facts) {
  json j;
  j["study"] = rep.study.scenario.name;
  j["integrator"] = IntegratorJson(rep.integrator);
  j["controllers"] = {ControllerJson(rep.smc), ControllerJson(rep.smc_clegg)};
  json paper = json::array();
  for (const PaperTable1Row& r : PaperTable1())
    paper.push_back({{"metric", r.metric}, {"SMC", r.smc}, {"SMC+Clegg", r.smc_clegg},
                     {"delta_percent", r.delta_percent}});
  j["paper_table1"] = paper;

  json table1 = json::array();
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Table1Row* row : {&pl.table1.smc, &pl.table1.smc_clegg}) {
      json r = RecordJson(row->run, host_facts);
      r["tail_start"] = row->evidence.tail_start;
      r["tail_max_error"] = row->evidence.tail_max_error;
      r["tail_rms_error"] = row->evidence.tail_rms_error;
      r["oscillation_hz"] = row->evidence.dominant_hz;
      r["oscillation_amplitude"] = row->evidence.dominant_amplitude;
      r["tracks"] = row->evidence.tracks;
      table1.push_back(r);
    }
  j["table1"] = table1;

  json claims = json::array();
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Claim& c : pl.claims) {
      claims.push_back({{"platform", c.platform},
                        {"metric", c.metric},
                        {"holds", c.holds},
                        {"SMC", c.smc},
                        {"SMC+Clegg", c.smc_clegg},
                        {"delta_percent", c.delta_percent},
                        {"paper_delta_percent", c.paper_delta_percent},
                        {"both_track", c.both_track},
                        {"note", c.note}});
    }
  j["claims"] = claims;

  const IntegratorCheck& ic = rep.integrator_check;
  json check = {{"ran", ic.ran}, {"used", IntegratorJson(ic.used)}, {"study", IntegratorJson(ic.study)}};
  if (ic.ran) {
    json rows = json::array();
    for (const PlatformReproduction& pl : rep.platforms)
      for (const IntegratorCheckRow* r : {&pl.integrator_check->smc, &pl.integrator_check->smc_clegg}) {
        json row = {{"platform", r->platform}, {"controller", r->controller}, {"status", ToString(r->status)},
                    {"max_rel_diff", r->max_rel_diff}};
        row.update(MetricsJson(r->metrics));
        rows.push_back(row);
      }
    check["rows"] = rows;
    check["claims_changed"] = ic.claims_changed;
  }
  j["integrator_check"] = check;

  json stab = json::array();
  for (const PlatformReproduction& pl : rep.platforms)
    for (const StabilityRow* row : {&pl.stability.smc_flow, &pl.stability.smc_clegg_flow,
                                    &pl.stability.smc_clegg_reset})
      stab.push_back(StabilityJson(*row));
  j["stability"] = stab;
  json maps = json::array();
  for (const PlatformReproduction& pl : rep.platforms) maps.push_back(MapJson(pl.map_flow, compact));
  for (const PlatformReproduction& pl : rep.platforms) maps.push_back(MapJson(pl.map_reset, compact));
  j["stability_maps"] = maps;

  std::vector<const Sweep*> k_cl;
  for (const PlatformReproduction& pl : rep.platforms) k_cl.push_back(&pl.k_cl);
  j["k_cl_sweep"] = SweepJson(k_cl, host_facts);
  j["sample_time_sweep"] = SweepJson(rep, &PlatformReproduction::sample_time, host_facts);
  j["noise_sweep"] = SweepJson(rep, &PlatformReproduction::noise, host_facts);
  j["saturation_sweep"] = SweepJson(rep, &PlatformReproduction::saturation, host_facts);
  j["saturation_sweep"]["base"] = rep.options.saturation_base;
  j["noise_sweep"]["seed"] = rep.study.scenario.noise.seed;

  json mc = json::array();
  for (const MonteCarloResult& m : rep.monte_carlo) mc.push_back(MonteCarloJson(m, rep.options.monte_carlo, compact));
  j["monte_carlo"] = mc;
  json inv = json::array();
  for (const BInvariance& b : rep.b_invariance)
    inv.push_back({{"platform", b.platform}, {"band", rep.options.monte_carlo.band}, {"max_rel_diff", b.max_rel_diff}});
  j["b_invariance"] = inv;
  json margins = json::array();
  for (const PlatformReproduction& pl : rep.platforms)
    for (const ControllerConfig* c : {&rep.smc, &rep.smc_clegg}) {
      json m = DelayMarginJson(c == &rep.smc ? pl.delay_margin.smc : pl.delay_margin.smc_clegg);
      m["platform"] = ToString(pl.platform);
      m["controller"] = c->name;
      margins.push_back(m);
    }
  j["delay_margin"] = margins;

  json versions = json::object();
  for (const auto& [name, value] : Versions()) versions[name] = value;
  j["versions"] = versions;
  if (host_facts) {
    json info = {{"wall_ms", rep.wall_ms}, {"threads", rep.threads}, {"ranks", rep.ranks}, {"runs", rep.runs}};
    info["versions"] = versions;
    info["versions"]["os"] = HostOs();
    j["run_info"] = info;
  }
  return j.dump(indent) + "\n";
}

std::string RunInfoJson(const Reproduction& rep, const std::string& command, const std::string& utc_time) {
  json j = {{"study", rep.study.scenario.name}, {"command", command}, {"finished_utc", utc_time},
            {"wall_ms", rep.wall_ms}, {"threads", rep.threads}, {"ranks", rep.ranks}, {"runs", rep.runs}, {"os", HostOs()}};
  json runs = json::array();
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Table1Row* row : {&pl.table1.smc, &pl.table1.smc_clegg})
      runs.push_back({{"platform", row->run.platform}, {"controller", row->run.controller},
                      {"wall_ms", row->run.wall_ms}});
  j["table1_wall_ms"] = runs;
  return j.dump(1) + "\n";
}

std::vector<std::string> CompareTablesJson(const std::string& expected, const std::string& actual,
                                           const TableTolerance& tolerance) {
  json a, b;
  try {
    a = json::parse(expected);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("the committed tables are not JSON: ") + e.what());
  }
  try {
    b = json::parse(actual);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("the fresh tables are not JSON: ") + e.what());
  }
  std::vector<std::string> out;
  Compare(a, b, "", "", tolerance, &out);
  return out;
}

std::string Table1Text(const Reproduction& rep) {
  std::ostringstream os;
  os << "Table 1 (integrator " << ToString(rep.integrator.method) << ", rtol " << rep.integrator.rtol
     << "): SMC vs SMC+Clegg, delta % = reduction by SMC+Clegg\n";
  os << std::left << std::setw(13) << "platform" << std::setw(8) << "metric" << std::right
     << std::setw(13) << "SMC" << std::setw(13) << "SMC+Clegg" << std::setw(10) << "delta %"
     << std::setw(10) << "paper %" << "  claim\n";
  for (const PaperTable1Row& p : PaperTable1()) {
    os << std::left << std::setw(13) << "(paper)" << std::setw(8) << p.metric << std::right
       << std::setw(13) << Significant(p.smc, 5) << std::setw(13) << Significant(p.smc_clegg, 5)
       << std::setw(10) << Significant(p.delta_percent, 4) << std::setw(10) << Significant(p.delta_percent, 4)
       << "  holds (paper)\n";
  }
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Claim& c : pl.claims) {
      os << std::left << std::setw(13) << c.platform << std::setw(8) << c.metric << std::right << std::setw(13)
         << Significant(c.smc, 5) << std::setw(13) << Significant(c.smc_clegg, 5) << std::setw(10)
         << Significant(c.delta_percent, 4) << std::setw(10) << Significant(c.paper_delta_percent, 4) << "  "
         << (c.holds ? "holds" : "does not hold") << (c.both_track ? "" : " (loop does not settle)") << "\n";
    }
  os << "runs:\n";
  for (const PlatformReproduction& pl : rep.platforms)
    for (const Table1Row* r : {&pl.table1.smc, &pl.table1.smc_clegg}) {
      os << "  " << std::left << std::setw(12) << r->run.platform << std::setw(11) << r->run.controller
         << ToString(r->run.status) << ", max ||e|| " << Significant(r->run.metrics[Metric::kMaxError], 4) << " m, last "
         << Significant(rep.options.tail_window, 3) << " s: max " << Significant(r->evidence.tail_max_error, 3)
         << " m, rms " << Significant(r->evidence.tail_rms_error, 3) << " m, strongest "
         << Significant(r->evidence.dominant_hz, 3) << " Hz (" << Significant(r->evidence.dominant_amplitude, 3)
         << " m), resets " << r->run.metrics.resets() << (r->evidence.tracks ? "" : "  DOES NOT SETTLE") << "\n";
    }
  return os.str();
}

}  // namespace cleggtune
