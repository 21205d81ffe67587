// Monte-Carlo over plant mismatch: SMC and SMC+Clegg on plants whose
// platform dynamics B (eq. 9) are drawn within a band around the nominal
// ones; the controllers do not use B, the plant does. On `compensated` the
// inner velocity loop keeps the nominal B (plant.nominal_B, default the
// scenario's B) while the plant's true B is drawn, so its cancellation of
// eq. 9 is imperfect by the draw's mismatch.
//
// Draw n has its own generator seeded from (seed, n), so a result depends on
// the seed only, never on the thread count or the order runs finish in.
// Like the sweeps (analysis/sweeps.h), AddMonteCarlo puts the runs and the
// summary on a TaskList and RunMonteCarlo runs them at once.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cleggtune/analysis/run_record.h"
#include "cleggtune/exec/task_list.h"
#include "cleggtune/sim/scenario.h"

namespace cleggtune {

struct MonteCarloOptions {
  int runs = 100;           // draws of B per platform variant
  double band = 0.2;        // each B_i drawn uniformly in B_i (1 +- band)
  std::uint64_t seed = 1;   // draw n uses its own generator seeded from (seed, n)
  // The variants `reproduce` runs it on: `dynamic` (the default) and
  // `compensated` (the inner loop's nominal B against the drawn true B);
  // `kinematic` ignores the platform dynamics.
  std::vector<PlatformMode> platforms{PlatformMode::kDynamic};
  bool IsValid(std::string* error) const;
};

struct MonteCarloDraw {
  int index = 0;
  std::array<double, 6> B{};
  RunRecord smc, smc_clegg;
};

// Of the runs that ended ok.
struct Distribution {
  double mean = 0, std = 0, min = 0, p05 = 0, median = 0, p95 = 0, max = 0;
  int count = 0;
};

struct MonteCarloResult {
  std::string platform;
  std::vector<MonteCarloDraw> draws;
  Distribution smc_IAE, clegg_IAE, smc_TVu, clegg_TVu;
  int diverged_smc = 0, diverged_clegg = 0;
  // Shares over the draws where both runs are ok.
  double share_clegg_better_IAE = 0.0;
  double share_clegg_better_TVu = 0.0;
  double share_clegg_better_both = 0.0;
};

// Mean, sample standard deviation (n - 1), min, max and the 5 / 50 / 95 %
// quantiles by linear interpolation between order statistics (type 7).
Distribution Summarise(std::vector<double> values);

// Draw `index`: B_i (1 + band (2 u_i - 1)), u_i uniform in [0, 1) from
// std::mt19937_64 seeded by SplitMix64Hash(seed ^ SplitMix64Hash(index + 1))
// (common/rng.h) — the same on every platform and standard library.
std::array<double, 6> DrawB(const std::array<double, 6>& nominal, double band, std::uint64_t seed,
                            int index);

// The Monte-Carlo on one platform variant (`scenario.plant.platform`): its
// 2 runs per draw, then the summary, on `tasks`. Throws
// std::invalid_argument for invalid options.
void AddMonteCarlo(const Scenario& scenario, const ControllerConfig& smc, const ControllerConfig& smc_clegg,
                   const MonteCarloOptions& options, MonteCarloResult* result, TaskList* tasks);
// `done` is called with the number of runs finished.
MonteCarloResult RunMonteCarlo(const Scenario& scenario, const ControllerConfig& smc,
                               const ControllerConfig& smc_clegg, const MonteCarloOptions& options,
                               int threads, const std::function<void(std::size_t)>& done = {});

}  // namespace cleggtune
