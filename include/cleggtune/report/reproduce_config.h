// The study file of `cleggtune reproduce`: a SPEC §5 study plus an optional
// top-level `reproduce:` block (every key optional, defaults in
// ReproduceOptions; docs/reproduce.md lists them):
//
//   reproduce:
//     platforms: [dynamic, kinematic, compensated]
//     integrator: {method: erk, rtol: 1.0e-10, atol: 1.0e-12}   # or `study`
//     integrator_check: true
//     threads: 0
//     tail_window: 10          # s
//     tracking_bound: 0.05     # m
//     stability: {epsilon: 1.0e-6, neutral_tolerance: 1.0e-6,
//                 integrator: {method: erk, rtol: 1.0e-12, atol: 1.0e-14}}
//     stability_map: {delta: 0.8, lambda1: {min: 1, max: 100, points: 25, scale: log},
//                     kD: {min: 0.1, max: 100, points: 25, scale: log}}
//     k_cl: [0, 0.1, ..., 1]
//     sample_times: [0.002, 0.005, 0.01, 0.02, 0.04]
//     noise_levels: [0, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3]
//     saturation: {levels: [0, 2, 1, 0.5, 0.25], base: [1, 1, 1, 1, 1]}
//     monte_carlo: {runs: 100, band: 0.2, seed: 1, platforms: [dynamic]}
//
// Bad input throws ConfigError with file:line, key and a "did you mean".
#pragma once

#include <string>
#include <vector>

#include "cleggtune/study/study_config.h"
#include "cleggtune/report/reproduce.h"

namespace cleggtune {

struct ReproduceStudy {
  StudyConfig study;
  ReproduceOptions options;
};

ReproduceStudy LoadReproduceStudy(const std::string& path);
ReproduceStudy ParseReproduceStudy(const std::string& yaml_text, const std::string& file_label);

// The resolved `reproduce:` block (every default written out) as YAML that
// the loader reads back.
std::string ToYaml(const ReproduceOptions& options);

// Every key of the `reproduce:` block, for `cleggtune keys reproduce`.
std::vector<KeyDoc> ReproduceKeysDoc();

}  // namespace cleggtune
