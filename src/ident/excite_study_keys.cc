// The excite study file (keys: docs/identification.md), declared once in
// the proxies below (ident/study_keys.h).
#include <string>
#include <vector>

#include "cleggtune/schema/names.h"
#include "cleggtune/ident/ident_study.h"
#include "schema/archives.h"
#include "schema/yaml_reader.h"
#include "ident/study_keys.h"

namespace cleggtune {
namespace {

using internal::AcceptKeys;
using internal::CheckRange;
using internal::ColumnsKeys;
using internal::kReads;
using internal::kWrites;
using internal::Relative;
using internal::Rule;
using yaml::ConfigNode;

std::string NyquistProblem(double f, double nyquist) {
  return f < nyquist ? "" : "must be below the Nyquist frequency 1 / (2 sample_time) = " + yaml::FormatNumber(nyquist) + " Hz";
}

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
}  // namespace

std::string ExciteStudyYaml(const ExciteStudy& study, const std::string& directory) {
  ExciteStudy copy = study;
  ExciteKeys keys{&copy, directory.empty() ? "." : directory};
  return "# Resolved excite study (every default written out); paths relative to this file.\n" +
         config::WriteYaml(keys);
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
}  // namespace cleggtune
