// SPEC §4's independent check value: default scenario, lambda1 10, kD 1,
// delta 0.2, K_Cl 0.5, platform dynamic. Each metric within 0.5 % for both
// controllers, resets within +-3.
#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"
#include "sim/check_gains.h"

namespace cleggtune {
namespace {

using testing_util::CheckGains;

void ExpectWithin(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, 0.005 * std::abs(expected)) << what;
}

class CheckValue : public ::testing::TestWithParam<IntegratorMethod> {};

TEST_P(CheckValue, SmcMatchesSpecWithinHalfPercent) {
  Scenario sc;
  sc.simulation.integrator.method = GetParam();
  ClosedLoop loop(sc);
  const RunResult r = loop.Run(CheckGains("smc"));
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  EXPECT_EQ(r.samples, 4000);
  ExpectWithin(r.metrics[Metric::kIAE], 0.21043, "IAE");
  ExpectWithin(r.metrics[Metric::kISE], 0.0024525, "ISE");
  ExpectWithin(r.metrics[Metric::kTVu], 28.603, "TVu");
  ExpectWithin(r.metrics[Metric::kTVuD], 12.973, "TVu_D");
  EXPECT_EQ(r.metrics.resets(), 0);
}

TEST_P(CheckValue, SmcCleggMatchesSpecWithinHalfPercent) {
  Scenario sc;
  sc.simulation.integrator.method = GetParam();
  ClosedLoop loop(sc);
  const RunResult r = loop.Run(CheckGains("smc_clegg"));
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  ExpectWithin(r.metrics[Metric::kIAE], 0.16917, "IAE");
  ExpectWithin(r.metrics[Metric::kISE], 0.0018497, "ISE");
  ExpectWithin(r.metrics[Metric::kTVu], 25.334, "TVu");
  ExpectWithin(r.metrics[Metric::kTVuD], 12.138, "TVu_D");
  EXPECT_NEAR(static_cast<double>(r.metrics.resets()), 246.0, 3.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, CheckValue,
                         ::testing::Values(IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                           IntegratorMethod::kErk),
                         [](const auto& info) { return std::string(ToString(info.param)); });

}  // namespace
}  // namespace cleggtune
