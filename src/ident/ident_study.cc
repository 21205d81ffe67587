// The excite and identify study files, declared once (schema/schema.h):
// the proxies below list each file's keys in their layout, and the strict
// reader, config.yaml's writer and `cleggtune keys` walk them
// (schema/archives.h). Keys: docs/identification.md.
//
// Rules between keys are written with three helpers that report where the
// files' messages always have: Rule (at a key, written or not), MapRule (at
// the map) and CheckRange (a range that depends on another key, checked
// once both are read, with the reader's own wording).
#include "cleggtune/ident/ident_study.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <type_traits>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/common/excerpt.h"
#include "cleggtune/schema/names.h"
#include "cleggtune/study/simulation_study.h"
#include "schema/archives.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using yaml::ConfigNode;

constexpr double kUnbounded = 1e300;  // |bound| at or beyond it: none

template <typename Archive>
constexpr bool kReads = std::is_same_v<Archive, config::ReadArchive>;
// Keys that apply to one kind of log only are listed (and documented) for
// both; the reader and writer visit those of the log's kind.
template <typename Archive>
constexpr bool kAllKeys = std::is_same_v<Archive, config::NameArchive> || std::is_same_v<Archive, config::DocArchive>;
template <typename Archive>
constexpr bool kWrites = std::is_same_v<Archive, config::WriteArchive> || std::is_same_v<Archive, config::FlowArchive>;

// A rule reported at `key` of this map (a reader fails there even when the
// key is not written: the message then has the map's line and the key's path).
template <typename Archive>
void Rule(Archive* a, const std::string& key, const std::function<std::string()>& rule) {
  if constexpr (kReads<Archive>) {
    if (const std::string message = rule(); !message.empty()) a->At(key).Fail(message);
  } else {
    a->Check({key.c_str()}, rule);
  }
}

// A rule about the map as a whole.
template <typename Archive>
void MapRule(Archive* a, const std::function<std::string()>& rule) {
  if constexpr (kReads<Archive>) {
    if (const std::string message = rule(); !message.empty()) a->node().Fail(message);
  } else {
    a->Check({}, rule);
  }
}

// `value` (of `key`, "key" or "key[i]") in `range`, a range that depends on
// keys read after it: a reader checks the key as written ("must be >= 2
// sample_time (0.04), got 0.010"); an absent key keeps its default.
template <typename Archive, typename T>
void CheckRange(Archive* a, const std::string& key, T value, const Range& range) {
  if constexpr (kReads<Archive>) {
    if (const ConfigNode n = a->At(key); n.IsPresent()) {
      if constexpr (std::is_integral_v<T>) n.AsInt(range);
      else n.AsDouble(range);
    }
  } else {
    a->Check({key.c_str()}, [&]() -> std::string {
      return range.Contains(static_cast<double>(value))
                 ? ""
                 : "must be " + range.Describe() + ", got " + yaml::FormatNumber(static_cast<double>(value));
    });
  }
}

// A key the study files never took as null (for them null is not "unset").
template <typename Archive>
void RefuseNull(Archive* a, const char* key, const char* expected) {
  if constexpr (kReads<Archive>) {
    if (const ConfigNode n = a->At(key); n.IsNull()) n.Fail(std::string("expected ") + expected + ", got null");
  }
}

// Keys a map accepts and ignores, in their place among its keys (for the
// list of allowed keys in messages).
template <typename Archive>
void AcceptKeys(Archive* a, std::initializer_list<const char*> names) {
  if constexpr (std::is_same_v<Archive, config::NameArchive>) {
    for (const char* n : names) a->names.emplace_back(n);
  }
}

std::string Relative(const std::string& path, const std::string& directory) {
  std::error_code ec;
  const fs::path target = fs::absolute(path, ec);
  const fs::path base = fs::absolute(directory.empty() ? "." : directory, ec);
  const fs::path rel = target.lexically_relative(base);
  return rel.empty() ? path : rel.generic_string();
}

std::string NyquistProblem(double f, double nyquist) {
  return f < nyquist ? "" : "must be below the Nyquist frequency 1 / (2 sample_time) = " + yaml::FormatNumber(nyquist) + " Hz";
}

// ---- both files --------------------------------------------------------------

// `columns:` of a CSV log. For the excite file (`for_writing`) the names
// must be ones the CSV writer writes so that the reader reads them back,
// and there is no t_command.
struct ColumnsKeys {
  LogColumns* c = nullptr;
  bool for_writing = false;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("t", &c->t, Key().Doc("time stamps of the measurements (and of the commands, unless t_command)"));
    a->Visit("u_ref", &c->u_ref, Key().Doc("commanded linear velocity u_r (m/s)"));
    a->Visit("omega_ref", &c->omega_ref, Key().Doc("commanded angular velocity omega_r (rad/s)"));
    a->Visit("u", &c->u, Key().Doc("measured linear velocity u (m/s)"));
    a->Visit("omega", &c->omega, Key().Doc("measured angular velocity omega (rad/s)"));
    if (!for_writing) {
      a->Visit("t_command", &c->t_command,
               Key().OmitDefault().Doc("time stamps of the commands, for a CSV with a time column per topic (empty: t)"));
    }
    static constexpr const char* kKeys[6] = {"t", "u_ref", "omega_ref", "u", "omega", "t_command"};
    const std::string* names[6] = {&c->t, &c->u_ref, &c->omega_ref, &c->u, &c->omega, &c->t_command};
    const int count = c->t_command.empty() ? 5 : 6;
    for (int i = 0; i < count; ++i) {
      const std::string& name = *names[i];
      Rule(a, kKeys[i], [&]() -> std::string { return name.empty() ? "column names must not be empty" : ""; });
      if (for_writing) {
        Rule(a, kKeys[i], [&]() -> std::string {
          const std::string problem = ColumnNameProblem(name);
          return problem.empty() ? ""
                                 : "column name '" + name + "' " + problem +
                                       "; the log could not be read back as written (use letters, digits, '.', '_', '/')";
        });
      }
      for (int j = 0; j < i; ++j) {
        MapRule(a, [&, j]() -> std::string {
          return name == *names[j] ? "two quantities map to the same column '" + name + "'" : "";
        });
      }
    }
  }
};

// ---- excite --------------------------------------------------------------------

// `plant:`: B. The other keys of a study's plant block are accepted (so that
// the plant of a study or of an identified.yaml can be named) and ignored.
struct PlantBKeys {
  std::array<double, 6>* B = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    AcceptKeys(a, {"l1", "l2", "l3", "lm", "a", "b"});
    a->Visit("B", B,
             Key().Unit("SI units (m, s, rad)").Doc("the true B1..B6 of eq. 9 the log is simulated with; B1, B2 > 0"));
    CheckRange(a, "B[0]", (*B)[0], Range::Positive());
    CheckRange(a, "B[1]", (*B)[1], Range::Positive());
    AcceptKeys(a, {"platform", "velocity_loop_gain", "nominal_B", "initial_state", "include"});
  }
};

struct InitialVelocityKeys {
  double* u = nullptr;
  double* omega = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("u", u, Key().Unit("m/s").Doc("initial linear velocity"));
    a->Visit("omega", omega, Key().Unit("rad/s").Doc("initial angular velocity"));
  }
};

// excitation.u_ref / omega_ref. `sample_time` bounds the period and the
// frequencies (Nyquist). Every key is read (and checked as written); a
// writer writes the keys the signal's type uses, so that a study with a
// long sample time reads back (a prbs's unused f_max need not be below
// its Nyquist frequency).
struct SignalKeys {
  ExcitationSignal* s = nullptr;
  double sample_time = 0.01;
  template <typename Archive>
  void Serialize(Archive* a) {
    const SignalType type = s->type;
    const bool periodic = type == SignalType::kSteps || type == SignalType::kPrbs;
    const bool multisine = type == SignalType::kMultisine;
    const bool log_spaced = multisine && s->frequencies.empty();
    const auto uses = [](bool used) { return !kWrites<Archive> || used; };
    a->Visit("type", &s->type, Key().Doc("the signal's shape"));
    if (uses(type != SignalType::kConstant)) {
      a->Visit("amplitude", &s->amplitude,
               Key().Unit("m/s or rad/s").In(Range::NonNegative()).Doc("peak deviation from the offset"));
    }
    a->Visit("offset", &s->offset, Key().Unit("m/s or rad/s").Doc("the signal's centre"));
    if (uses(periodic)) {
      a->Visit("period", &s->period,
               Key().Unit("s").In(Range::AtLeast(sample_time, "excitation.sample_time")).Doc("steps: level hold time; prbs: bit time"));
    }
    if (uses(type == SignalType::kPrbs)) {
      a->Visit("prbs_order", &s->prbs_order,
               Key().In(Range::Closed(2, 20)).Doc("prbs: bits of the register; the sequence repeats after 2^order - 1 bits"));
    }
    const double nyquist = 0.5 / sample_time;
    if (uses(multisine && !log_spaced)) {
      a->Visit("frequencies", &s->frequencies,
               Key().Unit("Hz").In(Range::Positive()).Doc("multisine: the components, below 1 / (2 sample_time); [] for `components` log-spaced on [f_min, f_max]"));
    }
    for (std::size_t i = 0; i < s->frequencies.size(); ++i) {
      Rule(a, "frequencies[" + std::to_string(i) + "]", [&, i] { return NyquistProblem(s->frequencies[i], nyquist); });
    }
    if (uses(log_spaced)) {
      a->Visit("f_min", &s->f_min, Key().Unit("Hz").In(Range::Positive()).Doc("multisine: lowest log-spaced frequency"));
      a->Visit("f_max", &s->f_max,
               Key().Unit("Hz").In(Range::Positive()).Doc("multisine: highest log-spaced frequency, below 1 / (2 sample_time)"));
    }
    if constexpr (kReads<Archive>) {
      // As written (the default matters for multisines only: checked with the study).
      if (a->At("f_max").IsPresent()) Rule(a, "f_max", [&] { return NyquistProblem(s->f_max, nyquist); });
    }
    Rule(a, "f_max", [&]() -> std::string {
      return s->f_max < s->f_min ? "must be >= f_min (" + yaml::FormatNumber(s->f_min) + ")" : "";
    });
    if (uses(log_spaced)) {
      a->Visit("components", &s->components,
               Key().In(Range::Closed(1, 200)).Doc("multisine: number of log-spaced frequencies"));
    }
  }
};

struct ExcitationKeys {
  ExcitationConfig* c = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("duration", &c->duration,
             Key().Unit("s").Doc("length of the log, >= 2 sample_time: round(duration / sample_time) samples"));
    a->Visit("sample_time", &c->sample_time, Key().Unit("s").In(Range::Positive()).Doc("Ts between samples"));
    CheckRange(a, "duration", c->duration, Range::AtLeast(2 * c->sample_time, "2 sample_time"));
    // The log is built in memory (a few hundred bytes a sample): bound it.
    constexpr double kMaxExcitationSamples = 1e8;
    const auto too_many = [&]() -> std::string {
      const double samples = c->duration / c->sample_time;
      return samples <= kMaxExcitationSamples ? ""
                                              : "duration / sample_time = " + yaml::FormatNumber(samples) +
                                                    " samples is more than the 1e8 an excitation log may have";
    };
    if constexpr (kReads<Archive>) {
      Rule(a, a->At("duration").IsPresent() ? "duration" : "sample_time", too_many);
    } else {
      a->Check({"duration", "sample_time"}, too_many);
    }
    a->Visit("jitter", &c->jitter,
             Key().Unit("s").In(Range::NonNegative()).Doc("time-stamp jitter: t_k = k Ts + U(-jitter, jitter) for k >= 1; < sample_time / 2"));
    Rule(a, "jitter", [&]() -> std::string {
      return c->jitter < 0.5 * c->sample_time
                 ? ""
                 : "must be < sample_time / 2 = " + yaml::FormatNumber(0.5 * c->sample_time) +
                       " so that time stays strictly increasing, got " + yaml::FormatNumber(c->jitter);
    });
    a->Visit("seed", &c->seed, Key().Doc("seed of the step levels, the PRBS registers and the jitter"));
    InitialVelocityKeys x0{&c->u0, &c->omega0};
    a->Visit("initial_state", &x0, Key().Flow().Doc("the platform's velocities at t = 0"));
    SignalKeys u_ref{&c->u_ref, c->sample_time};
    a->Visit("u_ref", &u_ref, Key().Flow().Doc("the commanded linear velocity (m/s)"));
    SignalKeys omega_ref{&c->omega_ref, c->sample_time};
    a->Visit("omega_ref", &omega_ref, Key().Flow().Doc("the commanded angular velocity (rad/s)"));
    a->Visit("substeps", &c->substeps,
             Key().In(Range::Closed(1, 10000)).Doc("RK4 substeps of eq. 9 per sample interval (the inputs are held inside it)"));
  }
};

struct NoiseKeys {
  ExcitationConfig* c = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("u_std", &c->u_noise_std,
             Key().Unit("m/s, or a fraction with relative").In(Range::NonNegative()).Doc("std of the Gaussian noise on u"));
    a->Visit("omega_std", &c->omega_noise_std,
             Key().Unit("rad/s, or a fraction with relative").In(Range::NonNegative()).Doc("std of the Gaussian noise on omega"));
    a->Visit("relative", &c->relative_noise,
             Key().Doc("the stds (and outlier amplitude) are fractions of the noise-free signal's RMS"));
    a->Visit("outlier_fraction", &c->outlier_fraction,
             Key().In(Range::Closed(0, 0.5)).Doc("share of each output's samples replaced by outliers"));
    a->Visit("outlier_amplitude", &c->outlier_amplitude,
             Key().Unit("m/s, rad/s, or a fraction with relative").In(Range::NonNegative()).Doc("an outlier is true +- amplitude x U(0.5, 1)"));
    a->Visit("seed", &c->noise_seed, Key().Doc("seed of the noise and the outliers"));
  }
};

struct ExciteKeys {
  ExciteStudy* s = nullptr;
  std::string directory;  // writing: `output` relative to it
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &s->name, Key().Doc("a label; the default output is results/<name>/excitation.csv"));
    // Checked like every study's name: it names a directory under results/.
    Rule(a, "name", [&]() -> std::string { return StudyNameProblem(s->name); });
    std::string output = directory.empty() ? s->output : Relative(s->output, directory);
    a->Visit("output", &output, Key().Doc("the CSV to write, relative to the study file"));
    if constexpr (kReads<Archive>) {
      const ConfigNode out = a->At("output");
      s->output = out.IsPresent() ? out.ResolvePath(output) : "results/" + s->name + "/excitation.csv";
    }
    ColumnsKeys columns{&s->columns, /*for_writing=*/true};
    a->Visit("columns", &columns, Key().Flow().Doc("the header names to write"));
    a->Visit("precision", &s->precision,
             Key().In(Range::Closed(3, 17)).Doc("significant digits of the velocities (time stamps get at least 9)"));
    PlantBKeys plant{&s->excitation.B};
    a->Visit("plant", &plant,
             Key().Doc("the platform simulated (or the path of a file with a top-level plant: block, e.g. an "
                       "identified.yaml); its other keys are accepted and ignored"));
    ExcitationKeys excitation{&s->excitation};
    a->Visit("excitation", &excitation, Key().Doc("the experiment: sampling and the designed inputs"));
    NoiseKeys noise{&s->excitation};
    a->Visit("noise", &noise, Key().Flow().Doc("measurement noise and outliers on u and omega"));
  }
};

yaml::ComposeOptions ExciteComposeOptions() {
  yaml::ComposeOptions o;
  o.include_keys = {"plant"};  // `plant: identified.yaml` excites an identified platform
  o.kind = "excite study";
  return o;
}

ExciteStudy ReadExciteStudy(const ConfigNode& root) {
  if (!root.IsMap()) root.Fail("expected a map of excite study keys (name, output, plant, excitation, noise), got " + root.Describe());
  ExciteStudy s;
  s.path = root.file();
  ExciteKeys keys{&s, ""};
  config::ReadArchive::ReadStruct(root, &keys);
  std::string error;
  if (!s.excitation.IsValid(&error)) root.Fail(error);
  return s;
}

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
  }
};

struct TopicsKeys {
  BagLogOptions* b = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("command", &b->command_topic, Key().Doc("the commands u_ref, omega_ref (Twist or TwistStamped)"));
    a->Visit("odometry", &b->odometry_topic,
             Key().Doc("the measured u, omega (Odometry, TwistStamped, TwistWithCovarianceStamped, Twist)"));
    MapRule(a, [&]() -> std::string {
      return b->command_topic == b->odometry_topic ? "command and odometry must be different topics" : "";
    });
  }
};

// Why `path` is not a field path (name.name[3].name: names of letters,
// digits and '_', array indices of at most 9 digits), "" when it is. The
// bag reader looks the names up in the message type; this checks the form
// where the file and line are known (an index beyond 64 bits once ended in
// a bare "stoll" and exit 1).
std::string FieldPathProblem(const std::string& path) {
  if (path.empty()) return "a field path must not be empty";
  const std::string shown = QuoteExcerpt(path);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string piece = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const std::size_t bracket = piece.find('[');
    const std::string name = piece.substr(0, bracket);
    if (name.empty()) return "field path " + shown + " has an empty field name";
    for (char c : name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        return "field path " + shown + ": a field name has letters, digits and '_' only";
    if (bracket != std::string::npos) {
      const std::string index = piece.substr(bracket + 1);
      if (index.size() < 2 || index.back() != ']' ||
          index.find_first_not_of("0123456789") != index.size() - 1)
        return "field path " + shown + ": bad array index (use name[3])";
      if (index.size() - 1 > 9) return "field path " + shown + ": the array index has more than 9 digits";
    }
    if (dot == std::string::npos) return "";
    start = dot + 1;
  }
}

// `fields:` of a bag; an unset field takes the message type's default.
struct FieldsValues {
  std::array<std::optional<std::string>, 4> field;
  template <typename Archive>
  void Serialize(Archive* a) {
    static constexpr const char* kNames[4] = {"u_ref", "omega_ref", "u", "omega"};
    static constexpr const char* kDocs[4] = {"field path of u_ref in the command messages (default linear.x or twist.linear.x)",
                                             "field path of omega_ref (default angular.z or twist.angular.z)",
                                             "field path of u in the odometry messages (default twist.twist.linear.x ...)",
                                             "field path of omega (default twist.twist.angular.z ...)"};
    for (std::size_t i = 0; i < 4; ++i) {
      RefuseNull(a, kNames[i], "a string");
      a->Visit(kNames[i], &field[i], Key().OmitDefault().Doc(kDocs[i]));
      Rule(a, kNames[i], [&, i]() -> std::string { return field[i] ? FieldPathProblem(*field[i]) : ""; });
    }
  }
};

// One entry of `logs:` in its map form (the file decides which keys apply:
// a bag, found by content, or a CSV).
struct LogKeys {
  LogSource s;
  std::string path;  // as written (reading) or to write
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("path", &path,
             Key().Required().Doc("a CSV log, or a ROS 2 bag (MCAP, .db3 or a bag directory, recognised by content); relative to the study file"));
    if constexpr (kReads<Archive>) {
      s.path = a->At("path").ResolvePath(path);
      // What the file is decides which keys apply (a .db3 is never read as CSV).
      s.bag = IsBag(s.path);
      if (s.bag) {
        for (const char* csv_key : {"columns", "time_unit"}) {
          if (a->node().Has(csv_key)) {
            a->At(csv_key).Fail(std::string("'") + csv_key + "' is for CSV logs; " + s.path +
                                " is a ROS 2 bag (name its topics: {command: ..., odometry: ...}, and optionally "
                                "fields and stamps; bag stamps are nanoseconds)");
          }
        }
      } else {
        for (const char* bag_key : {"topics", "fields", "stamps"}) {
          // (a mistyped bag path is missing, not a CSV log)
          std::error_code ec;
          if (a->node().Has(bag_key) && !std::filesystem::exists(s.path, ec)) {
            a->At("path").Fail("no such file or directory: " + s.path + " (a bag, as '" + bag_key + "' says)");
          }
          if (a->node().Has(bag_key)) {
            a->At(bag_key).Fail(std::string("'") + bag_key + "' is for ROS 2 bags; " + s.path +
                                " is read as a CSV log (map its columns with `columns:`)");
          }
        }
      }
    }
    if (kAllKeys<Archive> || !s.bag) {
      ColumnsKeys columns{&s.columns, /*for_writing=*/false};
      a->Visit("columns", &columns, Key().Flow().Doc("CSV logs: the header names of the quantities (any order)"));
      a->Visit("time_unit", &s.time_unit, Key().Doc("CSV logs: the unit of the time stamps"));
    }
    if (kAllKeys<Archive> || s.bag) {
      BagLogOptions& b = s.bag_options;
      TopicsKeys topics{&b};
      a->Visit("topics", &topics, Key().Flow().Doc("bags: the command and odometry topics"));
      std::optional<FieldsValues> fields;
      for (std::size_t i = 0; i < 4; ++i) {
        if (b.fields[i].empty()) continue;
        if (!fields) fields.emplace();
        fields->field[i] = b.fields[i];
      }
      a->Visit("fields", &fields, Key().OmitDefault().Flow().Doc("bags: the numeric fields read (default: by message type)"));
      for (std::size_t i = 0; i < 4; ++i) b.fields[i] = fields ? fields->field[i].value_or("") : "";
      a->Visit("stamps", &b.stamps, Key().Doc("bags: the messages' time stamps (bag stamps are nanoseconds)"));
    }
    a->Visit("window", &s.window,
             Key().Unit("s").OmitDefault().Doc("[t0, t1] in s from the first command: only this part of the log is used"));
    if (s.window) {
      CheckRange(a, "window[0]", (*s.window)[0], Range::NonNegative());
      Rule(a, "window[1]", [&]() -> std::string {
        return (*s.window)[1] > (*s.window)[0] ? "" : "the window's end must be greater than its start";
      });
    }
    s.bag_options.window = s.window;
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
      keys.s.bag = IsBag(keys.s.path);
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

std::string ExciteStudyYaml(const ExciteStudy& study, const std::string& directory) {
  ExciteStudy copy = study;
  ExciteKeys keys{&copy, directory.empty() ? "." : directory};
  return "# Resolved excite study (every default written out); paths relative to this file.\n" +
         config::WriteYaml(keys);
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

std::vector<KeyDoc> ExciteKeysDoc() {
  ExciteStudy study;
  ExciteKeys keys{&study, ""};
  std::vector<KeyDoc> rows = config::DocumentStruct(keys);
  for (KeyDoc& row : rows) {
    if (row.path == "output") row.default_value = "results/<name>/excitation.csv";
  }
  return rows;
}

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

std::uint64_t EstimateExciteBytes(const ExciteStudy& study) {
  const ExcitationConfig& c = study.excitation;
  const double n = std::max(0.0, std::round(c.duration / c.sample_time));
  // A CSV row: t with at least 9 significant digits, four velocities with
  // `precision`; each with sign, point, exponent and delimiter (8 bytes).
  const double row_text = (std::max(study.precision, 9) + 8) + 4.0 * (study.precision + 8) + 1;
  const double bytes = n * (10.0 * sizeof(double) + row_text);
  return bytes >= 1.8e19 ? UINT64_MAX : static_cast<std::uint64_t>(bytes);
}

void CheckExciteMemory(const ExciteStudy& study, std::uint64_t limit) {
  const std::uint64_t need = EstimateExciteBytes(study);
  if (need <= limit) return;
  const auto gib = [](std::uint64_t b) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f GiB", static_cast<double>(b) / (1024.0 * 1024.0 * 1024.0));
    return std::string(text);
  };
  throw ConfigError(study.path, 0, "excitation.duration",
                    "an excitation log of " +
                        std::to_string(std::llround(study.excitation.duration / study.excitation.sample_time)) +
                        " samples needs about " + gib(need) + " of memory, more than the " + gib(limit) +
                        " allowed (half of this machine's memory); shorten the duration or lengthen sample_time");
}

ExciteResult RunExcite(const ExciteStudy& study) {
  CheckExciteMemory(study, LogMemoryLimit());
  ExciteResult result;
  result.study = study;
  try {
    result.excitation = GenerateExcitation(study.excitation);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(study.path, 0, "excitation", e.what());
  } catch (const Cancelled&) {
    throw;
  } catch (const std::runtime_error& e) {  // the simulation overflowed: B and the excitation do not fit
    throw ConfigError(study.path, 0, "plant.B", e.what());
  }
  return result;
}

IdentifyResult RunIdentify(const IdentifyStudy& study, std::vector<PlatformLog> logs,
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
  return IdentifyResult{study, std::move(logs), std::move(result)};
}

}  // namespace cleggtune
