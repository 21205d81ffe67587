// The metric catalogue is the one list every writer, reader and codec
// iterates over: these tests hold the places that once named the metrics
// one by one to it (a metric added to the catalogue reaches each of them).
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/analysis_codec.h"
#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/metrics/metrics.h"
#include "cleggtune/tuning/closed_loop_problem.h"
#include "report/json_output.h"

namespace cleggtune {
namespace {

// Distinct values in every slot, so that a swapped or forgotten slot shows.
Metrics Numbered() {
  Metrics m;
  for (std::size_t i = 0; i < kMetricCount; ++i) m.values[i] = MetricCatalogue()[i].whole ? 7.0 * (i + 1) : 0.25 + i;
  m.samples = 42;
  return m;
}

TEST(MetricCatalogue, EntriesAreInIndexOrderWithDistinctNamesAndAHook) {
  const auto& catalogue = MetricCatalogue();
  for (std::size_t i = 0; i < catalogue.size(); ++i) {
    const MetricInfo& m = catalogue[i];
    EXPECT_EQ(static_cast<std::size_t>(m.id), i) << m.name;
    EXPECT_NE(m.add, nullptr) << m.name;
    EXPECT_NE(std::string(m.doc), "") << m.name;
    EXPECT_EQ(FindMetric(m.name), &m) << m.name;
    EXPECT_EQ(&InfoOf(m.id), &m) << m.name;
    EXPECT_EQ(MetricNames()[i], m.name);
  }
  EXPECT_EQ(FindMetric("iae"), nullptr);  // names are exact
  EXPECT_EQ(FindMetric("samples"), nullptr);  // a run's length, not a metric
}

TEST(MetricCatalogue, TheOlderMetricsKeepTheirNamesUnitsAndOrder) {
  // The JSON keys and CSV columns of files written before the catalogue.
  const std::vector<std::string> older = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  ASSERT_GE(MetricNames().size(), older.size());
  EXPECT_EQ(std::vector<std::string>(MetricNames().begin(), MetricNames().begin() + 6), older);
  EXPECT_EQ(MetricUnit("IAE"), "m·s");
  EXPECT_EQ(MetricUnit("ISE"), "m²·s");
  EXPECT_EQ(MetricUnit("TVu_D"), "m/s + rad/s");
  EXPECT_EQ(MetricUnit("max_error"), "m");
  EXPECT_EQ(MetricUnit("resets"), "");
  EXPECT_EQ(MetricUnit("nonsense"), "");
  EXPECT_TRUE(InfoOf(Metric::kResets).whole);
  EXPECT_FALSE(InfoOf(Metric::kIAE).whole);
}

TEST(MetricCatalogue, JsonCarriesEveryEntryAndCountsAsIntegers) {
  const Metrics m = Numbered();
  const nlohmann::json j = MetricsJson(m);
  EXPECT_EQ(j.size(), kMetricCount);
  for (const MetricInfo& info : MetricCatalogue()) {
    ASSERT_TRUE(j.contains(info.name)) << info.name;
    EXPECT_EQ(j[info.name].get<double>(), m[info.id]) << info.name;
    EXPECT_EQ(j[info.name].is_number_integer(), info.whole) << info.name;
  }
}

TEST(MetricCatalogue, TheRankCodecCarriesEveryEntry) {
  Metrics m = Numbered();
  const std::string bytes = Encode(m);
  Metrics back;
  Decode(bytes, &back);
  EXPECT_EQ(back.values, m.values);
  EXPECT_EQ(back.samples, 42);
}

TEST(MetricCatalogue, RunMetricsAreTheCatalogueThenSamplesAndStopTime) {
  using tuning::ClosedLoopProblem;
  const std::vector<std::string> names = ClosedLoopProblem::RunMetricNames();
  ASSERT_EQ(names.size(), kMetricCount + 2);
  EXPECT_EQ(names[ClosedLoopProblem::kSamplesIndex], "samples");
  EXPECT_EQ(names[ClosedLoopProblem::kStopTimeIndex], "stop_time");
  const Metrics m = Numbered();
  const std::vector<double> values = ClosedLoopProblem::RunMetricValues(m, 42, 0.41);
  ASSERT_EQ(values.size(), names.size());
  for (const MetricInfo& info : MetricCatalogue()) {
    const int i = static_cast<int>(info.id);
    EXPECT_EQ(names[static_cast<std::size_t>(i)], info.name);
    EXPECT_EQ(values[static_cast<std::size_t>(i)], m[info.id]) << info.name;
    EXPECT_EQ(ClosedLoopProblem::RunMetric(m, i, 0.01), m[info.id]) << info.name;
  }
  EXPECT_EQ(values[ClosedLoopProblem::kSamplesIndex], 42.0);
  EXPECT_EQ(values[ClosedLoopProblem::kStopTimeIndex], 0.41);
  EXPECT_DOUBLE_EQ(ClosedLoopProblem::RunMetric(m, ClosedLoopProblem::kStopTimeIndex, 0.01), 0.41);
}

}  // namespace
}  // namespace cleggtune
