#include <gtest/gtest.h>

#include "cleggtune/metrics/metrics.h"

namespace cleggtune {
namespace {

TEST(Metrics, HandComputedSequence) {
  const double Ts = 0.1;
  const std::vector<TaskVector> e = {{1, -2, 0}, {0, 0, 3}, {-1, 1, 1}};
  Input u0, u1, u2;
  u0 << 1, 0, 0, 0, 0;
  u1 << 0, 2, 0, 0, -1;
  u2 << 0, 2, 0, 0, -1;
  Input d0 = Input::Zero(), d1 = Input::Zero(), d2 = Input::Zero();
  d1[0] = 0.5;
  d2[0] = -0.5;
  const Metrics m = ComputeMetrics(Ts, e, {u0, u1, u2}, {d0, d1, d2}, {0, 2, 1});
  EXPECT_DOUBLE_EQ(m[Metric::kIAE], 0.1 * (3 + 3 + 3));
  EXPECT_DOUBLE_EQ(m[Metric::kISE], 0.1 * (5 + 9 + 3));
  EXPECT_DOUBLE_EQ(m[Metric::kTVu], (1 + 2 + 1) + 0.0);  // |U1 - U0|_1 = 4, |U2 - U1|_1 = 0
  EXPECT_DOUBLE_EQ(m[Metric::kTVuD], 0.5 + 1.0);
  EXPECT_DOUBLE_EQ(m[Metric::kMaxError], 3.0);
  EXPECT_EQ(m.resets(), 3);
  EXPECT_EQ(m.samples, 3);
  double v = 0;
  ASSERT_TRUE(MetricByName(m, "TVu_D", &v));
  EXPECT_DOUBLE_EQ(v, 1.5);
  EXPECT_FALSE(MetricByName(m, "tvu", &v));
}

TEST(Metrics, FirstSampleAddsNoVariation) {
  Input big = Input::Constant(100.0);
  const Metrics m = ComputeMetrics(1.0, {TaskVector::Zero()}, {big}, {big}, {0});
  EXPECT_DOUBLE_EQ(m[Metric::kTVu], 0.0);
  EXPECT_DOUBLE_EQ(m[Metric::kTVuD], 0.0);
}

}  // namespace
}  // namespace cleggtune
