// The metric catalogue: every performance index of a run, in one table.
//
// Each entry names the metric (its key in JSON, its column in CSV files and
// its spelling in `objectives:` / `constraints:`), its unit, a one-line doc,
// its direction and flags, and how it is computed: a hook called once per
// controller sample with that sample's error and inputs. Writers, readers,
// codecs, objectives, constraints, reports and figures iterate over
// MetricCatalogue() instead of naming metrics, so a new metric is a new
// `Metric` value, a new table entry (metric_catalogue.cc) and its hook.
//
// Every metric's running value never decreases during a run (a sum of
// nonnegative terms or a running maximum): the constraint watch stops a run
// at the first sample a `max` bound is exceeded, relying on it.
//
// The table's order is the column order of every file: a new metric goes at
// the end so that the columns of older files keep their positions.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cleggtune/model/parameters.h"

namespace cleggtune {

// Index of a metric in the catalogue (and in Metrics::values).
enum class Metric : int {
  kIAE,       // Ts sum_k ||e_k||_1
  kISE,       // Ts sum_k ||e_k||_2^2
  kTVu,       // sum_{k>=1} ||U_k - U_{k-1}||_1
  kTVuD,      // the same on U_D
  kMaxError,  // max_k ||e_k||_2
  kResets,    // number of axis resets
  kITAE,      // Ts sum_k t_k ||e_k||_1, t_k = k Ts
  kCount,
};
inline constexpr std::size_t kMetricCount = static_cast<std::size_t>(Metric::kCount);

// One controller sample k as the hooks see it (U_prev, UD_prev: sample k-1's,
// zero at k = 0).
struct MetricSample {
  const TaskVector& e;
  const Input& U;
  const Input& U_D;
  const Input& U_prev;
  const Input& UD_prev;
  int resets;          // axis resets at this sample
  long k;              // sample index, t_k = k * sample_time
  double sample_time;  // Ts
};

struct MetricInfo {
  Metric id;
  const char* name;  // "IAE": JSON key, CSV column, objective/constraint name
  const char* unit;  // "m·s"; "" for a count
  const char* doc;   // one line for reports and docs
  bool whole;        // a whole number for one run (a count)
  bool nonnegative;  // never below 0 for a run
  bool minimise;     // lower is better (every metric today)
  int decimals;      // fixed decimals in text tables (simulate's table)
  int width;         // that table's column width
  // Accumulates sample s into `value` (starting from 0.0).
  void (*add)(double& value, const MetricSample& s);
};

// The catalogue, in column order (MetricCatalogue()[i].id == Metric(i)).
const std::array<MetricInfo, kMetricCount>& MetricCatalogue();
const MetricInfo& InfoOf(Metric metric);
// The entry named `name`, nullptr when no metric has that name.
const MetricInfo* FindMetric(std::string_view name);
// The catalogue's names in order ("IAE", "ISE", ...).
const std::vector<std::string>& MetricNames();

// "m·s" for IAE, "m/s + rad/s" for TVu (U stacks u in m/s and the angular
// rates in rad/s, so its variation sums both), "" for a count or an unknown name.
std::string MetricUnit(const std::string& metric);
// "IAE (m·s)"; the bare name when the metric has no unit.
std::string MetricLabel(const std::string& metric);

}  // namespace cleggtune
