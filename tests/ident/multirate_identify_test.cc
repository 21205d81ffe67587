// Identification from multi-rate logs: the bag fixtures (20 Hz commands,
// 50 Hz odometry, epoch ns stamps that never coincide; known B), the exact
// zero-order hold against resampling onto the odometry grid, and the same
// data as sparse and per-topic-time CSVs.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/config_error.h"
#include "cleggtune/ident/bag.h"
#include "cleggtune/ident/excitation.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_simulation.h"
#include "test_util/expect_contains.h"

namespace cleggtune {
namespace {

const std::string kData = std::string(CLEGGTUNE_SOURCE_DIR) + "/tests/data/bags/";
constexpr std::array<double, 6> kTrueB = {0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
constexpr int kMain[4] = {0, 1, 3, 5};  // B1, B2, B4, B6

double RelativeError(const IdentificationResult& r, int i) { return (r.B[i] - kTrueB[i]) / kTrueB[i]; }

// The naive alternative: each odometry sample paired with the command last
// received before it, as if the command had switched at the odometry stamp.
PlatformLog ResampledOntoOdometry(const PlatformLog& log) {
  PlatformLog r = log;
  r.command.t = log.t;
  r.command.u_ref.clear();
  r.command.omega_ref.clear();
  std::size_t hint = 0;
  for (double t : log.t) {
    const std::array<double, 2> c = CommandAt(log.command, t, InputHold::kZeroOrderHold, &hint);
    r.command.u_ref.push_back(c[0]);
    r.command.omega_ref.push_back(c[1]);
  }
  return r;
}

// The simulation integrates across every switch: with the commands held
// from their own stamps it reproduces the noise-free short fixture (the
// script's own RK4, h <= 0.2 ms) to the integration error of max_step
// 2.5 ms, (h / tau)^4 ~ (2.5e-3 / 0.23)^4 ~ 1e-8 relative.
TEST(MultiRate, SimulationMatchesTheScriptsNoiseFreeRunAcrossCommandSwitches) {
  const PlatformLog log = ReadBagLog(kData + "short_plain.mcap", {}, "logs[0]");
  double worst = 0.0, scale = 0.0;
  // x(t_0) from the script's run: integrate from the first command (t = 0, at rest).
  PlatformLog from_zero = log;
  from_zero.t.insert(from_zero.t.begin(), 0.0);
  from_zero.u.insert(from_zero.u.begin(), 0.0);
  from_zero.omega.insert(from_zero.omega.begin(), 0.0);
  SimulatePlatform<double, double>(kTrueB.data(), 0.0, 0.0, from_zero, from_zero.size(), InputHold::kZeroOrderHold,
                                   0.0025, [&](std::size_t k, double u, double w) {
                                     worst = std::max({worst, std::abs(u - from_zero.u[k]), std::abs(w - from_zero.omega[k])});
                                     scale = std::max({scale, std::abs(from_zero.u[k]), std::abs(from_zero.omega[k])});
                                   });
  EXPECT_LT(worst, 1e-7 * scale);
  EXPECT_GT(scale, 0.3);
}

// Noise-free: B to the integration error (1e-5 relative), and the SQLite
// copy of the same messages gives the identical B.
TEST(MultiRate, RecoversBFromTheNoiseFreeBagAndTheSqliteCopyGivesTheSameB) {
  IdentificationOptions o;
  o.validation_fraction = 0.2;
  const IdentificationResult mcap = IdentifyPlatform({ReadBagLog(kData + "short_plain.mcap", {}, "l")}, o);
  const IdentificationResult sql = IdentifyPlatform({ReadBagLog(kData + "short_sqlite", {}, "l")}, o);
  const IdentificationResult lz4 = IdentifyPlatform({ReadBagLog(kData + "short_lz4.mcap", {}, "l")}, o);
  for (int i : kMain) EXPECT_LT(std::abs(RelativeError(mcap, i)), 1e-5) << kParameterNames[i] << " " << mcap.B[i];
  EXPECT_EQ(mcap.B, sql.B);
  EXPECT_EQ(mcap.B, lz4.B);
  EXPECT_GT(mcap.fit_u, 99.99);
  EXPECT_TRUE(mcap.usable);
}

// Resampling the commands onto the odometry grid (each odometry sample
// paired with the command last received before it) delays every switch by
// up to one odometry interval (10 ms on average, uniform in [0, 20 ms)); the
// fit absorbs the lag with a faster platform, so B1 and B2 come out low.
// On the noise-free run the exact hold recovers B to 1e-6 while resampling
// misses B1 and B2 by more than 1 %. These tests fail if the simulation is
// "simplified" to switch the input at measurement stamps only.
TEST(MultiRate, ResamplingOntoTheOdometryGridBiasesBAndTheExactHoldDoesNot) {
  IdentificationOptions o;
  o.validation_fraction = 0.2;
  const PlatformLog log = ReadBagLog(kData + "short_plain.mcap", {}, "l");
  const IdentificationResult exact = IdentifyPlatform({log}, o);
  const IdentificationResult resampled = IdentifyPlatform({ResampledOntoOdometry(log)}, o);
  for (int i : kMain) EXPECT_LT(std::abs(RelativeError(exact, i)), 1e-6) << kParameterNames[i];
  EXPECT_LT(RelativeError(resampled, 0), -0.01);
  EXPECT_LT(RelativeError(resampled, 1), -0.01);
}

// Noisy long run (u: std 0.003 m/s, omega: 0.01 rad/s, 1000 samples): the
// exact hold recovers B1, B2, B4, B6 within 1 % and within 4 of its standard
// errors; the resampled fit misses B1 and B2 by more than 1 % and by more
// than 4 standard errors of the exact fit (its sampling spread).
TEST(MultiRate, ExactHoldRecoversBFromTheNoisyBagWhileResamplingIsBiased) {
  const PlatformLog log = ReadBagLog(kData + "long_zstd.mcap", {}, "logs[0]");
  const IdentificationOptions o;
  const IdentificationResult exact = IdentifyPlatform({log}, o);
  const IdentificationResult resampled = IdentifyPlatform({ResampledOntoOdometry(log)}, o);
  for (int i : kMain) {
    SCOPED_TRACE(kParameterNames[i]);
    EXPECT_LT(std::abs(RelativeError(exact, i)), 0.01);
    EXPECT_LT(std::abs(exact.B[i] - kTrueB[i]), 4 * exact.std_error[i]);
  }
  for (int i : {0, 1}) {
    SCOPED_TRACE(kParameterNames[i]);
    EXPECT_LT(RelativeError(resampled, i), -0.01);
    EXPECT_GT(kTrueB[i] - resampled.B[i], 4 * exact.std_error[i]);
  }
  std::printf("exact: B1 %+.3f %%, B2 %+.3f %%, B4 %+.3f %%, B6 %+.3f %%; resampled: B1 %+.3f %%, B2 %+.3f %%, "
              "B4 %+.3f %%, B6 %+.3f %%\n",
              100 * RelativeError(exact, 0), 100 * RelativeError(exact, 1), 100 * RelativeError(exact, 3),
              100 * RelativeError(exact, 5), 100 * RelativeError(resampled, 0), 100 * RelativeError(resampled, 1),
              100 * RelativeError(resampled, 3), 100 * RelativeError(resampled, 5));
  // White measurement noise and the right model: white residuals.
  EXPECT_TRUE(exact.residual_analysis.white) << exact.residual_analysis.verdict;
  EXPECT_TRUE(exact.usable);
}

// The same noisy run from the scan (no summary) and from big-endian CDR with
// TwistStamped commands (header stamps = the switch instants) gives the same B.
TEST(MultiRate, EveryLongFixtureGivesTheSameB) {
  const IdentificationOptions o;
  const IdentificationResult a = IdentifyPlatform({ReadBagLog(kData + "long_zstd.mcap", {}, "l")}, o);
  const IdentificationResult b = IdentifyPlatform({ReadBagLog(kData + "long_nosummary.mcap", {}, "l")}, o);
  const IdentificationResult c = IdentifyPlatform({ReadBagLog(kData + "long_be_stamped.mcap", {}, "l")}, o);
  EXPECT_EQ(a.B, b.B);
  EXPECT_EQ(a.B, c.B);
}

// The bag's log as a sparse CSV (one time column, a topic's cells empty on
// rows where it had no message) and as a CSV with a time column per topic:
// read back to the same log, hence the same B.
TEST(MultiRate, SparseAndPerTopicTimeCsvsReadBackTheSameLog) {
  const PlatformLog log = ReadBagLog(kData + "short_plain.mcap", {}, "logs[0]");
  const std::string sparse = FormatPlatformLog(log, {}, 17);
  EXPECT_CONTAINS(sparse, "\n0,0.");  // the first command alone on its row: measurement cells empty
  LogReadOptions s;
  s.time_unit = TimeUnit::kSeconds;
  const PlatformLog back = ParsePlatformLog(sparse, "sparse.csv", s, "logs[0]");
  EXPECT_EQ(back.command.t, log.command.t);
  EXPECT_EQ(back.command.u_ref, log.command.u_ref);
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.omega, log.omega);

  // Per-topic time columns: rows k hold command k and measurement k.
  std::string text = "cmd_t,u_ref,omega_ref,odom_t,u,omega\n";
  char row[256];
  for (std::size_t k = 0; k < std::max(log.command.size(), log.size()); ++k) {
    std::string line;
    if (k < log.command.size()) {
      std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g", log.command.t[k], log.command.u_ref[k], log.command.omega_ref[k]);
      line += row;
    } else {
      line += ",,";
    }
    if (k < log.size()) {
      std::snprintf(row, sizeof row, ",%.17g,%.17g,%.17g", log.t[k], log.u[k], log.omega[k]);
      line += row;
    } else {
      line += ",,,";
    }
    text += line + "\n";
  }
  LogReadOptions p;
  p.columns.t = "odom_t";
  p.columns.t_command = "cmd_t";
  const PlatformLog per_topic = ParsePlatformLog(text, "per_topic.csv", p, "logs[0]");
  EXPECT_EQ(per_topic.command.t, log.command.t);
  EXPECT_EQ(per_topic.t, log.t);
  EXPECT_EQ(per_topic.u, log.u);
  EXPECT_EQ(per_topic.time.unit, TimeUnit::kSeconds);  // auto: 20 ms steps

  IdentificationOptions o;
  o.validation_fraction = 0.2;
  EXPECT_EQ(IdentifyPlatform({log}, o).B, IdentifyPlatform({per_topic}, o).B);
}

// The stamps of a 50 Hz log written in s, ms, us and ns, from zero and since
// the epoch: auto finds the unit and every version becomes the same seconds.
TEST(TimeUnits, AutoDetectsSMsUsNsFromZeroAndSinceTheEpoch) {
  ExcitationConfig c;
  c.duration = 4.0;
  c.sample_time = 0.02;
  c.jitter = 0.002;
  const PlatformLog ref = GenerateExcitation(c).log;
  struct Case {
    double scale, offset;
    TimeUnit unit;
    bool epoch;
  } cases[] = {
      {1.0, 0.0, TimeUnit::kSeconds, false},   {1e3, 0.0, TimeUnit::kMilliseconds, false},
      {1e6, 0.0, TimeUnit::kMicroseconds, false}, {1e9, 0.0, TimeUnit::kNanoseconds, false},
      {1.0, 1.7e9, TimeUnit::kSeconds, true},  {1e3, 1.7e12, TimeUnit::kMilliseconds, true},
      {1e6, 1.7e15, TimeUnit::kMicroseconds, true}, {1e9, 1.7e18, TimeUnit::kNanoseconds, true},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(std::string(ToString(k.unit)) + (k.epoch ? " since the epoch" : " from zero"));
    std::string text = "t,u_ref,omega_ref,u,omega\n";
    char row[256];
    for (std::size_t i = 0; i < ref.size(); ++i) {
      // Integers where the unit is fine enough (as loggers write ns), else decimals.
      const double t = k.offset + ref.t[i] * k.scale;
      if (k.scale >= 1e6) std::snprintf(row, sizeof row, "%.0f", t);
      else std::snprintf(row, sizeof row, "%.9f", t);
      text += row;
      std::snprintf(row, sizeof row, ",%.17g,%.17g,%.17g,%.17g\n", ref.command.u_ref[i], ref.command.omega_ref[i],
                    ref.u[i], ref.omega[i]);
      text += row;
    }
    const PlatformLog log = ParsePlatformLog(text, "log.csv", LogReadOptions{}, "logs[0]");
    EXPECT_EQ(log.time.unit, k.unit) << log.time.reason;
    EXPECT_TRUE(log.time.detected);
    EXPECT_EQ(log.time.epoch, k.epoch);
    ASSERT_EQ(log.size(), ref.size());
    // What the text keeps: integers round to half a unit, decimals to 1 ns;
    // an epoch offset in a double (here and in the file) costs < 1 us.
    const double tolerance = (k.scale >= 1e6 ? 0.5 / k.scale : 1e-9) + (k.epoch ? 1e-6 : 0.0);
    for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(log.t[i], ref.t[i], tolerance) << i;
  }
}

TEST(TimeUnits, MedianIntervalOutsideTheRangeIsRefusedWithTheFigure) {
  std::string text = "t,u_ref,omega_ref,u,omega\n";
  for (int i = 0; i < 50; ++i) text += std::to_string(1700000000000000000LL + i * 20000000LL) + ",0,0,0,0\n";
  // ns epoch stamps read as seconds: 2e7 s between samples.
  LogReadOptions o;
  o.time_unit = TimeUnit::kSeconds;
  try {
    ParsePlatformLog(text, "log.csv", o, "logs[0]");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "log.csv:1: logs[0].time_unit: the median interval between measurements is 2e+07 s "
                              "with time_unit s; it must lie in [1e-4, 1] s");
  }
  // Auto gets it right (the magnitude is an epoch in ns).
  EXPECT_EQ(ParsePlatformLog(text, "log.csv", LogReadOptions{}, "logs[0]").time.unit, TimeUnit::kNanoseconds);
  // 5 s steps are nothing in any unit.
  std::string slow = "t,u_ref,omega_ref,u,omega\n";
  for (int i = 0; i < 10; ++i) slow += std::to_string(5 * i) + ",0,0,0,0\n";
  o.time_unit = TimeUnit::kSeconds;
  try {
    ParsePlatformLog(slow, "log.csv", o, "logs[0]");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "the median interval between measurements is 5 s");
  }
}

TEST(ResidualAnalysis, WhiteNoiseIsWhiteAndColouredNoiseIsNot) {
  Random rng(5);
  ResidualSegment white, coloured;
  double ar = 0.0, input = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double e1 = rng.Normal(), e2 = rng.Normal();
    ar = 0.8 * ar + rng.Normal();  // AR(1): r(tau) = 0.8^tau
    if (k % 25 == 0) input = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    white.e_u.push_back(e1);
    white.e_omega.push_back(e2);
    white.u_ref.push_back(input);
    white.omega_ref.push_back(-input);
    coloured.e_u.push_back(ar);
    coloured.e_omega.push_back(e2 + 0.5 * input);  // depends on the input
    coloured.u_ref.push_back(input);
    coloured.omega_ref.push_back(-input);
  }
  const ResidualAnalysis a = AnalyseResiduals({white}, 25, 0.02);
  EXPECT_TRUE(a.white) << a.verdict;
  EXPECT_TRUE(a.independent) << a.verdict;
  EXPECT_NEAR(a.autocorrelation[0].bound, 2.5758 / std::sqrt(2000.0), 1e-4);
  EXPECT_EQ(a.autocorrelation[0].r[0], 1.0);
  const ResidualAnalysis b = AnalyseResiduals({coloured}, 25, 0.02);
  EXPECT_FALSE(b.autocorrelation[0].pass);
  EXPECT_NEAR(b.autocorrelation[0].r[1], 0.8, 0.05);
  EXPECT_FALSE(b.white);
  EXPECT_FALSE(b.cross[1][0].pass);  // e_omega x u_ref
  EXPECT_FALSE(b.independent);
  // chi^2 quantile (Wilson-Hilferty) against the table value chi^2_0.99(25) = 44.314.
  EXPECT_NEAR(ChiSquare99(25), 44.314, 0.1);
  EXPECT_EQ(AllowedOutside(51), 3);  // P(Bin(51, 0.01) > 2) = 1.5 % > 1 %, > 3: 0.2 %
}

TEST(Cancellation, StopsLogReadingAndTheFit) {
  std::string text = "t,u_ref,omega_ref,u,omega\n";
  for (int i = 0; i < 300000; ++i) text += std::to_string(i * 0.01) + ",0.1,0.2,0.3,0.4\n";
  RequestCancellation();
  EXPECT_THROW(ParsePlatformLog(text, "big.csv", LogReadOptions{}, "logs[0]"), Cancelled);
  ExcitationConfig c;
  c.duration = 5.0;
  EXPECT_THROW(IdentifyPlatform({GenerateExcitation(c).log}, IdentificationOptions()), Cancelled);
  ResetCancellation();
  EXPECT_NO_THROW(ParsePlatformLog(text, "big.csv", LogReadOptions{}, "logs[0]"));
}

}  // namespace
}  // namespace cleggtune
