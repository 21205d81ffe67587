// Stub of DiagnoseModel (validate/diagnosis.h) for valc's branch only: valf's
// src/validate/diagnosis.cc replaces this file at the merge (delete this one).
#include "cleggtune/validate/diagnosis.h"

namespace cleggtune {

Diagnosis DiagnoseModel(const std::vector<PlatformLog>& logs, const ValidatedModel&, const IdentificationOptions&,
                        MetricsOutcome) {
  Diagnosis d;
  d.ran = false;
  d.why_not = logs.empty() ? "no recording with commands and odometry twist"
                           : "the closed-loop re-identification is not built into this binary";
  d.next_step = "none";
  return d;
}

}  // namespace cleggtune
