#include "cleggtune/report/reproduce_config.h"

#include <sstream>

#include "schema/archives.h"
#include "schema/yaml_reader.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;

std::string NoDuplicatePlatforms(const std::vector<PlatformMode>& platforms) {
  for (std::size_t i = 0; i < platforms.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (platforms[i] == platforms[j]) return "platform listed twice";
  return "";
}

// stability_map.lambda1 / .kD: {min, max, points, scale}.
struct AxisKeys {
  GridAxis* axis = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    std::string scale = axis->log ? "log" : "linear";
    a->Visit("min", &axis->min, Key().In(axis->log ? Range::Positive() : Range::Any()).Doc("first grid value"));
    a->Visit("max", &axis->max, Key().In(Range::AtLeast(axis->min, "min")).Doc("last grid value"));
    a->Visit("points", &axis->points, Key().In(Range::Closed(1, 200)).Doc("grid points"));
    a->Visit("scale", &scale, Key().Choices({"log", "linear"}).Doc("grid spacing"));
    axis->log = scale == "log";
    // A log axis needs min > 0 whichever key came first.
    a->Check({"min"}, [this]() -> std::string {
      return axis->log && !(axis->min > 0) ? "a log axis needs min > 0, got " + yaml::FormatNumber(axis->min) : "";
    });
  }
};

struct StabilityKeys {
  StabilityOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("epsilon", &o->epsilon,
             Key().In(Range::GreaterThan(0)).Doc("central-difference step, relative to max(1, |x_j|)"));
    a->Visit("neutral_tolerance", &o->neutral_tolerance,
             Key().In(Range::GreaterThan(0)).Doc("|z - 1| below this: a neutral eigenvalue"));
    a->Visit("integrator", &o->integrator, Key().Flow().Doc("the interval integration of the linearisation"));
  }
};

struct StabilityMapKeys {
  ReproduceOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("delta", &o->map_delta,
             Key().Unit("m").In(Range::Positive()).OmitDefault().Doc("delta of the map (default: the SMC controller's)"));
    AxisKeys lambda1{&o->map_lambda1}, k_d{&o->map_k_d};
    a->Visit("lambda1", &lambda1, Key().Flow().Doc("the lambda1 grid (1/s)"));
    a->Visit("kD", &k_d, Key().Flow().Doc("the kD grid (m/s)"));
  }
};

struct SaturationKeys {
  ReproduceOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("levels", &o->saturation_levels,
             Key().In(Range::NonNegative()).Doc("limits = level x base; 0 = no saturation"));
    a->Check({"levels"}, [this]() -> std::string {
      return o->saturation_levels.empty() ? "expected at least one value" : "";
    });
    a->Visit("base", &o->saturation_base, Key().Unit("m/s, rad/s x4").In(Range::Positive()).Doc("limits at level 1"));
  }
};

struct MonteCarloKeys {
  MonteCarloOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("runs", &o->runs, Key().In(Range::Closed(0, 100000)).Doc("draws of B per platform variant"));
    a->Visit("band", &o->band, Key().In(Range::NonNegative()).Doc("each B_i uniform in B_i (1 +- band)"));
    a->Check({"band"}, [this]() -> std::string {
      return o->band < 1 ? "" : "must be < 1 (B1, B2 must stay > 0), got " + yaml::FormatNumber(o->band);
    });
    a->Visit("seed", &o->seed, Key().Doc("draw n uses a generator seeded from (seed, n)"));
    a->Visit("platforms", &o->platforms, Key().Doc("the variants it runs on ([] for none)"));
    a->Check({"platforms"}, [this] { return NoDuplicatePlatforms(o->platforms); });
  }
};

// The `reproduce:` block: ReproduceOptions (report/reproduce.h).
struct ReproduceKeys {
  ReproduceOptions* o = nullptr;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("platforms", &o->platforms, Key().Doc("variants of Table 1 and of every study"));
    a->Check({"platforms"}, [this]() -> std::string {
      return o->platforms.empty() ? "expected at least one platform" : NoDuplicatePlatforms(o->platforms);
    });
    a->Visit("integrator", &o->integrator,
             Key().Flow().NullAs("study").Doc("replaces simulation.integrator for every run; `study` keeps the study's"));
    a->Visit("integrator_check", &o->integrator_check,
             Key().Doc("Table 1 again with the study's own integrator (when it differs)"));
    a->Visit("threads", &o->threads, Key().In(Range::Closed(0, 256)).Doc("worker threads; 0 = all cores"));
    a->Visit("controllers", &o->controllers,
             Key().OmitDefault().Doc("the pair compared, by name: [smc, smc_clegg]; absent or [] = the first "
                                     "controller of each type"));
    a->Check({"controllers"}, [this]() -> std::string {
      return o->controllers.empty() || o->controllers.size() == 2
                 ? ""
                 : "expected two controller names [smc, smc_clegg], got " + std::to_string(o->controllers.size());
    });
    a->Visit("tail_window", &o->tail_window, Key().Unit("s").In(Range::Positive()).Doc("the evidence window at the end of each run"));
    a->Visit("tracking_bound", &o->tracking_bound,
             Key().Unit("m").In(Range::Positive()).Doc("a run settles when max ||e|| over the tail window stays below it"));
    StabilityKeys stability{&o->stability};
    a->Visit("stability", &stability, Key().Flow().Doc("the linearisation of the one-step map"));
    StabilityMapKeys map{o};
    a->Visit("stability_map", &map, Key().Doc("the (lambda1, kD) stability map"));
    a->Visit("k_cl", &o->k_cl, Key().In(Range::UnitInterval()).Doc("K_Cl values of the sweep (SMC+Clegg only)"));
    a->Check({"k_cl"}, [this]() -> std::string { return o->k_cl.empty() ? "expected at least one value" : ""; });
    a->Visit("sample_times", &o->sample_times, Key().Unit("s").In(Range::Positive()).Doc("Ts values of the sweep"));
    a->Check({"sample_times"}, [this]() -> std::string {
      return o->sample_times.empty() ? "expected at least one value" : "";
    });
    a->Visit("noise_levels", &o->noise_levels,
             Key().Unit("m").In(Range::NonNegative()).Doc("std of the Gaussian noise on the measured h_ee"));
    a->Check({"noise_levels"}, [this]() -> std::string {
      return o->noise_levels.empty() ? "expected at least one value" : "";
    });
    SaturationKeys saturation{o};
    a->Visit("saturation", &saturation, Key().Flow().Doc("the saturation sweep"));
    MonteCarloKeys monte_carlo{&o->monte_carlo};
    a->Visit("monte_carlo", &monte_carlo, Key().Flow().Doc("the Monte-Carlo over B"));
  }
};

void ReadOptions(const ConfigNode& node, ReproduceOptions* o) {
  if (!node.IsPresent() || node.IsNull()) return;
  ReproduceKeys keys{o};
  config::ReadArchive::ReadStruct(node, &keys);
  std::string error;
  if (!o->IsValid(&error)) node.Fail(error);
}

ReproduceStudy Read(const ConfigNode& root) {
  ReproduceStudy out;
  out.study = ReadStudyConfig(root, {"reproduce"});
  ReadOptions(root["reproduce"], &out.options);
  // Every swept sample time must give the study's duration a whole number of
  // samples within simulation.max_samples, like the study's own.
  const ConfigNode sample_times = root["reproduce"]["sample_times"];
  for (std::size_t i = 0; i < out.options.sample_times.size(); ++i) {
    SimulationOptions sim = out.study.scenario.simulation;
    sim.sample_time = out.options.sample_times[i];
    if (const std::string why = sim.SampleCountError(); !why.empty()) {
      const ConfigNode at = sample_times.IsPresent() ? sample_times[i] : root;
      at.Fail(why);
    }
  }
  // The pair compared must exist before anything runs.
  if (const std::string why = ControllerPairError(out.study, out.options.controllers); !why.empty())
    root["reproduce"]["controllers"].Fail(why);
  int smc = 0, clegg = 0;
  for (const ControllerConfig& c : out.study.controllers) {
    smc += c.type == "smc";
    clegg += c.type == "smc_clegg";
  }
  if (smc == 0 || clegg == 0) {
    const ConfigNode controllers = root["controllers"];
    (controllers.IsPresent() ? controllers : root)
        .Fail("reproduce needs one controller of type smc and one of type smc_clegg");
  }
  return out;
}

}  // namespace

ReproduceStudy LoadReproduceStudy(const std::string& path) { return Read(LoadStudyDocument(path)); }

ReproduceStudy ParseReproduceStudy(const std::string& yaml_text, const std::string& file_label) {
  ReproduceStudy s = Read(ParseStudyDocument(yaml_text, file_label));
  s.study.path.clear();
  return s;
}

std::string ToYaml(const ReproduceOptions& options) {
  ReproduceOptions o = options;
  ReproduceKeys keys{&o};
  std::string block = config::WriteYaml(keys);
  std::string out = "reproduce:\n";
  for (std::size_t p = 0; p < block.size();) {
    const std::size_t e = block.find('\n', p);
    out += "  " + block.substr(p, e - p) + "\n";
    p = e + 1;
  }
  return out;
}

std::vector<KeyDoc> ReproduceKeysDoc() {
  ReproduceOptions o;
  ReproduceKeys keys{&o};
  return config::DocumentStruct(keys, "reproduce");
}

}  // namespace cleggtune
