// Diagnosis of a model that a closed-loop recording contradicts: the platform
// re-identified from the recording itself (as `identify` would, with the
// input delay estimated) and compared with the model validate predicted
// with, parameter by parameter (docs/diagnosis.md).
//
// The rule for "moved". Each check compares the refit r (std s_r, from the
// refit's covariance) with the model's value m (std s_m, from the model's
// covariance; 0 for a value the model holds fixed, e.g. a fixed input delay)
// through
//     z = |r - m| / sqrt(s_m^2 + s_r^2)
// (infinite when both stds are 0 and the values differ), and the parameter
// moved when z > kMovedZ = 3. Why this rule: the model was fitted on other
// data than the recording, so under "the model is right" r - m is the
// difference of two independent, asymptotically normal estimates of the
// same value, normal with mean 0 and variance s_m^2 + s_r^2 (a 95 %-interval
// overlap test is neither: it ignores how the two errors add). A two-sided
// z > 3 has probability 0.27 % per check, so over the at most 9 checks (B1..B6,
// the delay, the two noise levels) the chance that a right model is flagged
// anywhere is at most 9 x 0.27 % = 2.4 % (Bonferroni), below the usual 5 %,
// while a 20 % change of a parameter the recording determines well (B1,
// B2 of a closed loop that accelerates, a latency of a few samples) is tens
// of stds away. The stds are the Gauss-Newton ones of the fits: when the
// refit's residuals are not white (its residual analysis says so) they are
// optimistic and the summary says so; a refit that fails identify's
// acceptance (IdentificationResult::usable) still gives its checks, and the
// summary names the first reason.
//
// The noise checks ("noise_u", "noise_omega") compare the refit's residual
// std (estimation data, plain std) with the model's measurement noise; the
// refit's std of a std is s / sqrt(2 (n - p)) (n residuals of the output,
// p free parameters: Gaussian noise), the model's is 0 (the file gives no
// sample size). They are one-sided: the noise moved only when the recording
// is noisier than the model says (z > 3 and r > m); less noise than the model
// assumed does not contradict a band drawn with more. A check the refit
// cannot make (a parameter the recording does not determine: its std is NaN;
// a parameter or delay the options hold fixed; a noise level the model does
// not report) has z = NaN, moved = false and is named in the summary.
//
// next_step, in this order: a B or the input delay moved -> "re-identify"
// (the model itself is wrong; the summary names what moved); else the noise
// moved -> "widen the robust spread" (B and the delay hold, the noise the band
// was drawn with is too small); else, with the metrics' outcome given: metrics
// worse than the band -> "retune" (the model holds: the gains, not the model,
// fall short); outside the band on the better side -> "widen the robust
// spread" (the model holds within its intervals but the band is too narrow);
// inside the band or unknown -> "none".
//
// Closed-loop data. In a closed loop the commands depend on the measurements
// and so on their noise: a fit that regresses the measured velocities on
// inputs built from the same noisy measurements (equation error, the
// derivative of noisy odometry) is biased, because its regressors correlate
// with its errors. The output-error fit used here simulates the model from
// the commands as recorded and compares the simulated velocities with the
// measured ones; its residual at t_k is the measurement noise at t_k (plus
// any model error). The simulated velocity at t_k depends only on commands
// that acted before t_k (a command held from its instant, later with a
// latency), computed from measurements before t_k, so with WHITE measurement noise
// the inputs are uncorrelated with the residuals and the fit is consistent
// in closed loop as in open loop (the "direct approach" with a correct,
// here white, noise model). It is biased when the noise is coloured or an
// unmeasured disturbance acts on the platform (wheel slip, a push): the
// controller reacts to it, so later commands correlate with later
// residuals. The refit's residual analysis (whiteness, independence of the
// inputs) is the check of that assumption, and the summary says when it fails.
// The equation-error start is only a start (its bias is removed by the
// output-error iterations). A closed loop may also excite the platform
// little (a slow task): parameters it does not determine come out not
// identifiable (NaN std) and are not tested.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {

// The threshold of the rule above.
inline constexpr double kMovedZ = 3.0;

// The model validate predicted with: identified.yaml's B, its covariance (zeros and
// has_covariance=false when the file has none), its input delay and the delay's std
// (0 when fixed), and the measurement noise the file reports (NaN when absent).
struct ValidatedModel {
  std::array<double, 6> B{};
  std::array<std::array<double, 6>, 6> covariance{};
  bool has_covariance = false;
  double input_delay = 0.0, input_delay_std = 0.0;
  std::array<double, 2> residual_std{NAN, NAN};  // u (m/s), omega (rad/s)
};

struct ParameterCheck {
  std::string name;                  // "B1".."B6", "input_delay", "noise_u", "noise_omega"
  double model = 0, model_std = 0;   // what the model says (std 0: known/fixed)
  double refit = 0, refit_std = 0;   // the closed-loop refit (std NaN: not determined)
  std::array<double, 2> refit_ci95{};
  // |refit - model| / sqrt(model_std^2 + refit_std^2) (inf when both 0 and
  // differ; NaN when the check cannot be made, see `tested`)
  double z = 0;
  bool moved = false;   // z > kMovedZ (noise: one-sided, the recording noisier)
  bool tested = true;   // false: not determined, fixed, or not in the model (why in `note`)
  std::string note;
};

// What validate found for the metrics, for next_step (see above).
enum class MetricsOutcome {
  kUnknown,        // not given: next_step considers only the parameters
  kInsideBand,     // every metric inside its band
  kOutsideBetter,  // some metric outside its band, none worse than it
  kOutsideWorse,   // some metric worse than its band
};

struct Diagnosis {
  bool ran = false;  // false: why_not says why (too short, no commands, fit failed)
  std::string why_not;
  std::vector<ParameterCheck> checks;  // B1..B6, input_delay, noise_u, noise_omega
  std::vector<std::string> moved;      // names of the checks that moved, e.g. {"B1","B2","input_delay"}
  std::string next_step;               // "re-identify" | "widen the robust spread" | "retune" | "none"
  std::string summary;                 // one or two sentences for report.md / stderr
  IdentificationResult refit;          // the whole refit, for the report
};

// A recording must give the refit at least this many measurements in its
// estimation part (all logs together), so that the fit and its residual
// analysis (identify's 25 lags) have data; fewer gives ran = false.
inline constexpr std::size_t kMinDiagnosisSamples = 100;

// Re-identifies the platform from closed-loop recordings (commands sent and the platform's
// measured velocities, as identify reads them) with `options` (validate passes identify's
// defaults with the delay estimated) and compares with `model`. Never prints; throws
// std::invalid_argument only for invalid arguments (no logs, invalid options, a model B
// or std that is not finite, a negative std) and Cancelled when the cancellation flag is
// raised; a recording too short, without commands, or a fit that fails gives ran = false
// with the reason.
Diagnosis DiagnoseModel(const std::vector<PlatformLog>& logs, const ValidatedModel& model,
                        const IdentificationOptions& options,
                        MetricsOutcome metrics = MetricsOutcome::kUnknown);

}  // namespace cleggtune
