// Robust tuning (docs/robust_tuning.md): every metric of a candidate is a
// statistic over S plant samples of the platform parameters B (eq. 9),
//
//   robust:
//     samples: 16                 # S plant samples per candidate
//     seed: 1
//     plant_uncertainty:
//       from: identified.yaml     # multivariate normal N(B, Sigma) from `cleggtune identify`
//       # or B_std: [s1, ..., s6] # independent normal around the scenario's B
//       # or covariance: [36 values, row-major] (with mean: [..6..], default the scenario's B)
//       scale: 1.0                # multiplies every standard deviation
//     statistic: max              # mean | max | cvar
//     alpha: 0.25                 # cvar: mean of the worst ceil(alpha S) samples
//     noise_seeds: 4              # N noise sequences: every plant sample under each
//
// The samples are drawn once from the seed (common random numbers: every
// candidate sees the same plants, so the search stays deterministic) and
// every candidate's S closed loops run as one batched lockstep run
// (sim/batched_closed_loop.h). A sample that stops early makes the
// candidate infeasible.
//
// With noise_seeds N >= 1 the measurement noise (the scenario's
// noise.position_std) is sampled too, by common random numbers as well: the
// robust samples are the product of the S plant samples and the N noise
// sequences of noise.seed, noise.seed + 1, ..., noise.seed + N - 1 (sample
// m = j S + s: plant sample s under seed noise.seed + j), the same for
// every candidate, so a noisy front is deterministic, and each sample's run
// is the `simulate` run with that B and that noise.seed.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/common/enum_table.h"
#include "cleggtune/schema/schema.h"
#include "cleggtune/sim/batched_closed_loop.h"
#include "cleggtune/tuning/closed_loop_problem.h"

namespace cleggtune::tuning {

enum class RobustStatistic { kMean, kMax, kCvar };

}  // namespace cleggtune::tuning

namespace cleggtune {
template <>
struct EnumTable<tuning::RobustStatistic> {
  static constexpr EnumEntry<tuning::RobustStatistic> kEntries[] = {
      {tuning::RobustStatistic::kMean, "mean", "the mean over the plant samples"},
      {tuning::RobustStatistic::kMax, "max", "the worst plant sample"},
      {tuning::RobustStatistic::kCvar, "cvar", "the mean of the worst ceil(alpha S) plant samples"},
  };
};
}  // namespace cleggtune

namespace cleggtune::tuning {

// Where the plant samples come from: N(mean, scale^2 Sigma).
struct PlantUncertainty {
  // An identified.yaml written by `cleggtune identify`: mean = its plant.B,
  // Sigma = its identification.covariance. Read with the recipe (relative
  // to the recipe's file), which then holds the mean and covariance
  // themselves (`from` is cleared and `source` names the file).
  std::optional<std::string> from;
  // Independent normal: Sigma = diag(B_std^2).
  std::optional<std::array<double, 6>> B_std;
  // Sigma given directly, 36 values row-major (symmetric, positive semi-definite).
  std::optional<std::vector<double>> covariance;
  // The mean; unset: the scenario's plant.B.
  std::optional<std::array<double, 6>> mean;
  double scale = 1.0;  // multiplies every standard deviation
  // The input delay drawn jointly with B (an identified.yaml whose
  // covariance is 7 x 7, the delay estimated): its mean (s) and the 7th row
  // of the covariance, [cov(d, B1), ..., cov(d, B6), var(d)]. Unset: every
  // sample keeps the scenario's plant.input_delay.
  std::optional<double> input_delay_mean;
  std::optional<std::vector<double>> input_delay_covariance;

  std::string source;  // not a key: "B_std", "covariance" or the file `from` named
  std::vector<std::string> notes;  // not a key: e.g. parameters the file could not identify

  // Sigma (before the scale), 6 x 6 row-major.
  std::array<double, 36> Covariance() const;

  template <typename Archive>
  void Serialize(Archive* a);
};

struct RobustOptions {
  int samples = 16;
  std::uint64_t seed = 1;
  PlantUncertainty plant_uncertainty;
  RobustStatistic statistic = RobustStatistic::kMax;
  double alpha = 0.25;
  // Also search the nominal front (the scenario's B) and evaluate it under
  // the same samples, for the comparison in report.md.
  bool nominal_front = true;
  // Noise sequences per plant sample (0: the scenario's one sequence, as
  // before the key existed).
  int noise_seeds = 0;

  // The robust samples per candidate: samples x max(1, noise_seeds).
  int Members() const { return samples * (noise_seeds > 0 ? noise_seeds : 1); }

  template <typename Archive>
  void Serialize(Archive* a);
};

// The noise seeds of the robust samples: empty without noise_seeds, else
// scenario_seed + j for j = 0 .. N - 1 (wrapping modulo 2^64).
std::vector<std::uint64_t> RobustNoiseSeeds(const RobustOptions& options, std::uint64_t scenario_seed);

// The batch's members: every plant sample under each noise seed, seed-major
// (member m = j S + s), and the per-member seeds (empty without noise seeds).
struct RobustMembers {
  std::vector<PlatformB> B;
  std::vector<double> input_delay;  // empty: every member keeps the scenario's
  std::vector<std::uint64_t> noise_seeds;
};
// input_delays: one per plant sample (PlantSamples::input_delay), or empty.
RobustMembers RobustMembersOf(const std::vector<PlatformB>& plants, const std::vector<std::uint64_t>& noise_seeds,
                              const std::vector<double>& input_delays = {});

struct PlantSamples {
  std::vector<PlatformB> B;  // S samples, sample s drawn from its own generator
  int redrawn = 0;           // draws with B1 <= 0 or B2 <= 0, drawn again
  // plant.input_delay of each sample (s), when the uncertainty has one
  // (empty otherwise: the scenario's delay for all); draws below 0 are
  // drawn again (the normal truncated at 0).
  std::vector<double> input_delay;
  int delay_redrawn = 0;
  PlatformB mean{};
  std::array<double, 6> std{};  // the standard deviations used (scale included)
};

// Sample s: B = mean + A z, A A^T = scale^2 Sigma (A from Eigen's pivoted
// LDLT, P^T L D^1/2, so a semi-definite Sigma with zero rows is fine), z six
// standard normals by Box-Muller from SplitMix64 seeded with
// SplitMix64Hash(seed ^ SplitMix64Hash(s + 1)) (common/rng.h): the same on
// every platform and standard library, and sample s does not depend on S.
// A draw with B1 <= 0 or B2 <= 0 is drawn again from the same generator;
// throws std::invalid_argument after 1000 such draws for one sample.
// With input_delay_mean and input_delay_covariance, the delay of sample s
// is then drawn from the same generator, from its normal conditional on
// the sample's B (mean mu_d + c^T Sigma_BB^+ (B - mu_B), variance
// var(d) - c^T Sigma_BB^+ c, c = cov(B, d), all scaled by scale^2), so
// that B and d are jointly normal and the B samples are those a 6 x 6
// covariance gives; a delay below 0 is drawn again (at most 1000 times,
// then 0).
PlantSamples DrawPlantSamples(const RobustOptions& options, const PlatformB& scenario_B);

// plant_samples.csv: "sample,B1,B2,B3,B4,B5,B6" (and ",input_delay" when
// the samples have delays), samples 0 .. S-1, numbers that read back to the
// same bits.
std::string PlantSamplesCsv(const std::vector<PlatformB>& samples, const std::vector<double>& input_delay = {});
// Throws std::runtime_error naming the file and line.
std::vector<PlatformB> ReadPlantSamplesCsv(const std::string& path);

// The statistic of `values` (one per plant sample): mean (summed in sample
// order), max, or cvar = the mean of the m = ceil(alpha S) largest values
// (alpha S within 1e-9 of an integer counts as that integer).
double RobustStatisticOf(const std::vector<double>& values, RobustStatistic statistic, double alpha);
int CvarCount(int samples, double alpha);

// The closed loop on every plant sample as a tuning problem: the same
// gains, parameters and metric names as ClosedLoopProblem, each metric the
// statistic over the samples of one batched run (samples and stop_time:
// their minimum over the samples). Completed only when every sample is;
// progress is the least of the samples'. Under a search's limits it watches
// the statistic of each `max`-bounded metric sample by sample (the
// statistics of metrics that only grow only grow) and, with early_stop,
// ends the batch at the first exceeded bound or failed sample.
class RobustClosedLoopProblem : public ClosedLoopProblem {
 public:
  // `nominal` gives the scenario and the gains' mapping; `batch` the samples.
  RobustClosedLoopProblem(const ClosedLoop& nominal, const BatchedClosedLoop& batch, RobustStatistic statistic,
                          double alpha, ControllerConfig base, SearchSpace space,
                          std::vector<std::string> parameter_names = {});

  Evaluation Evaluate(const std::vector<double>& x) const override;
  Evaluation EvaluateWithin(const std::vector<double>& x, const EvaluationLimits& limits) const override;
  // One candidate per batched run (its S samples are the batch).
  std::vector<Evaluation> EvaluateBatchWithin(const std::vector<std::vector<double>>& xs,
                                              const EvaluationLimits& limits) const override {
    return Problem::EvaluateBatchWithin(xs, limits);
  }
  int BatchSize() const override { return 1; }

  // The robust evaluation of a controller, and its per-sample runs.
  Evaluation EvaluateController(const ControllerConfig& controller, const EvaluationLimits& limits = {},
                                BatchRunResult* runs = nullptr) const;
  // The candidate's evaluation from the samples' runs.
  Evaluation Summarise(const BatchRunResult& runs) const;

  const BatchedClosedLoop& batch() const { return batch_; }
  RobustStatistic statistic() const { return statistic_; }
  double alpha() const { return alpha_; }

 private:
  const BatchedClosedLoop& batch_;
  RobustStatistic statistic_;
  double alpha_;
};

}  // namespace cleggtune::tuning
