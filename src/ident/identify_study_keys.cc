// The identify study file (keys: docs/identification.md), declared once in
// the proxies below (ident/study_keys.h).
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "cleggtune/schema/names.h"
#include "cleggtune/ident/ident_study.h"
#include "schema/archives.h"
#include "schema/json_archive.h"
#include "schema/yaml_reader.h"
#include "ident/identify_study_keys.h"
#include "ident/log_source_keys.h"
#include "ident/study_keys.h"

namespace cleggtune {
namespace {

using internal::CheckRange;
using internal::kReads;
using internal::LogKeys;
using internal::MapRule;
using internal::Relative;
using internal::RefuseNull;
using internal::Rule;
using yaml::ConfigNode;

constexpr double kUnbounded = 1e300;  // |bound| at or beyond it: none

// ---- identify ------------------------------------------------------------------

// One parameter's bounds; `none` (or a bound at +-1e300) for none.
struct BoundKeys {
  double* lower = nullptr;
  double* upper = nullptr;
  int index = 0;
  template <typename Archive>
  void Serialize(Archive* a) {
    std::optional<double> min, max;
    if (*lower > -kUnbounded) min = *lower;
    if (*upper < kUnbounded) max = *upper;
    RefuseNull(a, "min", "a number");
    a->Visit("min", &min, Key().NullAs("none").Doc("lower bound; none: unbounded"));
    RefuseNull(a, "max", "a number");
    a->Visit("max", &max, Key().NullAs("none").Doc("upper bound; none: unbounded"));
    *lower = min.value_or(-kUnbounded);
    *upper = max.value_or(kUnbounded);
    MapRule(a, [&]() -> std::string { return *lower < *upper ? "" : "min must be < max"; });
    if (index < 2) {
      Rule(a, "min", [&]() -> std::string {
        return *lower > 0 ? "" : std::string(kParameterNames[index]) + " divides eq. 9: its lower bound must be > 0";
      });
    }
  }
};

struct BoundsKeys {
  IdentificationOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    for (int i = 0; i < 6; ++i) {
      BoundKeys bound{&o->lower[i], &o->upper[i], i};
      RefuseNull(a, kParameterNames[i], "a map");
      a->Visit(kParameterNames[i], &bound, Key().Flow().Doc(std::string("bounds of ") + kParameterNames[i]));
    }
  }
};

// `fixed:` as a map of values.
struct FixedValues {
  std::array<std::optional<double>, 6> value;
  template <typename Archive>
  void Serialize(Archive* a) {
    for (int i = 0; i < 6; ++i) {
      RefuseNull(a, kParameterNames[i], "a number");
      a->Visit(kParameterNames[i], &value[static_cast<std::size_t>(i)],
               Key().In(i < 2 ? Range::Positive() : Range::Any()).OmitDefault().Doc(std::string(kParameterNames[i]) + " held at this value"));
    }
  }
};

// `fixed:` as a list of names: each is held at its value in `initial`.
void ReadFixedNames(const ConfigNode& fixed, IdentificationOptions* o) {
  if (o->initial_from_equation_error) {
    fixed.Fail("a list of names takes the values from `initial`, which is equation_error; "
               "give values instead: fixed: {B3: -4.99e-4}");
  }
  const std::vector<std::string> names(std::begin(kParameterNames), std::end(kParameterNames));
  for (const ConfigNode& item : fixed.Items()) {
    const int i = ParameterIndex(item.AsChoice(names));
    o->fixed[i] = true;
    o->fixed_value[i] = o->initial[i];
  }
}

struct DerivativeKeys {
  SavitzkyGolayOptions* d = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("window", &d->window, Key().Doc("samples per local polynomial fit, >= order + 2"));
    a->Visit("order", &d->order, Key().In(Range::Closed(1, 6)).Doc("degree of the local polynomial"));
    CheckRange(a, "window", d->window, Range::AtLeast(d->order + 2, "order + 2"));
  }
};

// `identification:`: IdentificationOptions and the study's reference_B and
// fail_if_unidentifiable.
struct IdentificationKeys {
  IdentifyStudy* s = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    IdentificationOptions& o = s->options;
    std::optional<std::array<double, 6>> initial;
    if (!o.initial_from_equation_error) initial = o.initial;
    if constexpr (kReads<Archive>) {
      // Anything but a list must be the word.
      if (const ConfigNode n = a->At("initial"); n.IsPresent() && !n.IsSequence()) n.AsChoice({"equation_error"});
    }
    a->Visit("initial", &initial,
             Key().NullAs("equation_error").Doc("the start of the output-error fit: equation_error (the equation-error estimate) or B1..B6"));
    o.initial_from_equation_error = !initial;
    if (initial) o.initial = *initial;
    a->Visit("loss", &o.loss, Key().Doc("robust loss on the residuals"));
    RefuseNull(a, "loss_scale", "a number");
    a->Visit("loss_scale", &o.loss_scale,
             Key().NullAs("auto").Unit("m/s, rad/s").In(Range::Positive()).Doc("c of the loss; auto: k x each output's robust noise scale (k = 1.345 Huber, 2.3849 Cauchy)"));
    if constexpr (kReads<Archive>) {
      // Anything but the word must be the list.
      if (const ConfigNode n = a->At("weights"); n.IsPresent() && !(n.IsScalar() && n.AsString() == "auto")) {
        n.AsDoubles(2, Range::Positive());
      }
    }
    a->Visit("weights", &o.weights,
             Key().NullAs("auto").In(Range::Positive()).Doc("[w_u, w_omega] on the residuals; auto: 1 / each output's noise scale, re-estimated per pass"));
    a->Visit("validation_fraction", &o.validation_fraction,
             Key().In(Range::Closed(0.0, 0.9)).Doc("the last part (in time) of each log, kept for validation"));
    a->Visit("input_hold", &o.input_hold, Key().Doc("how the logged commands are held between their stamps"));
    std::string x0 = o.estimate_initial_state ? "estimate" : "measured";
    a->Visit("initial_state", &x0,
             Key().Choices({"estimate", "measured"}).Doc("estimate u(t0), omega(t0) of each log, or take the first measured sample"));
    o.estimate_initial_state = x0 == "estimate";
    BoundsKeys bounds{&o};
    a->Visit("bounds", &bounds,
             Key().Doc("{min, max} per parameter, none for unbounded (defaults: B1, B2, B4, B6 >= 1e-6; B3, B5 free)"));

    std::optional<FixedValues> fixed;
    for (int i = 0; i < 6; ++i) {
      if (!o.fixed[i]) continue;
      if (!fixed) fixed.emplace();
      fixed->value[static_cast<std::size_t>(i)] = o.fixed_value[i];
    }
    bool names_list = false;
    if constexpr (kReads<Archive>) {
      if (const ConfigNode n = a->At("fixed"); n.IsSequence()) {
        names_list = true;
        ReadFixedNames(n, &o);
      }
    }
    if (!names_list) {
      a->Visit("fixed", &fixed,
               Key().OmitDefault().Flow().Doc("parameters held during the fit: a map {B3: -4.99e-4}, or a list of names that keep their `initial` values"));
      for (int i = 0; i < 6; ++i) {
        const std::optional<double>& v = fixed ? fixed->value[static_cast<std::size_t>(i)] : std::nullopt;
        o.fixed[i] = v.has_value();
        if (v) o.fixed_value[i] = *v;
      }
    }
    Rule(a, "fixed", [&]() -> std::string {
      for (int i = 0; i < 6; ++i) {
        if (o.fixed[i] && (o.fixed_value[i] < o.lower[i] || o.fixed_value[i] > o.upper[i]))
          return std::string(kParameterNames[i]) + " = " + yaml::FormatNumber(o.fixed_value[i]) + " is outside its bounds";
      }
      return "";
    });
    if (!o.initial_from_equation_error) {
      for (int i = 0; i < 6; ++i) {
        Rule(a, "initial[" + std::to_string(i) + "]", [&, i]() -> std::string {
          if (o.fixed[i] || (o.initial[i] >= o.lower[i] && o.initial[i] <= o.upper[i])) return "";
          return std::string(kParameterNames[i]) + " = " + yaml::FormatNumber(o.initial[i]) + " is outside its bounds [" +
                 yaml::FormatNumber(o.lower[i]) + ", " + yaml::FormatNumber(o.upper[i]) + "]";
        });
      }
    }
    DerivativeKeys derivative{&o.derivative};
    a->Visit("derivative", &derivative, Key().Flow().Doc("the Savitzky-Golay derivatives of the equation-error start"));
    a->Visit("max_step", &o.max_step, Key().Unit("s").In(Range::Positive()).Doc("bound on the RK4 step of the simulation"));
    a->Visit("max_iterations", &o.max_iterations,
             Key().In(Range::Closed(1, 100000)).Doc("Ceres iterations per pass"));
    a->Visit("function_tolerance", &o.function_tolerance,
             Key().In(Range::NonNegative()).Doc("Ceres: stop when the cost changes by less (relative)"));
    a->Visit("gradient_tolerance", &o.gradient_tolerance,
             Key().In(Range::NonNegative()).Doc("Ceres: stop when the projected gradient is below it"));
    a->Visit("parameter_tolerance", &o.parameter_tolerance,
             Key().In(Range::NonNegative()).Doc("Ceres: stop when the step is below it (relative)"));
    a->Visit("max_condition", &o.max_condition,
             Key().In(Range::GreaterThan(1)).Doc("identifiability: singular values below max / max_condition of the column-scaled Jacobian mark what the data do not determine"));
    RefuseNull(a, "reference_B", "a list of 6 numbers");
    a->Visit("reference_B", &s->reference_B,
             Key().OmitDefault().Doc("known B1..B6 (e.g. the truth of a synthetic log), compared in the report"));
    a->Visit("fail_if_unidentifiable", &s->fail_if_unidentifiable,
             Key().Doc("parameters that are not identifiable fail the study (exit 2, nothing written)"));
    a->Visit("min_fit_percent", &o.min_fit_percent,
             Key().Unit("%").In(Range::AtMost(100)).Doc("acceptance: the validation fit of each output must reach it"));
    a->Visit("residual_max_lag", &o.residual_max_lag,
             Key().In(Range::Closed(1, 1000)).Doc("lags of the residual whiteness and independence tests"));
    a->Visit("accept_correlated_residuals", &o.accept_correlated_residuals,
             Key().Doc("acceptance: residuals correlated with the inputs (a timing or model error) still give a usable model (with a note) instead of `usable: false`"));
    std::optional<double> delay;
    if (!o.estimate_input_delay) delay = o.input_delay;
    if constexpr (kReads<Archive>) {
      // Anything but a number must be the word.
      if (const ConfigNode n = a->At("input_delay"); n.IsPresent() && n.IsScalar() && n.AsString() != "estimate") {
        n.AsDouble(Range::NonNegative());
      }
    }
    RefuseNull(a, "input_delay", "estimate or a number of seconds");
    a->Visit("input_delay", &delay,
             Key().NullAs("estimate").Unit("s").In(Range::NonNegative()).Doc(
                 "delay between a command's stamp and its effect on the platform: estimate (jointly with B, within input_delay_bounds) or a fixed value"));
    o.estimate_input_delay = !delay;
    if (delay) o.input_delay = *delay;
    a->Visit("input_delay_bounds", &o.input_delay_bounds,
             Key().Unit("s").In(Range::NonNegative()).Doc("[min, max] of the estimated input delay"));
    MapRule(a, [&]() -> std::string {
      return o.input_delay_bounds[0] < o.input_delay_bounds[1] ? "" : "input_delay_bounds: min must be < max";
    });
    a->Visit("input_delay_step", &o.input_delay_step,
             Key().Unit("s").In(Range::NonNegative()).Doc(
                 "grid step of the input-delay profile; 0: the median measurement interval (at most 101 grid points)"));
  }
};

// `logs:` items are a path or a map.
void ReadLogs(const ConfigNode& root, IdentifyStudy* study) {
  const ConfigNode logs = root["logs"];
  if (!logs.IsPresent()) root.Fail("missing key 'logs' (a list of {path: ..., columns: {...}})");
  logs.ExpectSequence();
  if (logs.size() == 0) logs.Fail("needs at least one log");
  for (const ConfigNode& item : logs.Items()) {
    LogKeys keys;
    keys.s.key = item.path();
    if (item.IsScalar()) {
      keys.s.path = item.ResolvePath(item.AsString());
      keys.s.type = &RecogniseLogSource(keys.s.path);
      keys.s.options = keys.s.type->defaults;
    } else {
      item.ExpectMap();  // (a null item is not a log with defaults)
      config::ReadArchive::ReadStruct(item, &keys);
    }
    study->logs.push_back(std::move(keys.s));
  }
}

struct IdentifyKeys {
  IdentifyStudy* s = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &s->name, Key().Doc("a label; results go to results/<name>/ unless --out"));
    Rule(a, "name", [&]() -> std::string { return StudyNameProblem(s->name); });
    if constexpr (kReads<Archive>) {
      ReadLogs(a->node(), s);
    } else if constexpr (!std::is_same_v<Archive, config::WriteArchive>) {  // (written by IdentifyStudyYaml)
      std::vector<LogKeys> logs;
      for (const LogSource& l : s->logs) logs.push_back(LogKeys{l, l.path});
      a->Visit("logs", &logs,
               Key().Required().Doc("the logs fitted together: each a path, or a map with the path and how to read it"));
    }
    IdentificationKeys identification{s};
    a->Visit("identification", &identification, Key().Doc("the fit"));
    a->Visit("plots", &s->plots, Key().Doc("write fit.svg/.png and resid.svg/.png (when gnuplot is available)"));
  }
};

IdentifyStudy ReadIdentifyStudy(const ConfigNode& root) {
  if (!root.IsMap()) root.Fail("expected a map of identification study keys (name, logs, identification), got " + root.Describe());
  IdentifyStudy s;
  s.path = root.file();
  IdentifyKeys keys{&s};
  config::ReadArchive::ReadStruct(root, &keys);
  std::string error;
  if (!s.options.IsValid(&error)) root["identification"].Fail(error);
  return s;
}

}  // namespace

std::string IdentifyStudyYaml(const IdentifyStudy& study, const std::string& directory) {
  IdentifyStudy copy = study;
  IdentifyKeys keys{&copy};
  const std::string body = config::WriteYaml(keys);  // name, identification, plots
  std::string logs = "logs:\n";
  for (const LogSource& source : study.logs) {
    LogKeys log{source, Relative(source.path, directory)};
    config::WriteArchive item(4);
    log.Serialize(&item);
    std::string text = item.str();
    text.replace(0, 4, "  - ");
    logs += text;
  }
  const std::size_t after_name = body.find('\n') + 1;
  return "# Resolved identification study (every default written out); paths relative to this file.\n" +
         body.substr(0, after_name) + logs + body.substr(after_name);
}

std::vector<KeyDoc> IdentifyKeysDoc() {
  IdentifyStudy study;
  IdentifyKeys keys{&study};
  std::vector<KeyDoc> rows = config::DocumentStruct(keys);
  for (KeyDoc& row : rows) {
    if (row.path == "logs") row.type = "list of paths or maps";
  }
  return rows;
}

IdentifyStudy LoadIdentifyStudy(const std::string& path) {
  return ReadIdentifyStudy(yaml::LoadFile(path, "identification study"));
}

IdentifyStudy ParseIdentifyStudy(const std::string& text, const std::string& file_label) {
  return ReadIdentifyStudy(yaml::LoadString(text, file_label));
}

nlohmann::json internal::IdentifyConfigJson(const IdentifyStudy& study) {
  nlohmann::json config;
  config["name"] = study.name;
  config["logs"] = nlohmann::json::array();
  for (const LogSource& s : study.logs) config["logs"].push_back(config::ToJson(LogKeys{s, s.path}));
  IdentifyStudy copy = study;
  config["identification"] = config::ToJson(IdentificationKeys{&copy});
  return config;
}

}  // namespace cleggtune
