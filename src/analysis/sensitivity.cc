#include "cleggtune/analysis/sensitivity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cleggtune/exec/thread_pool.h"
#include "cleggtune/control/gain_value.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/search_space.h"
#include "cleggtune/common/clock.h"

namespace cleggtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MetricOf(const RunRecord& r, const std::string& name) {
  double v = kNaN;
  if (r.status != RunStatus::kOk || !MetricByName(r.metrics, name, &v)) return kNaN;
  return v;
}

// (ln f(g (1 + h)) - ln f(g (1 - h))) / (ln(1 + h) - ln(1 - h)).
double Elasticity(double f_plus, double f_minus, double h) {
  if (!(f_plus > 0) || !(f_minus > 0)) return kNaN;
  return (std::log(f_plus) - std::log(f_minus)) / (std::log1p(h) - std::log1p(-h));
}

int StepIndex(const std::vector<double>& steps, double h) {
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (std::abs(steps[i] - h) < 1e-12) return static_cast<int>(i);
  return -1;
}

}  // namespace

bool SensitivityOptions::IsValid(std::string* error) const {
  std::string why;
  if (StepIndex(steps, 0.05) < 0 || StepIndex(steps, -0.05) < 0) why += "steps must contain -0.05 and +0.05; ";
  for (double h : steps)
    if (!(h > -1 && h < 1 && h != 0)) why += "every step must be in (-1, 1) and not 0; ";
  if (metrics.empty()) why += "at least one metric; ";
  for (const std::string& m : metrics) {
    double v = 0;
    if (!MetricByName(Metrics{}, m, &v)) why += "unknown metric '" + m + "'; ";
  }
  if (why.empty()) return true;
  if (error) *error = why.substr(0, why.size() - 2);
  return false;
}

SensitivityResult RunSensitivity(const StudyConfig& study, const SensitivityOptions& options) {
  const double t0 = NowMs();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("sensitivity: " + error);
  if (study.controllers.empty()) throw std::invalid_argument("sensitivity: the study has no controller");
  SensitivityResult res;
  res.study = study;
  res.options = options;
  res.metric_names = MetricNames();
  const auto it = options.controller.empty()
                      ? study.controllers.begin()
                      : std::find_if(study.controllers.begin(), study.controllers.end(),
                                     [&](const ControllerConfig& c) { return c.name == options.controller; });
  if (it == study.controllers.end())
    throw std::invalid_argument("sensitivity: no controller named '" + options.controller + "' in the study");
  res.controller = *it;
  const ControllerConfig& c = res.controller;
  // The centre and every box plot's controller as the type's rules accept
  // them (a config built in code or edited after loading gets no further).
  if (!c.IsValid(&error)) throw std::invalid_argument("sensitivity: " + error);
  for (const ControllerConfig& b : options.box_controllers)
    if (!b.IsValid(&error)) throw std::invalid_argument("sensitivity: box plots: " + error);
  for (std::size_t i = 0; i < options.plant_samples.size(); ++i) {
    const PlatformB& b = options.plant_samples[i];
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (!std::isfinite(b[k]) || (k < 2 && !(b[k] > 0)))
        throw std::invalid_argument("sensitivity: plant sample " + std::to_string(i + 1) + ": B" +
                                    std::to_string(k + 1) + " = " + std::to_string(b[k]) +
                                    (k < 2 ? " (must be a finite number > 0)" : " (must be a finite number)"));
    }
  }

  std::vector<std::string> gains = options.gains;
  if (gains.empty()) {
    if (const ControllerTypeInfo* t = FindControllerType(c.type))
      for (const TunableGain& g : t->tunable)
        if (!g.opt_in) gains.push_back(g.name);
  }
  for (const std::string& g : gains) {
    if (!c.HasKey(g)) throw std::invalid_argument("sensitivity: '" + g + "' is not a gain of " + c.name + " (" + c.type + ")");
  }

  const ClosedLoop loop(study.scenario);
  const std::string platform = ToString(study.scenario.plant.platform);
  res.gains.resize(gains.size());
  struct Job {
    std::size_t gain;
    int step;  // -1: the centre
  };
  std::vector<Job> jobs{{0, -1}};
  for (std::size_t g = 0; g < gains.size(); ++g) {
    GainSensitivity& s = res.gains[g];
    s.gain = gains[g];
    s.value = c.Get(gains[g]);
    s.runs.resize(options.steps.size());
    const Range domain = tuning::GainDomain(gains[g]);
    for (std::size_t k = 0; k < options.steps.size(); ++k) {
      const double v = s.value * (1.0 + options.steps[k]);
      s.values.push_back(v);
      // Within the search domain and what the controller type accepts
      // (its key's range, then its rules between keys).
      ControllerConfig stepped = c;
      bool ok = domain.Contains(v) && s.value != 0.0 && AcceptsGainValue(c, gains[g], v, nullptr);
      if (ok) {
        stepped.Set(gains[g], v);
        ok = stepped.IsValid(nullptr);
      }
      s.in_domain.push_back(ok);
      if (ok) jobs.push_back({g, static_cast<int>(k)});
    }
  }
  RunOptions run_options;
  run_options.cancel = nullptr;  // ParallelFor stops between runs on Ctrl-C
  ParallelFor(jobs.size(), options.threads, [&](std::size_t j) {
    const Job& job = jobs[j];
    ControllerConfig cc = c;
    if (job.step < 0) {
      RunOptions centre_options = run_options;
      centre_options.tail_seconds = res.settle.tail_window;  // the evidence of settling, not the metrics
      const RunResult centre = loop.Run(cc, centre_options);
      res.centre = ToRecord(platform, centre);
      res.centre_evidence = ComputeEvidence(centre, res.settle);
      return;
    }
    GainSensitivity& s = res.gains[job.gain];
    cc.Set(s.gain, s.values[static_cast<std::size_t>(job.step)]);
    s.runs[static_cast<std::size_t>(job.step)] = ToRecord(platform, loop.Run(cc, run_options));
  });
  const int p5 = StepIndex(options.steps, 0.05), m5 = StepIndex(options.steps, -0.05);
  const int p10 = StepIndex(options.steps, 0.10), m10 = StepIndex(options.steps, -0.10);
  for (GainSensitivity& s : res.gains) {
    const auto at = [&](int k, const std::string& m) {
      return k >= 0 && s.in_domain[static_cast<std::size_t>(k)] ? MetricOf(s.runs[static_cast<std::size_t>(k)], m)
                                                                 : kNaN;
    };
    for (const std::string& m : res.metric_names) {
      s.elasticity_5.push_back(Elasticity(at(p5, m), at(m5, m), 0.05));
      s.elasticity_10.push_back(Elasticity(at(p10, m), at(m10, m), 0.10));
    }
    if (s.value == 0.0) {
      s.note = "the gain is 0: a relative change does not move it";
    } else {
      for (std::size_t k = 0; k < options.steps.size(); ++k) {
        if (!s.in_domain[k]) {
          s.note = "outside the gain's range at " + std::to_string(static_cast<int>(std::lround(100 * options.steps[k]))) + " %";
          break;
        }
        if (s.runs[k].status != RunStatus::kOk) {
          s.note = "the run at " + std::to_string(static_cast<int>(std::lround(100 * options.steps[k]))) + " % " +
                   ToString(s.runs[k].status);
          break;
        }
      }
    }
  }

  // Box plots: each controller over the plant samples (one batched run).
  if (!options.plant_samples.empty()) {
    std::vector<ControllerConfig> box = options.box_controllers;
    if (box.empty()) box.push_back(c);
    const BatchedClosedLoop batch(study.scenario, options.plant_samples);
    res.sampled.resize(box.size());
    ParallelFor(box.size(), options.threads, [&](std::size_t b) {
      BatchRunOptions bo;
      bo.cancel = nullptr;
      const BatchRunResult runs = batch.Run(box[b], bo);
      for (const RunResult& r : runs.members) {
        RunRecord rec = ToRecord(platform, r);
        rec.controller = box[b].name;
        res.sampled[b].push_back(rec);
      }
    });
    res.options.box_controllers = box;
  }
  res.wall_ms = NowMs() - t0;
  return res;
}

}  // namespace cleggtune
