// Private: nlohmann::json views of results, shared by the writers of every
// command (simulate, tune, reproduce) so keys are spelt once.
#pragma once

#include <nlohmann/json.hpp>

#include "cleggtune/metrics/metrics.h"
#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {

// {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"}
nlohmann::json MetricsJson(const Metrics& m);
// MetricsJson plus controller, status, message, samples, stop_time,
// damped_samples, wall_ms, integrator{steps, rhs_evals, error_test_failures}.
nlohmann::json RunResultJson(const RunResult& r);

}  // namespace cleggtune
