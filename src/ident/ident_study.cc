// Loading of the excite and identify study files (keys: docs/identification.md).
#include "cleggtune/ident/ident_study.h"

#include <cmath>
#include <sstream>

#include "cleggtune/common/config_error.h"
#include "config/yaml_reader.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;
using yaml::Range;

bool IsAbsentOrNull(const ConfigNode& node) { return !node.IsPresent() || node.IsNull(); }

yaml::ComposeOptions ExciteComposeOptions() {
  yaml::ComposeOptions o;
  o.include_keys = {"plant"};  // `plant: identified.yaml` excites an identified platform
  o.kind = "excite study";
  return o;
}

void ReadColumns(const ConfigNode& node, LogColumns* c, bool for_writing = false) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys(for_writing ? std::vector<std::string>{"t", "u_ref", "omega_ref", "u", "omega"}
                             : std::vector<std::string>{"t", "u_ref", "omega_ref", "u", "omega", "t_command"});
  node.Read("t", &c->t);
  node.Read("u_ref", &c->u_ref);
  node.Read("omega_ref", &c->omega_ref);
  node.Read("u", &c->u);
  node.Read("omega", &c->omega);
  if (!for_writing) node.Read("t_command", &c->t_command);
  const char* keys[6] = {"t", "u_ref", "omega_ref", "u", "omega", "t_command"};
  const std::string* names[6] = {&c->t, &c->u_ref, &c->omega_ref, &c->u, &c->omega, &c->t_command};
  const int count = c->t_command.empty() ? 5 : 6;
  for (int i = 0; i < count; ++i) {
    if (names[i]->empty()) node[keys[i]].Fail("column names must not be empty");
    // A name the CSV writer cannot write so that the reader reads it back.
    if (for_writing) {
      const std::string problem = ColumnNameProblem(*names[i]);
      if (!problem.empty()) {
        node[keys[i]].Fail("column name '" + *names[i] + "' " + problem +
                           "; the log could not be read back as written (use letters, digits, '.', '_', '/')");
      }
    }
    for (int j = 0; j < i; ++j) {
      if (*names[i] == *names[j]) node.Fail("two quantities map to the same column '" + *names[i] + "'");
    }
  }
}

// B of a `plant:` block (the other plant keys of SPEC §5 are accepted so that
// a study's or an identified.yaml's plant can be used, and ignored here).
void ReadPlantB(const ConfigNode& node, std::array<double, 6>* B) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"l1", "l2", "l3", "lm", "a", "b", "B", "platform", "velocity_loop_gain", "nominal_B",
                  "initial_state", "include"});
  if (const ConfigNode b = node["B"]; b.IsPresent()) {
    *B = b.AsDoubleArray<6>();
    b[0].AsDouble(Range::Positive());
    b[1].AsDouble(Range::Positive());
  }
}

void ReadSignal(const ConfigNode& node, double sample_time, ExcitationSignal* s) {
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"type", "amplitude", "offset", "period", "prbs_order", "frequencies", "f_min",
                  "f_max", "components"});
  if (const ConfigNode type = node["type"]; type.IsPresent()) {
    ParseSignalType(type.AsChoice({"constant", "steps", "prbs", "multisine"}), &s->type);
  }
  node.Read("amplitude", &s->amplitude, Range::NonNegative());
  node.Read("offset", &s->offset);
  node.Read("period", &s->period, Range::AtLeast(sample_time, "excitation.sample_time"));
  node.Read("prbs_order", &s->prbs_order, Range::Closed(2, 20));
  const double nyquist = 0.5 / sample_time;
  if (const ConfigNode f = node["frequencies"]; f.IsPresent()) {
    s->frequencies = f.AsDoubles(ConfigNode::kAnyLength, Range::Positive());
    for (std::size_t i = 0; i < s->frequencies.size(); ++i) {
      if (!(s->frequencies[i] < nyquist)) {
        f[i].Fail("must be below the Nyquist frequency 1 / (2 sample_time) = " + yaml::FormatNumber(nyquist) + " Hz");
      }
    }
  }
  node.Read("f_min", &s->f_min, Range::Positive());
  node.Read("f_max", &s->f_max, Range::Positive());
  if (node.Has("f_max") && !(s->f_max < nyquist)) {
    node["f_max"].Fail("must be below the Nyquist frequency 1 / (2 sample_time) = " + yaml::FormatNumber(nyquist) + " Hz");
  }
  if (s->f_max < s->f_min) node["f_max"].Fail("must be >= f_min (" + yaml::FormatNumber(s->f_min) + ")");
  node.Read("components", &s->components, Range::Closed(1, 200));
}

ExciteStudy ReadExciteStudy(const ConfigNode& root) {
  if (!root.IsMap()) root.Fail("expected a map of excite study keys (name, output, plant, excitation, noise), got " + root.Describe());
  root.CheckKeys({"name", "output", "columns", "precision", "plant", "excitation", "noise"});
  ExciteStudy s;
  s.path = root.file();
  root.Read("name", &s.name);
  if (s.name.empty()) root["name"].Fail("must not be empty");
  s.output = "results/" + s.name + "/excitation.csv";
  if (const ConfigNode out = root["output"]; out.IsPresent()) s.output = out.ResolvePath(out.AsString());
  ReadColumns(root["columns"], &s.columns, /*for_writing=*/true);
  root.Read("precision", &s.precision, Range::Closed(3, 17));
  ExcitationConfig& c = s.excitation;
  ReadPlantB(root["plant"], &c.B);

  if (const ConfigNode e = root["excitation"]; !IsAbsentOrNull(e)) {
    e.CheckKeys({"duration", "sample_time", "jitter", "seed", "initial_state", "u_ref", "omega_ref", "substeps"});
    e.Read("sample_time", &c.sample_time, Range::Positive());
    e.Read("duration", &c.duration, Range::AtLeast(2 * c.sample_time, "2 sample_time"));
    // The log is built in memory (a few hundred bytes a sample): bound it.
    constexpr double kMaxExcitationSamples = 1e8;
    if (!(c.duration / c.sample_time <= kMaxExcitationSamples)) {
      const ConfigNode at = e.Has("duration") ? e["duration"] : e["sample_time"];
      at.Fail("duration / sample_time = " + yaml::FormatNumber(c.duration / c.sample_time) +
              " samples is more than the 1e8 an excitation log may have");
    }
    e.Read("jitter", &c.jitter, Range::NonNegative());
    if (!(c.jitter < 0.5 * c.sample_time)) {
      e["jitter"].Fail("must be < sample_time / 2 = " + yaml::FormatNumber(0.5 * c.sample_time) +
                       " so that time stays strictly increasing, got " + yaml::FormatNumber(c.jitter));
    }
    e.Read("seed", &c.seed);
    e.Read("substeps", &c.substeps, Range::Closed(1, 10000));
    if (const ConfigNode x0 = e["initial_state"]; !IsAbsentOrNull(x0)) {
      x0.CheckKeys({"u", "omega"});
      x0.Read("u", &c.u0);
      x0.Read("omega", &c.omega0);
    }
    ReadSignal(e["u_ref"], c.sample_time, &c.u_ref);
    ReadSignal(e["omega_ref"], c.sample_time, &c.omega_ref);
  }
  if (const ConfigNode n = root["noise"]; !IsAbsentOrNull(n)) {
    n.CheckKeys({"u_std", "omega_std", "relative", "outlier_fraction", "outlier_amplitude", "seed"});
    n.Read("u_std", &c.u_noise_std, Range::NonNegative());
    n.Read("omega_std", &c.omega_noise_std, Range::NonNegative());
    n.Read("relative", &c.relative_noise);
    n.Read("outlier_fraction", &c.outlier_fraction, Range::Closed(0, 0.5));
    n.Read("outlier_amplitude", &c.outlier_amplitude, Range::NonNegative());
    n.Read("seed", &c.noise_seed);
  }
  std::string error;
  if (!c.IsValid(&error)) root.Fail(error);
  return s;
}

// A bound: a number, or `none` for no bound.
double ReadBound(const ConfigNode& node, double unbounded) {
  if (node.IsScalar() && node.AsString() == "none") return unbounded;
  return node.AsDouble();
}

void ReadIdentification(const ConfigNode& node, IdentifyStudy* study) {
  IdentificationOptions& o = study->options;
  if (IsAbsentOrNull(node)) return;
  node.CheckKeys({"initial", "loss", "loss_scale", "weights", "validation_fraction", "input_hold",
                  "initial_state", "bounds", "fixed", "derivative", "max_step", "max_iterations",
                  "function_tolerance", "gradient_tolerance", "parameter_tolerance",
                  "max_condition", "reference_B", "fail_if_unidentifiable", "min_fit_percent",
                  "residual_max_lag"});
  if (const ConfigNode initial = node["initial"]; initial.IsPresent()) {
    if (initial.IsSequence()) {
      o.initial = initial.AsDoubleArray<6>();
      o.initial_from_equation_error = false;
    } else {
      initial.AsChoice({"equation_error"});
      o.initial_from_equation_error = true;
    }
  }
  if (const ConfigNode loss = node["loss"]; loss.IsPresent()) {
    ParseLossType(loss.AsChoice({"none", "huber", "cauchy"}), &o.loss);
  }
  if (const ConfigNode scale = node["loss_scale"]; scale.IsPresent()) {
    if (scale.IsScalar() && scale.AsString() == "auto") o.loss_scale.reset();
    else o.loss_scale = scale.AsDouble(Range::Positive());
  }
  if (const ConfigNode w = node["weights"]; w.IsPresent()) {
    if (w.IsScalar() && w.AsString() == "auto") o.weights.reset();
    else o.weights = w.AsDoubleArray<2>(Range::Positive());
  }
  node.Read("validation_fraction", &o.validation_fraction, Range::Closed(0.0, 0.9));
  if (const ConfigNode hold = node["input_hold"]; hold.IsPresent()) {
    ParseInputHold(hold.AsChoice({"zoh", "linear"}), &o.input_hold);
  }
  if (const ConfigNode x0 = node["initial_state"]; x0.IsPresent()) {
    o.estimate_initial_state = x0.AsChoice({"estimate", "measured"}) == "estimate";
  }
  const std::vector<std::string> names(std::begin(kParameterNames), std::end(kParameterNames));
  if (const ConfigNode bounds = node["bounds"]; !IsAbsentOrNull(bounds)) {
    bounds.CheckKeys(names);
    for (const auto& [name, b] : bounds.Entries()) {
      const int i = ParameterIndex(name);
      b.CheckKeys({"min", "max"});
      if (b.Has("min")) o.lower[i] = ReadBound(b["min"], -1e300);
      if (b.Has("max")) o.upper[i] = ReadBound(b["max"], 1e300);
      if (!(o.lower[i] < o.upper[i])) b.Fail("min must be < max");
      if ((i == 0 || i == 1) && !(o.lower[i] > 0)) {
        b["min"].Fail(name + " divides eq. 9: its lower bound must be > 0");
      }
    }
  }
  if (const ConfigNode fixed = node["fixed"]; !IsAbsentOrNull(fixed)) {
    if (fixed.IsSequence()) {
      if (o.initial_from_equation_error) {
        fixed.Fail("a list of names takes the values from `initial`, which is equation_error; "
                   "give values instead: fixed: {B3: -4.99e-4}");
      }
      for (const ConfigNode& item : fixed.Items()) {
        const std::string name = item.AsChoice(names);
        const int i = ParameterIndex(name);
        o.fixed[i] = true;
        o.fixed_value[i] = o.initial[i];
      }
    } else {
      fixed.CheckKeys(names);
      for (const auto& [name, value] : fixed.Entries()) {
        const int i = ParameterIndex(name);
        o.fixed[i] = true;
        o.fixed_value[i] = value.AsDouble((i == 0 || i == 1) ? Range::Positive() : Range::Any());
      }
    }
    for (int i = 0; i < 6; ++i) {
      if (o.fixed[i] && (o.fixed_value[i] < o.lower[i] || o.fixed_value[i] > o.upper[i])) {
        fixed.Fail(std::string(kParameterNames[i]) + " = " + yaml::FormatNumber(o.fixed_value[i]) +
                   " is outside its bounds");
      }
    }
  }
  if (!o.initial_from_equation_error) {
    for (int i = 0; i < 6; ++i) {
      if (!o.fixed[i] && (o.initial[i] < o.lower[i] || o.initial[i] > o.upper[i])) {
        node["initial"][i].Fail(std::string(kParameterNames[i]) + " = " + yaml::FormatNumber(o.initial[i]) +
                                " is outside its bounds [" + yaml::FormatNumber(o.lower[i]) + ", " +
                                yaml::FormatNumber(o.upper[i]) + "]");
      }
    }
  }
  if (const ConfigNode d = node["derivative"]; !IsAbsentOrNull(d)) {
    d.CheckKeys({"window", "order"});
    d.Read("order", &o.derivative.order, Range::Closed(1, 6));
    d.Read("window", &o.derivative.window, Range::AtLeast(o.derivative.order + 2, "order + 2"));
  }
  node.Read("max_step", &o.max_step, Range::Positive());
  node.Read("max_iterations", &o.max_iterations, Range::Closed(1, 100000));
  node.Read("function_tolerance", &o.function_tolerance, Range::NonNegative());
  node.Read("gradient_tolerance", &o.gradient_tolerance, Range::NonNegative());
  node.Read("parameter_tolerance", &o.parameter_tolerance, Range::NonNegative());
  node.Read("max_condition", &o.max_condition, Range::GreaterThan(1));
  if (const ConfigNode ref = node["reference_B"]; ref.IsPresent()) study->reference_B = ref.AsDoubleArray<6>();
  node.Read("fail_if_unidentifiable", &study->fail_if_unidentifiable);
  node.Read("min_fit_percent", &o.min_fit_percent, Range::AtMost(100));
  node.Read("residual_max_lag", &o.residual_max_lag, Range::Closed(1, 1000));
}

IdentifyStudy ReadIdentifyStudy(const ConfigNode& root) {
  if (!root.IsMap()) root.Fail("expected a map of identification study keys (name, logs, identification), got " + root.Describe());
  root.CheckKeys({"name", "logs", "identification", "plots"});
  IdentifyStudy s;
  s.path = root.file();
  root.Read("name", &s.name);
  if (s.name.empty()) root["name"].Fail("must not be empty");
  const ConfigNode logs = root["logs"];
  if (!logs.IsPresent()) root.Fail("missing key 'logs' (a list of {path: ..., columns: {...}})");
  logs.ExpectSequence();
  if (logs.size() == 0) logs.Fail("needs at least one log");
  for (const ConfigNode& item : logs.Items()) {
    LogSource src;
    src.key = item.path();
    if (item.IsScalar()) {
      src.path = item.ResolvePath(item.AsString());
      src.bag = IsBag(src.path);
    } else {
      item.CheckKeys({"path", "columns", "time_unit", "topics", "fields", "stamps", "window"});
      const ConfigNode path = item["path"];
      if (!path.IsPresent()) item.Fail("missing key 'path'");
      src.path = path.ResolvePath(path.AsString());
      // What the file is decides which keys apply (a .db3 is never read as CSV).
      src.bag = IsBag(src.path);
      if (src.bag) {
        for (const char* csv_key : {"columns", "time_unit"}) {
          if (item.Has(csv_key)) {
            item[csv_key].Fail(std::string("'") + csv_key + "' is for CSV logs; " + src.path +
                               " is a ROS 2 bag (name its topics: {command: ..., odometry: ...}, and optionally "
                               "fields and stamps; bag stamps are nanoseconds)");
          }
        }
        BagLogOptions& b = src.bag_options;
        if (const ConfigNode t = item["topics"]; !IsAbsentOrNull(t)) {
          t.CheckKeys({"command", "odometry"});
          t.Read("command", &b.command_topic);
          t.Read("odometry", &b.odometry_topic);
          if (b.command_topic == b.odometry_topic) t.Fail("command and odometry must be different topics");
        }
        if (const ConfigNode f = item["fields"]; !IsAbsentOrNull(f)) {
          f.CheckKeys({"u_ref", "omega_ref", "u", "omega"});
          const char* names[4] = {"u_ref", "omega_ref", "u", "omega"};
          for (int i = 0; i < 4; ++i) {
            f.Read(names[i], &b.fields[i]);
            if (f.Has(names[i]) && b.fields[i].empty()) f[names[i]].Fail("a field path must not be empty");
          }
        }
        if (const ConfigNode st = item["stamps"]; st.IsPresent()) {
          ParseBagStamps(st.AsChoice({"auto", "header", "receive"}), &b.stamps);
        }
      } else {
        for (const char* bag_key : {"topics", "fields", "stamps"}) {
          if (item.Has(bag_key)) {
            item[bag_key].Fail(std::string("'") + bag_key + "' is for ROS 2 bags; " + src.path +
                               " is read as a CSV log (map its columns with `columns:`)");
          }
        }
        ReadColumns(item["columns"], &src.columns);
        if (const ConfigNode u = item["time_unit"]; u.IsPresent()) {
          ParseTimeUnit(u.AsChoice({"auto", "s", "ms", "us", "ns"}), &src.time_unit);
        }
      }
      if (const ConfigNode w = item["window"]; !IsAbsentOrNull(w)) {
        const std::array<double, 2> window = w.AsDoubleArray<2>();
        w[0].AsDouble(Range::NonNegative());
        if (!(window[1] > window[0])) w[1].Fail("the window's end must be greater than its start");
        src.window = window;
        src.bag_options.window = window;
      }
    }
    s.logs.push_back(std::move(src));
  }
  ReadIdentification(root["identification"], &s);
  root.Read("plots", &s.plots);
  std::string error;
  if (!s.options.IsValid(&error)) root["identification"].Fail(error);
  return s;
}

}  // namespace

ExciteStudy LoadExciteStudy(const std::string& path) {
  return ReadExciteStudy(yaml::LoadComposed(path, ExciteComposeOptions()));
}

ExciteStudy ParseExciteStudy(const std::string& text, const std::string& file_label) {
  return ReadExciteStudy(yaml::ParseComposed(text, file_label, ExciteComposeOptions()));
}

IdentifyStudy LoadIdentifyStudy(const std::string& path) {
  return ReadIdentifyStudy(yaml::LoadFile(path, "identification study"));
}

IdentifyStudy ParseIdentifyStudy(const std::string& text, const std::string& file_label) {
  return ReadIdentifyStudy(yaml::LoadString(text, file_label));
}

std::vector<PlatformLog> ReadStudyLogs(const IdentifyStudy& study,
                                       const std::function<void(std::size_t, const LogReadProgress&)>& progress) {
  std::vector<PlatformLog> logs;
  for (std::size_t l = 0; l < study.logs.size(); ++l) {
    const LogSource& src = study.logs[l];
    LogProgressCallback report;
    if (progress) report = [&, l](const LogReadProgress& p) { progress(l, p); };
    if (src.bag) {
      BagLogOptions options = src.bag_options;
      options.progress = report;
      logs.push_back(ReadBagLog(src.path, options, src.key));
    } else {
      LogReadOptions options;
      options.columns = src.columns;
      options.time_unit = src.time_unit;
      options.window = src.window;
      options.progress = report;
      logs.push_back(ReadPlatformLog(src.path, options, src.key));
    }
  }
  return logs;
}

IdentificationResult RunIdentifyStudy(const IdentifyStudy& study, const std::vector<PlatformLog>& logs,
                                      const IdentificationCallback& progress) {
  IdentificationResult result;
  try {
    result = IdentifyPlatform(logs, study.options, progress);
  } catch (const IdentificationError& e) {
    throw ConfigError(study.path, 0, "identification", e.what());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(study.path, 0, "logs", e.what());
  }
  if (study.fail_if_unidentifiable && !result.not_identifiable.empty()) {
    std::string names;
    for (const auto& n : result.not_identifiable) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError(study.path, 0, "identification.fail_if_unidentifiable",
                      "not identifiable from these logs: " + names +
                          " (condition number " + yaml::FormatNumber(result.condition_number) +
                          "); nothing was written");
  }
  return result;
}

}  // namespace cleggtune
