#include "cleggtune/tuning/pick.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cleggtune/common/config_error.h"
#include "cleggtune/common/file_name.h"
#include "cleggtune/common/input_file.h"
#include "cleggtune/common/number_format.h"
#include "cleggtune/metrics/metrics.h"
#include "config/yaml_reader.h"

namespace cleggtune::tuning {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One CSV record (RFC 4180 quoting).
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

bool ParseNumber(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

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

// A double as a YAML literal that ROS 2 reads as a double: always with a '.'
// or an exponent, and the shortest form that reads back to the same bits.
std::string RosDouble(double v) {
  std::string s = yaml::FormatNumber(v);  // "28", "0.8", "1.0e-05", ".inf"
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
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

double FrontTable::Metric(const FrontRow& row, const std::string& name) const {
  for (std::size_t i = 0; i < metric_names.size() && i < row.metrics.size(); ++i)
    if (metric_names[i] == name) return row.metrics[i];
  return kNaN;
}

FrontTable ReadFrontTable(const std::string& path) {
  std::istringstream in(InputFile::Open(path, "front").ReadAll());
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = SplitCsvLine(line);
  if (header.empty() || header[0] != "rank") throw std::runtime_error(path + ":1: expected a front CSV (rank, gains, metrics)");
  FrontTable t;
  // Gains: from column 1 to the first metric; metrics: the numeric columns
  // after them (IAE.., and sampled_IAE.. of a nominal front).
  std::size_t c = 1;
  const auto is_metric = [](const std::string& name) {
    return std::find(MetricNames().begin(), MetricNames().end(), name) != MetricNames().end();
  };
  for (; c < header.size() && !is_metric(header[c]); ++c) t.gain_names.push_back(header[c]);
  std::vector<std::size_t> metric_cols;
  std::size_t on_bound_col = 0, bounds_col = 0, knee_col = 0;
  for (; c < header.size(); ++c) {
    const std::string& h = header[c];
    if (h == "on_bound") on_bound_col = c;
    else if (h == "bounds") bounds_col = c;
    else if (h == "knee") knee_col = c;
    else if (is_metric(h) || (h.rfind("sampled_", 0) == 0 && is_metric(h.substr(8)))) {
      t.metric_names.push_back(h);
      metric_cols.push_back(c);
    }
  }
  if (t.metric_names.empty() || !bounds_col || !knee_col)
    throw std::runtime_error(path + ":1: expected metric, bounds and knee columns");
  (void)on_bound_col;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    const std::string where = path + ":" + std::to_string(line_no);
    if (f.size() != header.size())
      throw std::runtime_error(where + ": expected " + std::to_string(header.size()) + " fields, got " +
                               std::to_string(f.size()));
    FrontRow row;
    double rank = 0;
    if (!ParseNumber(f[0], &rank)) throw std::runtime_error(where + ": rank '" + f[0] + "' is not a number");
    row.rank = static_cast<int>(rank);
    for (std::size_t g = 0; g < t.gain_names.size(); ++g) {
      double v = kNaN;
      if (!f[1 + g].empty() && !ParseNumber(f[1 + g], &v))
        throw std::runtime_error(where + ": " + t.gain_names[g] + " '" + f[1 + g] + "' is not a number");
      row.gains.push_back(v);
    }
    for (std::size_t m = 0; m < metric_cols.size(); ++m) {
      double v = kNaN;
      const std::string& cell = f[metric_cols[m]];
      if (cell != "nan" && !ParseNumber(cell, &v))
        throw std::runtime_error(where + ": " + t.metric_names[m] + " '" + cell + "' is not a number");
      row.metrics.push_back(v);
    }
    std::stringstream bs(f[bounds_col]);
    for (std::string b; bs >> b;) row.on_bound.push_back(b);
    row.knee = f[knee_col] == "1";
    t.rows.push_back(std::move(row));
  }
  return t;
}

const FrontRow& PickRow(const FrontTable& table, const PickRule& rule) {
  if (table.rows.empty()) throw ConfigError("", 0, "--controller", "the front is empty: nothing to pick");
  switch (rule.kind) {
    case PickRule::Kind::kKnee:
      for (const FrontRow& r : table.rows)
        if (r.knee) return r;
      throw ConfigError("", 0, "--knee", "the front has no knee (fewer than 3 points?); pick one with --rank");
    case PickRule::Kind::kRank:
      if (rule.rank < 1 || rule.rank > static_cast<int>(table.rows.size()))
        throw ConfigError("", 0, "--rank",
                          "must be in 1.." + std::to_string(table.rows.size()) + " (the front's rows), got " +
                              std::to_string(rule.rank));
      return table.rows[static_cast<std::size_t>(rule.rank - 1)];
    case PickRule::Kind::kWhere: {
      if (std::find(MetricNames().begin(), MetricNames().end(), rule.minimise) == MetricNames().end())
        throw ConfigError("", 0, "--minimise",
                          "unknown metric '" + rule.minimise + "' (one of " + JoinNames(MetricNames()) + ")");
      const FrontRow* best = nullptr;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const FrontRow& r : table.rows) {
        if (rule.where) {
          const double v = table.Metric(r, rule.where->metric);
          lo = std::min(lo, v);
          hi = std::max(hi, v);
          if (!rule.where->Holds(v)) continue;
        }
        const double f = table.Metric(r, rule.minimise);
        if (!best || f < table.Metric(*best, rule.minimise)) best = &r;  // ties: the lower rank
      }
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

ControllerConfig WithGains(const StudyConfig& study, const std::string& name, const FrontTable& t,
                           const FrontRow& row) {
  const auto it = std::find_if(study.controllers.begin(), study.controllers.end(),
                               [&](const ControllerConfig& c) { return c.name == name; });
  ControllerConfig c = *it;
  for (std::size_t g = 0; g < t.gain_names.size() && g < row.gains.size(); ++g) {
    if (c.HasKey(t.gain_names[g]) && !std::isnan(row.gains[g])) c.Set(t.gain_names[g], row.gains[g]);
  }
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
  if (!fs::exists(study_path, ec))
    throw ConfigError(dir, 0, "", "has no study.yaml: not a results directory of `cleggtune tune`");
  p.study = LoadStudyConfig(study_path);
  std::vector<std::string> names;
  for (const ControllerConfig& c : p.study.controllers) names.push_back(c.name);
  if (std::find(names.begin(), names.end(), controller) == names.end())
    throw ConfigError("", 0, "--controller", "'" + controller + "' is not a controller of " + study_path + " (" +
                                                 JoinNames(names) + ")");
  const std::string front_path = dir + "/front_" + SafeFileName(controller) + ".csv";
  if (!fs::exists(front_path, ec))
    throw ConfigError("", 0, "--controller", "'" + controller + "' was not tuned in " + dir + " (no " + front_path + ")");
  try {
    p.front = ReadFrontTable(front_path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(front_path, 0, "", e.what());
  }
  p.row = PickRow(p.front, rule);
  p.controller = WithGains(p.study, controller, p.front, p.row);

  const std::string summary_path = dir + "/summary.json";
  if (fs::exists(summary_path, ec)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(InputFile::Open(summary_path, "summary").ReadAll());
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(summary_path, 0, "", std::string("not JSON: ") + e.what());
    }
    if (j.contains("objectives") && j["objectives"].is_array())
      for (const auto& o : j["objectives"]) p.objectives.push_back(o.get<std::string>());
    if (j.contains("robust") && j["robust"].is_object()) {
      RobustSummary r;
      r.samples = j["robust"].value("samples", 0);
      r.statistic = j["robust"].value("statistic", "");
      r.alpha = j["robust"].value("alpha", 0.0);
      p.robust = r;
    }
  }
  const std::string nominal_path = dir + "/front_" + SafeFileName(controller) + "_nominal.csv";
  if (p.robust && fs::exists(nominal_path, ec)) {
    try {
      FrontTable nominal = ReadFrontTable(nominal_path);
      p.nominal_row = PickRow(nominal, rule);
      p.nominal_controller = WithGains(p.study, controller, nominal, *p.nominal_row);
      p.nominal_front = std::move(nominal);
    } catch (const ConfigError&) {
      // The rule picks nothing on the nominal front: no comparison.
    } catch (const std::runtime_error& e) {
      throw ConfigError(nominal_path, 0, "", e.what());
    }
  }
  return p;
}

std::string PickStudyYaml(const Pick& pick, const std::string& command_line) {
  StudyConfig s = pick.study;
  s.scenario.name = pick.study.scenario.name + "_pick";
  s.controllers = {pick.controller};
  std::ostringstream out;
  out << "# " << pick.controller_name << " picked from " << pick.results_dir << " (" << pick.rule.Text()
      << "): front row " << pick.row.rank << " of " << pick.front.rows.size() << ".\n"
      << "# Written by: " << command_line << "\n"
      << "# Run: cleggtune simulate <this file>\n";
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
  const ControllerTypeInfo* type = FindControllerType(c.type);
  if (!type) throw std::invalid_argument("unknown controller type '" + c.type + "'");
  std::ostringstream y;
  y << "# ROS 2 parameters of a " << c.type << " controller node: " << pick.controller_name << " picked from "
    << pick.results_dir << " (" << pick.rule.Text() << ", front row " << pick.row.rank << ").\n"
    << "# Units: lambda1 1/s, kD m/s, delta m, sample_time s (the controller's period Ts).\n"
    << "# Load with: ros2 run <package> <executable> --ros-args --params-file <this file>\n"
    << (node == "/**" || node.find_first_of("/") != std::string::npos ? yaml::QuoteString(node) : node) << ":\n"
    << "  ros__parameters:\n"
    << "    controller_type: " << yaml::QuoteString(c.type) << "\n";
  for (const ControllerKey& key : type->keys) {
    y << "    " << key.name << ": ";
    if (std::holds_alternative<int ControllerConfig::*>(key.member)) {
      y << c.*std::get<int ControllerConfig::*>(key.member);
    } else {
      y << RosDouble(c.*std::get<double ControllerConfig::*>(key.member));
    }
    y << "\n";
  }
  y << "    sample_time: " << RosDouble(pick.study.scenario.simulation.sample_time) << "\n";
  return y.str();
}

std::string PickSummaryText(const Pick& pick) {
  std::ostringstream out;
  out << pick.controller_name << ": picked " << pick.rule.Text() << ", front row " << pick.row.rank << " of "
      << pick.front.rows.size() << "\n  gains:";
  bool first = true;
  for (std::size_t g = 0; g < pick.front.gain_names.size(); ++g) {
    const std::string& name = pick.front.gain_names[g];
    if (!pick.controller.HasKey(name)) continue;
    out << (first ? " " : ", ") << name << " " << Significant(pick.controller.Get(name), 6);
    first = false;
  }
  out << "\n  on a search bound: ";
  if (pick.row.on_bound.empty()) {
    out << "no\n";
  } else {
    out << "yes, " << JoinNames(pick.row.on_bound)
        << " (there the bound, not the plant, limits the point: widen it in the recipe to see past it)\n";
  }
  const std::vector<std::string> shown = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  if (pick.robust) {
    out << "  robust statistics (" << pick.robust->statistic;
    if (pick.robust->statistic == "cvar") out << ", alpha " << Significant(pick.robust->alpha, 4);
    out << " over " << pick.robust->samples << " plant samples):";
  } else {
    out << "  metrics (nominal plant):";
  }
  for (const std::string& m : shown) out << " " << m << " " << Significant(pick.front.Metric(pick.row, m), 5);
  out << "\n";
  if (pick.nominal_row) {
    out << "  the same rule on the nominal front: row " << pick.nominal_row->rank << ", under the samples:";
    for (const std::string& m : shown)
      out << " " << m << " " << Significant(pick.nominal_front->Metric(*pick.nominal_row, "sampled_" + m), 5);
    out << "\n";
  }
  return out.str();
}

}  // namespace cleggtune::tuning
