// ITAE, the metric added through the catalogue alone: its hook against the
// closed form, and its place in the catalogue (after the older metrics, so
// the columns of older files keep their positions).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/metrics/metric_catalogue.h"
#include "cleggtune/metrics/metrics.h"

namespace cleggtune {
namespace {

// A constant error e over N samples: Ts sum_k (k Ts) ||e||_1 = Ts^2 ||e||_1 N (N - 1) / 2.
TEST(Itae, ConstantErrorMatchesTheClosedForm) {
  const double Ts = 0.01;
  const long N = 1000;
  const TaskVector e(0.1, -0.2, 0.3);  // ||e||_1 = 0.6
  std::vector<TaskVector> es(static_cast<std::size_t>(N), e);
  std::vector<Input> U(static_cast<std::size_t>(N), Input::Zero());
  std::vector<int> resets(static_cast<std::size_t>(N), 0);
  const Metrics m = ComputeMetrics(Ts, es, U, U, resets);
  const double expected = Ts * 0.6 * Ts * static_cast<double>(N * (N - 1) / 2);
  EXPECT_NEAR(m[Metric::kITAE], expected, 1e-12 * expected);
  EXPECT_NEAR(expected, 29.97, 1e-9);
  // The same error weighted by time: ITAE = IAE * mean t_k.
  EXPECT_NEAR(m[Metric::kITAE], m[Metric::kIAE] * Ts * static_cast<double>(N - 1) / 2, 1e-12 * expected);
}

TEST(Itae, WeighsLateErrorsMoreThanEarlyOnes) {
  const double Ts = 0.5;
  const std::vector<Input> U(3, Input::Zero());
  // One unit of error at t = 0, then at t = 1 s: only the second counts.
  const Metrics early = ComputeMetrics(Ts, {{1, 0, 0}, {0, 0, 0}, {0, 0, 0}}, U, U, {0, 0, 0});
  const Metrics late = ComputeMetrics(Ts, {{0, 0, 0}, {0, 0, 0}, {0, -1, 0}}, U, U, {0, 0, 0});
  EXPECT_EQ(early[Metric::kITAE], 0.0);
  EXPECT_DOUBLE_EQ(late[Metric::kITAE], 0.5 * 1.0 * 1.0);
  EXPECT_DOUBLE_EQ(early[Metric::kIAE], late[Metric::kIAE]);
}

TEST(Itae, IsTheLastCatalogueEntryWithItsUnit) {
  const auto& catalogue = MetricCatalogue();
  EXPECT_STREQ(catalogue.back().name, "ITAE");
  EXPECT_EQ(MetricUnit("ITAE"), "m·s²");
  EXPECT_EQ(MetricLabel("ITAE"), "ITAE (m·s²)");
  const std::vector<std::string> older = {"IAE", "ISE", "TVu", "TVu_D", "max_error", "resets"};
  EXPECT_EQ(std::vector<std::string>(MetricNames().begin(), MetricNames().begin() + 6), older);
  double v = -1;
  ASSERT_TRUE(MetricByName(Metrics{}, "ITAE", &v));
  EXPECT_EQ(v, 0.0);
}

}  // namespace
}  // namespace cleggtune
