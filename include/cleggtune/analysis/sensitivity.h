// Sensitivity of a controller's metrics to its gains, around one gain set
// (e.g. a pick of a tuned front: `cleggtune sensitivity STUDY.yaml`, or
// `cleggtune pick ... --sensitivity`):
//
//  - one gain at a time at g (1 + h) for h in -10 %, -5 %, +5 %, +10 %, the
//    others at their values;
//  - the normalised local elasticity E = d ln f / d ln g by central
//    differences at +-5 %:  E = (ln f(g 1.05) - ln f(g 0.95)) / (ln 1.05 - ln 0.95),
//    (a 1 % change of the gain changes f by about E %), and the same at
//    +-10 % (the two differ where f is not a power law of g nearby);
//  - for a robust study, each metric over the plant samples (box plots) for
//    the controllers given (the nominal and the robust pick).
//
// The runs are independent (ParallelFor): the result does not depend on the
// thread count.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/analysis/run_record.h"
#include "cleggtune/study/study_config.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/sim/settling.h"

namespace cleggtune {

struct SensitivityOptions {
  std::vector<double> steps{-0.10, -0.05, 0.05, 0.10};  // relative gain changes h (the +-5 % pair is required)
  std::vector<std::string> metrics{"IAE", "TVu"};        // the tornado's and box plots' metrics
  std::string controller;  // the study's controller to perturb ("" = its first)
  // Gains to perturb ("" = the type's tunable gains, those of its default search space).
  std::vector<std::string> gains;
  std::vector<PlatformB> plant_samples;             // box plots over these (empty: none)
  std::vector<ControllerConfig> box_controllers;    // the box plots' controllers (empty: the perturbed one)
  int threads = 0;
  bool IsValid(std::string* error) const;
};

struct GainSensitivity {
  std::string gain;
  double value = 0.0;              // the gain at the centre
  std::vector<double> values;      // value (1 + h) per step
  std::vector<RunRecord> runs;     // per step
  std::vector<bool> in_domain;     // false: value (1 + h) is outside the gain's range (not run)
  // Per SensitivityResult::metric_names: the elasticity at +-5 % and at
  // +-10 % (NaN where a run failed, a metric is <= 0, the gain is 0 or a
  // step leaves its domain).
  std::vector<double> elasticity_5, elasticity_10;
  std::string note;                // why an elasticity is missing
};

struct SensitivityResult {
  StudyConfig study;
  SensitivityOptions options;
  ControllerConfig controller;
  RunRecord centre;                      // the gains as given
  // Whether the centre run settles (sim/settling.h, `simulate`'s criterion):
  // elasticities around an oscillating run describe the oscillation.
  SettleCriterion settle;
  RunEvidence centre_evidence;
  std::vector<std::string> metric_names;  // IAE, ISE, TVu, TVu_D, max_error, resets
  std::vector<GainSensitivity> gains;
  // Box plots: per box controller, its per-sample runs.
  std::vector<std::vector<RunRecord>> sampled;
  std::string figures;  // what WriteSensitivity drew, or why not
  double wall_ms = 0.0;
};

// Throws std::invalid_argument for invalid options or an unknown controller.
SensitivityResult RunSensitivity(const StudyConfig& study, const SensitivityOptions& options);

}  // namespace cleggtune
