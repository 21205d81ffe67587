// Diagnosis of a model that a closed-loop recording contradicts: the platform
// re-identified from the recording and compared with the model, parameter by
// parameter. (valc's branch: the agreed interface with a stub implementation;
// valf's branch owns and implements this header.)
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_log.h"

namespace cleggtune {
// The model validate predicted with: identified.yaml's B, its covariance (zeros and
// has_covariance=false when the file has none), its input delay and the delay's std
// (0 when fixed), and the measurement noise the file reports (NaN when absent).
struct ValidatedModel {
  std::array<double, 6> B{};
  std::array<std::array<double, 6>, 6> covariance{};
  bool has_covariance = false;
  double input_delay = 0.0, input_delay_std = 0.0;
  std::array<double, 2> residual_std{NAN, NAN};   // u (m/s), omega (rad/s)
};
struct ParameterCheck {
  std::string name;            // "B1".."B6", "input_delay", "noise_u", "noise_omega"
  double model = 0, model_std = 0;       // what the model says (std 0: known/fixed)
  double refit = 0, refit_std = 0;       // the closed-loop refit
  std::array<double, 2> refit_ci95{};
  double z = 0;                // |refit - model| / sqrt(model_std^2 + refit_std^2) (inf when both 0 and differ)
  bool moved = false;          // beyond the intervals (rule documented in the header)
};
struct Diagnosis {
  bool ran = false;            // false: why_not says why (too short, no commands, fit failed)
  std::string why_not;
  std::vector<ParameterCheck> checks;
  std::vector<std::string> moved;   // names of the checks that moved, e.g. {"B1","B2","input_delay"}
  std::string next_step;            // "re-identify" | "widen the robust spread" | "retune" | "none"
  std::string summary;              // one or two sentences for report.md / stderr
  IdentificationResult refit;       // the whole refit, for the report
};
// Re-identifies the platform from closed-loop recordings (commands sent and the platform's
// measured velocities, as identify reads them) with `options` (validate passes identify's
// defaults with the delay estimated) and compares with `model`. Never prints; throws only for
// invalid arguments; a fit that fails gives ran = false with the reason.
Diagnosis DiagnoseModel(const std::vector<PlatformLog>& logs, const ValidatedModel& model,
                        const IdentificationOptions& options);
}  // namespace cleggtune
