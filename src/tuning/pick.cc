#include "cleggtune/tuning/pick.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/csv.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/control/effective_type.h"
#include "cleggtune/control/gain_value.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/metrics/metrics.h"
#include "study/ros2_parameters_writer.h"
#include "tuning/results_inputs.h"

namespace cleggtune::tuning {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number as cleggtune writes them (from_chars: no spaces, no hex); "nan"
// and "inf" read as themselves (a row holding one is unusable).
bool ParseNumber(const std::string& s, double* out) {
  if (s.empty()) return false;
  const char* begin = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// Text from a file inside a YAML comment: one line, control bytes escaped.
std::string CommentText(const std::string& s) { return EscapeControlCharacters(s); }

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::string JoinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

bool PickCondition::Holds(double x) const {
  if (op == "<=") return x <= value;
  if (op == "<") return x < value;
  if (op == ">=") return x >= value;
  if (op == ">") return x > value;
  return false;
}

std::string PickCondition::Text() const { return metric + " " + op + " " + Significant(value, 6); }

PickCondition ParsePickCondition(const std::string& text, const std::string& option) {
  const auto fail = [&](const std::string& why) -> PickCondition {
    throw ConfigError("", 0, option,
                      "'" + text + "': " + why + " (expected METRIC OP NUMBER, e.g. 'IAE<=0.02'; METRIC one of " +
                          JoinNames(MetricNames()) + ", OP one of <=, <, >=, >)");
  };
  const std::size_t op_at = text.find_first_of("<>");
  if (op_at == std::string::npos) return fail("no comparison");
  PickCondition c;
  c.metric = Trim(text.substr(0, op_at));
  const bool with_equal = op_at + 1 < text.size() && text[op_at + 1] == '=';
  c.op = text.substr(op_at, with_equal ? 2 : 1);
  const std::string number = Trim(text.substr(op_at + c.op.size()));
  if (c.metric.empty()) return fail("no metric before " + c.op);
  if (std::find(MetricNames().begin(), MetricNames().end(), c.metric) == MetricNames().end())
    return fail("unknown metric '" + c.metric + "'");
  if (number.find_first_of("<>=") != std::string::npos) return fail("more than one comparison");
  if (!ParseNumber(number, &c.value) || !std::isfinite(c.value))
    return fail("'" + number + "' is not a finite number");
  return c;
}

std::string PickRule::Text() const {
  switch (kind) {
    case Kind::kKnee: return "the knee";
    case Kind::kRank: return "rank " + std::to_string(rank);
    case Kind::kWhere: return "min " + minimise + (where ? " where " + where->Text() : std::string());
  }
  return "";
}

const FrontRow& PickRow(const FrontTable& table, const PickRule& rule) {
  if (table.rows.empty()) throw ConfigError("", 0, "--controller", "the front is empty: nothing to pick");
  switch (rule.kind) {
    case PickRule::Kind::kKnee:
      for (const FrontRow& r : table.rows) {
        if (!r.knee) continue;
        if (!r.unusable.empty())
          throw ConfigError(table.path, r.line, "--knee",
                            "the knee (front row " + std::to_string(r.rank) + ") cannot be picked: " + r.unusable +
                                "; pick another row with --rank or --minimise");
        return r;
      }
      throw ConfigError("", 0, "--knee", "the front has no knee (fewer than 3 points?); pick one with --rank");
    case PickRule::Kind::kRank: {
      if (rule.rank < 1 || rule.rank > static_cast<int>(table.rows.size()))
        throw ConfigError("", 0, "--rank",
                          "must be in 1.." + std::to_string(table.rows.size()) + " (the front's rows), got " +
                              std::to_string(rule.rank));
      const FrontRow& r = table.rows[static_cast<std::size_t>(rule.rank - 1)];
      if (!r.unusable.empty())
        throw ConfigError(table.path, r.line, "--rank",
                          "front row " + std::to_string(rule.rank) + " cannot be picked: " + r.unusable);
      return r;
    }
    case PickRule::Kind::kWhere: {
      if (std::find(MetricNames().begin(), MetricNames().end(), rule.minimise) == MetricNames().end())
        throw ConfigError("", 0, "--minimise",
                          "unknown metric '" + rule.minimise + "' (one of " + JoinNames(MetricNames()) + ")");
      const FrontRow* best = nullptr;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const FrontRow& r : table.rows) {
        if (!r.unusable.empty()) continue;  // counted by PickFromResults
        if (rule.where) {
          const double v = table.Metric(r, rule.where->metric);
          lo = std::min(lo, v);
          hi = std::max(hi, v);
          if (!rule.where->Holds(v)) continue;
        }
        const double f = table.Metric(r, rule.minimise);
        if (!best || f < table.Metric(*best, rule.minimise)) best = &r;  // ties: the lower rank
      }
      if (!best && !rule.where)
        throw ConfigError(table.path, 0, "--minimise", "no row of the front can be picked (every row has a value "
                                                      "that is not a finite number)");
      if (!best)
        throw ConfigError("", 0, "--where",
                          "no front row has " + rule.where->Text() + " (on this front " + rule.where->metric +
                              " spans [" + Significant(lo, 6) + ", " + Significant(hi, 6) + "])");
      return *best;
    }
  }
  throw std::logic_error("PickRow: unknown rule");
}

namespace {

// The study's controller `name`, whose type's gains a front row must give.
const ControllerConfig& ControllerNamed(const StudyConfig& study, const std::string& name) {
  return *std::find_if(study.controllers.begin(), study.controllers.end(),
                       [&](const ControllerConfig& c) { return c.name == name; });
}

// Marks the rows whose gains of `c`'s type are not finite numbers (an empty
// cell is one too: the row does not say the gain): they cannot be picked.
// Returns their lines, with the rows already unusable for their metrics.
std::vector<int> MarkUnusableRows(const ControllerConfig& c, FrontTable* t) {
  std::vector<int> lines;
  for (FrontRow& row : t->rows) {
    for (std::size_t g = 0; g < t->gain_names.size() && row.unusable.empty(); ++g) {
      if (c.HasKey(t->gain_names[g]) && !std::isfinite(row.gains[g]))
        row.unusable = t->gain_names[g] + " is " + (std::isnan(row.gains[g]) ? "empty or nan" : "infinite");
    }
    if (!row.unusable.empty()) lines.push_back(row.line);
  }
  return lines;
}

// The controller `name` with `row`'s gains, each checked against its type's
// spec before it is set, then the type's rules (IsValid): what `simulate`
// accepts, and nothing else reaches a study or a ROS 2 parameter file.
ControllerConfig WithGains(const StudyConfig& study, const std::string& name, const FrontTable& t,
                           const FrontRow& row) {
  ControllerConfig c = ControllerNamed(study, name);
  for (std::size_t g = 0; g < t.gain_names.size() && g < row.gains.size(); ++g) {
    const std::string& key = t.gain_names[g];
    if (!c.HasKey(key)) continue;
    std::string why;
    if (!AcceptsGainValue(c, key, row.gains[g], &why))
      throw ConfigError(t.path, row.line, key,
                        "front row " + std::to_string(row.rank) + " cannot be used: " + why + " (a " + c.type +
                            " controller does not accept it; simulate would refuse it too)");
    c.Set(key, row.gains[g]);
  }
  std::string why;
  if (!c.IsValid(&why))
    throw ConfigError(t.path, row.line, "", "front row " + std::to_string(row.rank) + " cannot be used: " + why);
  return c;
}

}  // namespace

Pick PickFromResults(const std::string& dir, const std::string& controller, const PickRule& rule) {
  Pick p;
  p.results_dir = dir;
  p.controller_name = controller;
  p.rule = rule;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ConfigError(dir, 0, "", "not a directory (give a results directory of `cleggtune tune`)");
  const std::string study_path = dir + "/study.yaml";
  if (!ExistsInside(dir, "study.yaml"))
    throw ConfigError(dir, 0, "", "has no study.yaml: not a results directory of `cleggtune tune`");
  p.study = LoadResultsStudy(dir);
  std::vector<std::string> names;
  for (const ControllerConfig& c : p.study.controllers) names.push_back(c.name);
  if (std::find(names.begin(), names.end(), controller) == names.end())
    throw ConfigError("", 0, "--controller", QuoteExcerpt(controller) + " is not a controller of " + study_path + " (" +
                                                 JoinNames(names) + ")");
  const ControllerConfig& base = ControllerNamed(p.study, controller);
  const std::string front_name = "front_" + SafeFileName(controller) + ".csv";
  const std::string front_path = dir + "/" + front_name;
  if (!ExistsInside(dir, front_name))
    throw ConfigError("", 0, "--controller", "'" + controller + "' was not tuned in " + dir + " (no " + front_path + ")");
  {
    InputFile file = InputFile::OpenInside(dir, front_name, "front", kMaxResultsCsvBytes);
    p.front = ReadFrontTable(file);
  }
  ClearAbsentGains(base.type, &p.front);  // older files hold 0 for K_Cl of a type without a reset
  p.skipped_lines = MarkUnusableRows(base, &p.front);
  p.row = PickRow(p.front, rule);
  p.controller = WithGains(p.study, controller, p.front, p.row);

  const std::string summary_path = dir + "/summary.json";
  if (ExistsInside(dir, "summary.json")) {
    const nlohmann::json j = ReadResultsJson(dir, "summary.json");
    if (const nlohmann::json* o = JsonMember(j, "objectives", summary_path, ""); o && !o->is_null()) {
      if (!o->is_array()) throw ConfigError(summary_path, 0, "objectives", "expected a list of 2 metric names");
      std::vector<std::string> objectives;
      for (std::size_t i = 0; i < o->size(); ++i)
        objectives.push_back(JsonString((*o)[i], summary_path, "objectives[" + std::to_string(i) + "]"));
      const auto checked = CheckObjectives(objectives, summary_path, 0, "objectives");
      p.objectives = {checked[0], checked[1]};
    }
    if (const nlohmann::json* robust = JsonMember(j, "robust", summary_path, ""); robust && robust->is_object()) {
      RobustSummary r;
      if (const auto* v = JsonMember(*robust, "samples", summary_path, "robust"))
        r.samples = JsonInt(*v, summary_path, "robust.samples");
      if (const auto* v = JsonMember(*robust, "statistic", summary_path, "robust"))
        r.statistic = JsonString(*v, summary_path, "robust.statistic");
      if (const auto* v = JsonMember(*robust, "alpha", summary_path, "robust"))
        r.alpha = JsonNumber(*v, summary_path, "robust.alpha");
      p.robust = r;
    }
    if (const nlohmann::json* c = JsonMember(j, "constraints", summary_path, ""); c && c->is_array()) {
      for (const nlohmann::json& item : *c) {
        if (item.is_object() && item.contains("metric") && item["metric"] == "max_error" && item.contains("max") &&
            item["max"].is_number())
          p.max_error_bound = item["max"].get<double>();
      }
    }
  }
  const std::string nominal_name = "front_" + SafeFileName(controller) + "_nominal.csv";
  if (p.robust && ExistsInside(dir, nominal_name)) {
    InputFile file = InputFile::OpenInside(dir, nominal_name, "front", kMaxResultsCsvBytes);
    FrontTable nominal = ReadFrontTable(file);
    ClearAbsentGains(base.type, &nominal);
    MarkUnusableRows(base, &nominal);
    try {
      p.nominal_row = PickRow(nominal, rule);
    } catch (const ConfigError&) {
      // The rule picks nothing on the nominal front: no comparison.
    }
    if (p.nominal_row) {
      p.nominal_controller = WithGains(p.study, controller, nominal, *p.nominal_row);
      p.nominal_front = std::move(nominal);
    }
  }
  return p;
}

std::string EffectiveText(const Pick& pick) {
  const SimulationOptions& sim = pick.study.scenario.simulation;
  return EffectiveControllerOf(pick.controller, sim.duration, sim.integrator.rtol).Text(pick.controller);
}

std::string PickStudyYaml(const Pick& pick, const std::string& command_line) {
  StudyConfig s = pick.study;
  s.scenario.name = pick.study.scenario.name + "_pick";
  s.controllers = {pick.controller};
  std::ostringstream out;
  // Comments hold text from the command line: one line each, escaped.
  out << "# " << CommentText(pick.controller_name) << " picked from " << CommentText(pick.results_dir) << " ("
      << CommentText(pick.rule.Text()) << "): front row " << pick.row.rank << " of " << pick.front.rows.size()
      << ".\n"
      << "# Written by: " << CommentText(command_line) << "\n";
  if (const std::string effective = EffectiveText(pick); !effective.empty())
    out << "# " << CommentText(pick.controller_name) << " is " << effective << ".\n";
  out << "# Run: cleggtune simulate <this file>\n";
  return out.str() + ToYaml(s);
}

void CheckRos2NodeName(const std::string& node) {
  if (node == "/**") return;
  const auto fail = [&] {
    throw ConfigError("", 0, "--ros2-params",
                      "'" + node + "' is not a ROS 2 node name (letters, digits and '_', not starting with a digit; "
                      "optionally /namespaced/like/this, or /** for every node)");
  };
  if (node.empty()) fail();
  std::size_t i = node[0] == '/' ? 1 : 0;
  while (i <= node.size()) {
    const std::size_t end = std::min(node.find('/', i), node.size());
    const std::string part = node.substr(i, end - i);
    if (part.empty() || std::isdigit(static_cast<unsigned char>(part[0]))) fail();
    for (char ch : part)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) fail();
    i = end + 1;
  }
}

std::string Ros2ParamsYaml(const Pick& pick, const std::string& node) {
  CheckRos2NodeName(node);
  const ControllerConfig& c = pick.controller;
  std::vector<std::string> header = {"ROS 2 parameters of a " + c.type + " controller node: " + CommentText(pick.controller_name) + " picked from " +
           CommentText(pick.results_dir) + " (" + CommentText(pick.rule.Text()) + ", front row " +
           std::to_string(pick.row.rank) + ").",
       "Everything the law and its task need (docs/deploy.md): the controller's keys as in a study's controllers[]",
       "entry and sample_time (the study's simulation.sample_time), then the study's key paths (plant.*, reference.*,",
       "limits when set). SI units, angles in rad (reference.tilt_deg in deg).",
       "Load with: ros2 run <package> <executable> --ros-args --params-file <this file>"};
  if (const std::string effective = EffectiveText(pick); !effective.empty())
    header.push_back(CommentText(pick.controller_name) + " is " + effective + ".");
  return Ros2ParameterYaml(pick.study, c, node, header);
}

std::string PickSummaryText(const Pick& pick) {
  std::ostringstream out;
  out << pick.controller_name << ": picked " << pick.rule.Text() << ", front row " << pick.row.rank << " of "
      << pick.front.rows.size() << "\n";
  if (!pick.skipped_lines.empty()) {
    out << "  skipped " << pick.skipped_lines.size() << " front row(s) with a value that is not a finite number ("
        << pick.front.path << " line";
    for (std::size_t i = 0; i < pick.skipped_lines.size() && i < 5; ++i)
      out << (i ? ", " : " ") << pick.skipped_lines[i];
    if (pick.skipped_lines.size() > 5) out << ", ...";
    out << ")\n";
  }
  out << "  gains:";
  bool first = true;
  for (std::size_t g = 0; g < pick.front.gain_names.size(); ++g) {
    const std::string& name = pick.front.gain_names[g];
    if (!pick.controller.HasKey(name)) continue;
    out << (first ? " " : ", ") << name << " " << Significant(pick.controller.Get(name), 6);
    first = false;
  }
  out << "\n";
  if (const std::string effective = EffectiveText(pick); !effective.empty()) out << "  " << effective << "\n";
  out << "  on a search bound: ";
  if (pick.row.on_bound.empty()) {
    out << "no\n";
  } else {
    out << "yes, " << JoinNames(pick.row.on_bound)
        << " (there the bound, not the plant, limits the point: widen it in the recipe to see past it)\n";
  }
  const std::vector<std::string>& shown = MetricNames();
  if (pick.robust) {
    out << "  robust statistics (" << pick.robust->statistic;
    if (pick.robust->statistic == "cvar") out << ", alpha " << Significant(pick.robust->alpha, 4);
    out << " over " << pick.robust->samples << " plant samples):";
  } else {
    out << "  metrics (nominal plant):";
  }
  const auto has = [](const FrontTable& t, const std::string& m) {
    return std::find(t.metric_names.begin(), t.metric_names.end(), m) != t.metric_names.end();
  };
  for (const std::string& m : shown) {
    if (has(pick.front, m))  // a file older than a metric lacks its column
      out << " " << m << " " << Significant(pick.front.Metric(pick.row, m), 5);
  }
  out << "\n";
  if (pick.nominal_row) {
    out << "  the same rule on the nominal front: row " << pick.nominal_row->rank << ", under the samples:";
    for (const std::string& m : shown) {
      if (has(*pick.nominal_front, "sampled_" + m))
        out << " " << m << " " << Significant(pick.nominal_front->Metric(*pick.nominal_row, "sampled_" + m), 5);
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace cleggtune::tuning
