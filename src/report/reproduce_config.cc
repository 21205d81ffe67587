#include "cleggtune/report/reproduce_config.h"

#include <sstream>

#include "config/yaml_reader.h"

namespace cleggtune {
namespace {

using yaml::ConfigNode;
using yaml::Range;

const std::vector<std::string> kPlatformNames{"dynamic", "kinematic", "compensated"};

std::vector<PlatformMode> ReadPlatforms(const ConfigNode& node) {
  std::vector<PlatformMode> out;
  for (const ConfigNode& item : node.Items()) {
    PlatformMode mode = PlatformMode::kDynamic;
    ParseEnum(item.AsChoice(kPlatformNames), &mode);
    for (PlatformMode m : out)
      if (m == mode) item.Fail("platform listed twice");
    out.push_back(mode);
  }
  if (out.empty()) node.Fail("expected at least one platform");
  return out;
}

IntegratorOptions ReadIntegrator(const ConfigNode& node, IntegratorOptions o) {
  node.CheckKeys({"method", "rtol", "atol", "max_steps"});
  if (const ConfigNode method = node["method"]; method.IsPresent()) {
    ParseEnum(method.AsChoice(EnumNames<IntegratorMethod>()), &o.method);
  }
  node.Read("rtol", &o.rtol, Range::Positive());
  node.Read("atol", &o.atol, Range::Positive());
  node.Read("max_steps", &o.max_steps, Range::AtLeast(1));
  return o;
}

GridAxis ReadAxis(const ConfigNode& node, GridAxis axis) {
  node.CheckKeys({"min", "max", "points", "scale"});
  if (const ConfigNode scale = node["scale"]; scale.IsPresent()) {
    axis.log = scale.AsChoice({"log", "linear"}) == "log";
  }
  node.Read("min", &axis.min, axis.log ? Range::Positive() : Range::Any());
  node.Read("max", &axis.max, Range::AtLeast(axis.min, "min"));
  node.Read("points", &axis.points, Range::Closed(1, 200));
  return axis;
}

std::vector<double> ReadValues(const ConfigNode& node, const Range& range) {
  std::vector<double> v = node.AsDoubles(ConfigNode::kAnyLength, range);
  if (v.empty()) node.Fail("expected at least one value");
  return v;
}

void ReadOptions(const ConfigNode& node, ReproduceOptions* o) {
  if (!node.IsPresent() || node.IsNull()) return;
  node.CheckKeys({"platforms", "integrator", "integrator_check", "threads", "tail_window",
                  "tracking_bound", "stability", "stability_map", "k_cl", "sample_times",
                  "noise_levels", "saturation", "monte_carlo"});
  if (const ConfigNode p = node["platforms"]; p.IsPresent()) o->platforms = ReadPlatforms(p);
  if (const ConfigNode integ = node["integrator"]; integ.IsPresent()) {
    if (integ.IsScalar()) {
      integ.AsChoice({"study"});  // `integrator: study` keeps simulation.integrator
      o->integrator.reset();
    } else {
      o->integrator = ReadIntegrator(integ, o->integrator.value_or(IntegratorOptions{}));
    }
  }
  node.Read("integrator_check", &o->integrator_check);
  node.Read("threads", &o->threads, Range::Closed(0, 256));
  node.Read("tail_window", &o->tail_window, Range::Positive());
  node.Read("tracking_bound", &o->tracking_bound, Range::Positive());
  if (const ConfigNode s = node["stability"]; s.IsPresent()) {
    s.CheckKeys({"epsilon", "neutral_tolerance", "integrator"});
    s.Read("epsilon", &o->stability.epsilon, Range::GreaterThan(0));
    s.Read("neutral_tolerance", &o->stability.neutral_tolerance, Range::GreaterThan(0));
    if (const ConfigNode integ = s["integrator"]; integ.IsPresent()) {
      o->stability.integrator = ReadIntegrator(integ, o->stability.integrator);
    }
  }
  if (const ConfigNode m = node["stability_map"]; m.IsPresent()) {
    m.CheckKeys({"delta", "lambda1", "kD"});
    if (const ConfigNode d = m["delta"]; d.IsPresent()) o->map_delta = d.AsDouble(Range::Positive());
    if (const ConfigNode a = m["lambda1"]; a.IsPresent()) o->map_lambda1 = ReadAxis(a, o->map_lambda1);
    if (const ConfigNode a = m["kD"]; a.IsPresent()) o->map_k_d = ReadAxis(a, o->map_k_d);
  }
  if (const ConfigNode v = node["k_cl"]; v.IsPresent()) o->k_cl = ReadValues(v, Range::UnitInterval());
  if (const ConfigNode v = node["sample_times"]; v.IsPresent())
    o->sample_times = ReadValues(v, Range::Positive());
  if (const ConfigNode v = node["noise_levels"]; v.IsPresent())
    o->noise_levels = ReadValues(v, Range::NonNegative());
  if (const ConfigNode s = node["saturation"]; s.IsPresent()) {
    s.CheckKeys({"levels", "base"});
    if (const ConfigNode v = s["levels"]; v.IsPresent())
      o->saturation_levels = ReadValues(v, Range::NonNegative());
    s.Read("base", &o->saturation_base, Range::Positive());
  }
  if (const ConfigNode mc = node["monte_carlo"]; mc.IsPresent()) {
    mc.CheckKeys({"runs", "band", "seed", "platforms"});
    mc.Read("runs", &o->monte_carlo.runs, Range::Closed(0, 100000));
    if (const ConfigNode band = mc["band"]; band.IsPresent()) {
      o->monte_carlo.band = band.AsDouble(Range::NonNegative());
      if (!(o->monte_carlo.band < 1)) band.Fail("must be < 1 (B1, B2 must stay > 0), got " + band.Describe());
    }
    mc.Read("seed", &o->monte_carlo.seed);
    if (const ConfigNode p = mc["platforms"]; p.IsPresent()) {
      o->monte_carlo.platforms = p.Items().empty() ? std::vector<PlatformMode>{} : ReadPlatforms(p);
    }
  }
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

std::string Num(double v) { return yaml::FormatNumber(v); }

template <typename C>
std::string List(const C& values) {
  std::string s = "[";
  bool first = true;
  for (double v : values) {
    s += (first ? "" : ", ") + Num(v);
    first = false;
  }
  return s + "]";
}

std::string Platforms(const std::vector<PlatformMode>& p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? ", " : "") + std::string(ToString(p[i]));
  return s + "]";
}

std::string Integrator(const IntegratorOptions& o) {
  return std::string("{method: ") + ToString(o.method) + ", rtol: " + Num(o.rtol) +
         ", atol: " + Num(o.atol) + ", max_steps: " + std::to_string(o.max_steps) + "}";
}

std::string Axis(const GridAxis& a) {
  return "{min: " + Num(a.min) + ", max: " + Num(a.max) + ", points: " + std::to_string(a.points) +
         ", scale: " + (a.log ? "log" : "linear") + "}";
}

}  // namespace

ReproduceStudy LoadReproduceStudy(const std::string& path) { return Read(LoadStudyDocument(path)); }

ReproduceStudy ParseReproduceStudy(const std::string& yaml_text, const std::string& file_label) {
  ReproduceStudy s = Read(ParseStudyDocument(yaml_text, file_label));
  s.study.path.clear();
  return s;
}

std::string ToYaml(const ReproduceOptions& o) {
  std::ostringstream out;
  out << "reproduce:\n"
      << "  platforms: " << Platforms(o.platforms) << "\n"
      << "  integrator: " << (o.integrator ? Integrator(*o.integrator) : std::string("study")) << "\n"
      << "  integrator_check: " << (o.integrator_check ? "true" : "false") << "\n"
      << "  threads: " << o.threads << "  # 0 = all cores\n"
      << "  tail_window: " << Num(o.tail_window) << "  # s\n"
      << "  tracking_bound: " << Num(o.tracking_bound) << "  # m\n"
      << "  stability: {epsilon: " << Num(o.stability.epsilon)
      << ", neutral_tolerance: " << Num(o.stability.neutral_tolerance)
      << ", integrator: " << Integrator(o.stability.integrator) << "}\n"
      << "  stability_map:\n";
  if (o.map_delta) out << "    delta: " << Num(*o.map_delta) << "\n";
  out << "    lambda1: " << Axis(o.map_lambda1) << "\n"
      << "    kD: " << Axis(o.map_k_d) << "\n"
      << "  k_cl: " << List(o.k_cl) << "\n"
      << "  sample_times: " << List(o.sample_times) << "  # s\n"
      << "  noise_levels: " << List(o.noise_levels) << "  # m\n"
      << "  saturation: {levels: " << List(o.saturation_levels) << ", base: " << List(o.saturation_base)
      << "}\n"
      << "  monte_carlo: {runs: " << o.monte_carlo.runs << ", band: " << Num(o.monte_carlo.band)
      << ", seed: " << o.monte_carlo.seed << ", platforms: " << Platforms(o.monte_carlo.platforms)
      << "}\n";
  return out.str();
}

}  // namespace cleggtune
