// `cleggtune tune` as a library call: RunTuning (tuning/tuning_study.h)
// inside its results directory.
#pragma once

#include "cleggtune/tuning/tuning_study.h"

namespace cleggtune::tuning {

// RunTuning with the results directory: the lock, the --resume and
// --overwrite rules, evaluations appended as they come, and the final set of
// files written together. Throws ConfigError for a --resume whose study.yaml
// differs from the study's (and the other refusals), std::runtime_error for I/O.
// On a rank other than the root of a distributed study: RunTuning from the
// evaluations the root read for --resume, and nothing written.
TuningStudyResult RunTuningStudy(const TuningStudy& study, const TuneOptions& options = {});

}  // namespace cleggtune::tuning
