#include "cleggtune/tuning/compare_results.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/output_directory.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "cleggtune/tuning/front_file.h"
#include "cleggtune/tuning/recipe.h"
#include "tuning/results_inputs.h"

namespace cleggtune::tuning {
namespace {

using nlohmann::json;

// A front_<controller>.csv (front_file.h): the objective columns and every
// gain column of ClosedLoopProblem::GainNames() the file has (NaN where the
// front's type lacks the gain, whatever an older file holds there). Rows
// whose objectives or gains of the front's type are not finite are skipped;
// returns their count.
std::size_t ReadFrontFile(const std::string& dir, const std::string& name, const std::array<std::string, 2>& objectives,
                          ComparedFront* front) {
  InputFile file = InputFile::OpenInside(dir, name, "front", kMaxResultsCsvBytes);
  FrontTable table = ReadFrontTable(file);
  ClearAbsentGains(front->type, &table);
  const auto index = [](const std::vector<std::string>& names, const std::string& n) -> std::ptrdiff_t {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : it - names.begin();
  };
  std::array<std::ptrdiff_t, 2> obj{index(table.metric_names, objectives[0]), index(table.metric_names, objectives[1])};
  for (int i = 0; i < 2; ++i)
    if (obj[i] < 0)
      throw ConfigError(table.path, 1, "", "has no column '" + objectives[i] + "' (an objective of the study)");
  const ControllerTypeInfo* type = FindControllerType(front->type);
  std::vector<std::ptrdiff_t> gain_columns;
  std::vector<bool> type_gain;
  for (const std::string& g : ClosedLoopProblem::GainNames()) {
    if (const std::ptrdiff_t c = index(table.gain_names, g); c >= 0) {
      front->gain_names.push_back(g);
      gain_columns.push_back(c);
      type_gain.push_back(type && type->FindKey(g));
    }
  }
  std::size_t skipped = 0;
  for (const FrontRow& row : table.rows) {
    ObjectivePoint p;
    bool finite = true;
    for (int i = 0; i < 2; ++i) {
      p[i] = row.metrics[static_cast<std::size_t>(obj[i])];
      finite = finite && std::isfinite(p[i]);
    }
    std::vector<double> gains;
    for (std::size_t k = 0; k < gain_columns.size(); ++k) {
      const double v = row.gains[static_cast<std::size_t>(gain_columns[k])];
      if (type_gain[k]) finite = finite && std::isfinite(v);
      gains.push_back(v);
    }
    if (!finite) {
      ++skipped;
      continue;
    }
    front->points.push_back(p);
    front->gains.push_back(std::move(gains));
    front->ranks.push_back(row.rank);
  }
  return skipped;
}

std::string Title(const std::vector<const TunedResults*>& members) {
  std::string names;
  for (const TunedResults* r : members) names += (names.empty() ? "" : " + ") + r->study;
  return names + " (" + members.front()->platform + " platform)";
}

}  // namespace

TunedResults LoadTunedResults(const std::string& dir) {
  TunedResults r;
  r.dir = dir;
  const std::string summary_path = dir + "/summary.json";
  const bool have_summary = ExistsInside(dir, "summary.json");
  if (!have_summary && !ExistsInside(dir, "recipe.yaml"))
    throw ConfigError(summary_path, 0, "",
                      "does not exist (nor does recipe.yaml beside it): " + dir +
                          " is not a results directory of `cleggtune tune`");
  StudyConfig study = LoadResultsStudy(dir);
  if (have_summary) {
    const json j = ReadResultsJson(dir, "summary.json");
    const json* name = JsonMember(j, "study", summary_path, "");
    if (!name) throw ConfigError(summary_path, 0, "study", "missing: not the summary.json of `cleggtune tune`");
    r.study = JsonString(*name, summary_path, "study");
    const json* status = JsonMember(j, "status", summary_path, "");
    r.status = status ? JsonString(*status, summary_path, "status") : "completed";
    const json* objectives = JsonMember(j, "objectives", summary_path, "");
    if (!objectives || !objectives->is_array())
      throw ConfigError(summary_path, 0, "objectives", "expected a list of 2 metric names");
    std::vector<std::string> names;
    for (std::size_t i = 0; i < objectives->size(); ++i)
      names.push_back(JsonString((*objectives)[i], summary_path, "objectives[" + std::to_string(i) + "]"));
    r.objectives = CheckObjectives(names, summary_path, 0, "objectives");
    const json* controllers = JsonMember(j, "controllers", summary_path, "");
    if (!controllers || !controllers->is_array())
      throw ConfigError(summary_path, 0, "controllers", "expected a list of the tuned controllers");
    for (std::size_t i = 0; i < controllers->size(); ++i) {
      const std::string key = "controllers[" + std::to_string(i) + "]";
      const json& c = (*controllers)[i];
      ComparedFront f;
      const json* controller = JsonMember(c, "controller", summary_path, key);
      if (!controller) throw ConfigError(summary_path, 0, key + ".controller", "missing");
      f.name = JsonString(*controller, summary_path, key + ".controller");
      const json* type = JsonMember(c, "type", summary_path, key);
      f.type = type ? JsonString(*type, summary_path, key + ".type") : "";
      if (!f.type.empty() && !FindControllerType(f.type))
        throw ConfigError(summary_path, 0, key + ".type", "unknown controller type " + QuoteExcerpt(f.type));
      r.fronts.push_back(std::move(f));
    }
    if (r.fronts.empty()) throw ConfigError(summary_path, 0, "controllers", "lists no tuned controller");
  } else {
    // A results directory committed without its (large) summary.json: the
    // objectives from recipe.yaml, the tuned controllers are those of
    // study.yaml that have a front file.
    r.study = study.scenario.name;
    r.objectives = LoadResultsRecipe(dir).objectives;
    for (const ControllerConfig& c : study.controllers) {
      if (!ExistsInside(dir, "front_" + SafeFileName(c.name) + ".csv")) continue;
      ComparedFront f;
      f.name = c.name;
      f.type = c.type;
      r.fronts.push_back(std::move(f));
    }
    if (r.fronts.empty())
      throw ConfigError(summary_path, 0, "",
                        "does not exist, and no controller of " + dir + "/study.yaml has a front_<controller>.csv: "
                        "not the results of `cleggtune tune`");
  }
  r.platform = ToString(study.scenario.plant.platform);
  study.scenario.name.clear();
  study.controllers.clear();
  study.path.clear();
  r.scenario_key = ToYaml(study);
  for (ComparedFront& f : r.fronts) {
    const std::string name = "front_" + SafeFileName(f.name) + ".csv";
    f.dir = dir;
    if (const std::size_t skipped = ReadFrontFile(dir, name, r.objectives, &f); skipped > 0)
      r.notes.push_back(std::to_string(skipped) + " row(s) of " + dir + "/" + name +
                        " skipped: an objective or a gain is not a finite number");
  }
  return r;
}

ComparisonResult CompareResults(const std::vector<TunedResults>& results, const CompareOptions& options) {
  ComparisonResult out;
  // Groups in order of first appearance.
  std::vector<std::vector<const TunedResults*>> groups;
  for (const TunedResults& r : results) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.front()->scenario_key == r.scenario_key; });
    if (it == groups.end()) groups.push_back({&r});
    else it->push_back(&r);
  }
  std::set<std::size_t> used_pairs;
  for (const auto& members : groups) {
    ComparisonGroup g;
    g.title = Title(members);
    std::vector<ComparedFront> fronts;
    std::map<std::string, std::string> owner;
    for (const TunedResults* r : members) {
      g.dirs.push_back(r->dir);
      if (r->objectives != members.front()->objectives)
        throw ConfigError(r->dir + "/summary.json", 0, "objectives",
                          "the objectives (" + r->objectives[0] + ", " + r->objectives[1] + ") differ from those of " +
                              members.front()->dir + " (" + members.front()->objectives[0] + ", " +
                              members.front()->objectives[1] + "): fronts of one scenario must share them");
      g.notes.insert(g.notes.end(), r->notes.begin(), r->notes.end());
      if (!r->status.empty() && r->status != "completed")
        g.notes.push_back("the study in " + r->dir + " did not complete (" + r->status + "): its fronts may be short of "
                          "what the budget would find");
      for (const ComparedFront& f : r->fronts) {
        if (owner.count(f.name))
          throw ConfigError(r->dir + "/summary.json", 0, "controllers",
                            "controller '" + f.name + "' is also in " + owner[f.name] +
                                ", which has the same scenario: rename one of them to compare both");
        owner[f.name] = r->dir;
        fronts.push_back(f);
      }
    }
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    if (options.pairs.empty()) {
      pairs = DefaultPairs(fronts);
    } else {
      const auto index = [&](const std::string& name) -> std::ptrdiff_t {
        for (std::size_t i = 0; i < fronts.size(); ++i)
          if (fronts[i].name == name) return static_cast<std::ptrdiff_t>(i);
        return -1;
      };
      for (std::size_t p = 0; p < options.pairs.size(); ++p) {
        const std::ptrdiff_t a = index(options.pairs[p].first), b = index(options.pairs[p].second);
        if (a < 0 || b < 0) continue;
        pairs.emplace_back(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
        used_pairs.insert(p);
      }
    }
    g.comparison = CompareFronts(std::move(fronts), pairs, members.front()->objectives, options.front);
    out.groups.push_back(std::move(g));
  }
  for (std::size_t p = 0; p < options.pairs.size(); ++p) {
    if (!used_pairs.count(p))
      throw ConfigError("--pair", 0, "",
                        "'" + options.pairs[p].first + ":" + options.pairs[p].second +
                            "' names a controller that no compared scenario has (both must be in one scenario)");
  }
  return out;
}

std::string ComparisonReport(const ComparisonResult& r) {
  std::ostringstream md;
  md << "# Pareto fronts compared\n\n";
  md << "Inputs:";
  for (const ComparisonGroup& g : r.groups)
    for (const std::string& d : g.dirs) md << " `" << d << "`";
  md << ". Each group below holds the directories of one scenario; its fronts are compared on one normalisation.\n\n";
  if (r.figure.find("fronts.png") != std::string::npos)
    md << "![All fronts, one panel per scenario](fronts.png)\n\n"
       << "Figure: every front as its attained staircase on log axes (decimated for drawing), dots at each front's "
          "log knee (farthest below the chord in log coordinates; not tune's knee, which pick --knee picks). Vector version: fronts.svg.\n\n";
  else
    md << "Figure: " << r.figure << ".\n\n";
  for (const ComparisonGroup& g : r.groups) {
    md << ComparisonMarkdown(g.comparison, g.title);
    for (const std::string& n : g.notes) md << "Note: " << n << ".\n\n";
  }
  return md.str();
}

std::string ComparisonJson(const ComparisonResult& r, int indent) {
  json j;
  j["figure"] = r.figure;
  j["groups"] = json::array();
  for (const ComparisonGroup& g : r.groups) {
    const FrontComparison& c = g.comparison;
    json jg;
    jg["title"] = g.title;
    jg["dirs"] = g.dirs;
    jg["notes"] = g.notes;
    jg["objectives"] = {c.objectives[0], c.objectives[1]};
    jg["common"] = {{"ideal", {c.common.normalisation.ideal[0], c.common.normalisation.ideal[1]}},
                    {"nadir", {c.common.normalisation.nadir[0], c.common.normalisation.nadir[1]}},
                    {"reference_point", {c.common.reference[0], c.common.reference[1]}},
                    {"reference_point_normalised", {c.common.reference_normalised[0], c.common.reference_normalised[1]}}};
    jg["fronts"] = json::array();
    for (std::size_t i = 0; i < c.fronts.size(); ++i) {
      json share = json::object();
      for (std::size_t k = 0; k < c.fronts.size(); ++k)
        if (k != i) share[c.fronts[k].name] = c.dominated_share[i][k];
      jg["fronts"].push_back({{"controller", c.fronts[i].name},
                              {"type", c.fronts[i].type},
                              {"points", c.fronts[i].points.size()},
                              {"common_hypervolume", c.hypervolume[i]},
                              {"dominated_share", share}});
    }
    jg["pairs"] = json::array();
    for (const PairVerdict& v : c.pairs) {
      json regions = json::object();
      for (int k = 0; k < kFrontRegions; ++k) {
        const RegionGap& rg = v.local.regions[k];
        regions[RegionName(static_cast<FrontRegion>(k), c.objectives)] = {
            {"points", rg.points}, {"gap_a", rg.gap_a}, {"gap_b", rg.gap_b}, {"advantage", rg.advantage}};
      }
      jg["pairs"].push_back({{"a", c.fronts[v.a].name},
                             {"b", c.fronts[v.b].name},
                             {"outcome", v.outcome},
                             {"hypervolume_a", v.hypervolume_a},
                             {"hypervolume_b", v.hypervolume_b},
                             {"hypervolume_change", v.hypervolume_change},
                             {"share_b_dominated_by_a", v.share_b_dominated_by_a},
                             {"share_a_dominated_by_b", v.share_a_dominated_by_b},
                             {"union_points", v.local.union_points},
                             {"log_knee", {v.local.knee[0], v.local.knee[1]}},
                             {"log_knee_t", v.local.knee_t},
                             {"regions", regions},
                             {"verdict", v.text}});
    }
    j["groups"].push_back(jg);
  }
  j["definitions"] = {
      {"gap", "gap_F(p) = min over q in F of max(q1/p1, q2/p2), p on the non-dominated union U of the pair"},
      {"regions", "t = (u1 + 1 - u2)/2, u = log-normalised over U; log-knee region |t - t_knee| <= w"},
      {"log_knee", "the point of U farthest below the chord between U's ends in log coordinates (tune's knee: in "
                   "linear coordinates normalised to [0, 1])"},
      {"advantage", "G_B / G_A - 1, G = geometric mean of gap over U's points in the region"}};
  return j.dump(indent);
}

void WriteComparison(ComparisonResult& r, const CompareOptions& options) {
  OutputDirectory out = OutputDirectory::Open(options.out_dir, "compare", {.overwrite = options.overwrite});
  out.CheckTargets({"report.md", "report.html", "comparison.json", "fronts.svg", "fronts.png"});
  OutputDirectory::Transaction set = out.Begin();
  if (!options.draw_figure) {
    r.figure = "not drawn (disabled)";
  } else if (!GnuplotAvailable()) {
    r.figure = "not drawn: gnuplot not found on PATH";
  } else {
    std::vector<FrontComparison> comparisons;
    std::vector<std::string> titles;
    for (const ComparisonGroup& g : r.groups) {
      comparisons.push_back(g.comparison);
      titles.push_back(g.title);
    }
    try {
      DrawFigure(ComparisonFigure(comparisons, titles, set.StagedPath("fronts")));
      r.figure = "fronts.svg, fronts.png";
    } catch (const Cancelled&) {
      throw;  // Ctrl-C while gnuplot ran: nothing is committed
    } catch (const std::exception& e) {
      r.figure = std::string("not drawn: ") + e.what();
    }
  }
  set.Write("report.md", ComparisonReport(r));
  if (options.html) set.Write("report.html", options.html(r));
  set.Write("comparison.json", ComparisonJson(r) + "\n");
  ThrowIfCancelled();  // Ctrl-C: nothing is committed
  set.Commit();
}

}  // namespace cleggtune::tuning
