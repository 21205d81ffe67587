// Output-error identification (Ceres): recovery, uncertainty, robustness,
// irregular sampling, options and the bad-input cases.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/ident/excitation.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_simulation.h"

namespace cleggtune {
namespace {

constexpr std::array<double, 6> kPaperB{0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
// A platform with strong centripetal (B3) and coupling (B5) terms: with the
// paper's tiny B3, B5 their effect on u and omega is ~0.1 % of the signal,
// below 1 % noise (see PaperPlatformWithNoise...).
constexpr std::array<double, 6> kCoupledB{0.2604, 0.2509, -0.02, 0.9965, 0.1, 1.0768};

// 60 s at 100 Hz: a multisine on u_ref over the platform's bandwidth and a
// PRBS on omega_ref.
ExcitationConfig Experiment(const std::array<double, 6>& B, double noise = 0.0,
                            std::uint64_t noise_seed = 2) {
  ExcitationConfig c;
  c.B = B;
  c.duration = 60.0;
  c.sample_time = 0.01;
  c.u_ref.amplitude = 1.0;
  c.u_ref.f_max = 1.0;
  c.omega_ref.amplitude = 1.5;
  c.relative_noise = true;
  c.u_noise_std = c.omega_noise_std = noise;
  c.noise_seed = noise_seed;
  return c;
}

double RelativeError(double estimate, double truth) { return std::abs(estimate - truth) / std::abs(truth); }

int InsideIntervals(const IdentificationResult& r, const std::array<double, 6>& truth) {
  int inside = 0;
  for (int i = 0; i < 6; ++i) inside += (r.ci95[i][0] <= truth[i] && truth[i] <= r.ci95[i][1]) ? 1 : 0;
  return inside;
}

TEST(OutputError, RecoversBFromANoiseFreeExciteLogTo1e6) {
  // Through the CSV text, as `cleggtune excite` writes it (17 digits).
  const ExcitationResult ex = GenerateExcitation(Experiment(kPaperB));
  const PlatformLog log = ParsePlatformLog(FormatPlatformLog(ex.log, {}, 17), "excite.csv", {});
  const IdentificationResult r = IdentifyPlatform({log}, IdentificationOptions());
  EXPECT_EQ(r.termination, "CONVERGENCE");
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(r.B[i], kPaperB[i]), 1e-6) << "B" << i + 1 << " = " << r.B[i];
    EXPECT_TRUE(r.identifiable[i]);
  }
  EXPECT_GT(r.fit_u, 99.9999);
  EXPECT_GT(r.fit_omega, 99.9999);
  ASSERT_EQ(r.logs.size(), 1u);
  EXPECT_EQ(r.logs[0].estimation_samples, 4200u);  // t < 0.7 * 59.99
  // The equation-error start is only approximate; the refinement did the work.
  EXPECT_GT(RelativeError(r.equation_error.B[0], kPaperB[0]), 1e-4);
}

TEST(OutputError, PaperPlatformWithNoiseLiesInsideItsIntervals) {
  const ExcitationResult ex = GenerateExcitation(Experiment(kPaperB, 0.01));
  const IdentificationResult r = IdentifyPlatform({ex.log}, IdentificationOptions());
  EXPECT_GE(InsideIntervals(r, kPaperB), 5);
  for (int i : {0, 1, 3, 5}) EXPECT_LT(RelativeError(r.B[i], kPaperB[i]), 0.03) << "B" << i + 1;
  // The estimated noise scales match the truth.
  EXPECT_NEAR(r.noise_sigma[0] / ex.u_noise_std, 1.0, 0.05);
  EXPECT_NEAR(r.noise_sigma[1] / ex.omega_noise_std, 1.0, 0.05);
  EXPECT_NEAR(r.residual_variance, 1.0, 0.1);
  // The paper's B5 (u omega coupling) moves omega by ~0.2 % of its size: at
  // 1 % noise its own interval says it is known only to tens of per cent.
  EXPECT_GT(r.std_error[4] / kPaperB[4], 0.1);
}

TEST(OutputError, CoupledPlatformWithOnePercentNoiseIsWithinThreePercent) {
  const ExcitationResult ex = GenerateExcitation(Experiment(kCoupledB, 0.01));
  const IdentificationResult r = IdentifyPlatform({ex.log}, IdentificationOptions());
  EXPECT_GE(InsideIntervals(r, kCoupledB), 5);
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(r.B[i], kCoupledB[i]), 0.03) << "B" << i + 1 << " = " << r.B[i];
    EXPECT_LT(r.std_error[i] / std::abs(kCoupledB[i]), 0.01) << "B" << i + 1;
  }
  EXPECT_GT(r.fit_u, 98.0);
  EXPECT_GT(r.fit_omega, 98.0);
}

TEST(OutputError, IntervalsHaveTheirNominalCoverageOverNoiseSeeds) {
  int inside = 0, total = 0;
  for (std::uint64_t seed = 11; seed < 19; ++seed) {
    ExcitationConfig c = Experiment(kCoupledB, 0.01, seed);
    c.duration = 30.0;
    const IdentificationResult r = IdentifyPlatform({GenerateExcitation(c).log}, IdentificationOptions());
    inside += InsideIntervals(r, kCoupledB);
    total += 6;
  }
  // 95 % intervals: 45.6 of 48 expected, binomial sd 1.5.
  EXPECT_GE(inside, 41) << inside << " of " << total;
}

TEST(OutputError, HuberResistsTwoPercentOutliersWherePlainLeastSquaresDoesNot) {
  ExcitationConfig c = Experiment(kCoupledB, 0.01);
  c.outlier_fraction = 0.02;
  c.outlier_amplitude = 3.0;  // x RMS of the signal
  const PlatformLog log = GenerateExcitation(c).log;
  IdentificationOptions plain;
  IdentificationOptions huber;
  huber.loss = LossType::kHuber;
  const IdentificationResult rp = IdentifyPlatform({log}, plain);
  const IdentificationResult rh = IdentifyPlatform({log}, huber);
  double worst_plain = 0.0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(rh.B[i], kCoupledB[i]), 0.03) << "Huber B" << i + 1 << " = " << rh.B[i];
    worst_plain = std::max(worst_plain, RelativeError(rp.B[i], kCoupledB[i]));
  }
  EXPECT_GT(worst_plain, 0.03);
  EXPECT_GE(InsideIntervals(rh, kCoupledB), 5);
  // Auto scale: c = 1.345 x the robust noise scale, in output units.
  EXPECT_NEAR(rh.loss_scale[0] / rh.noise_sigma[0], 1.345, 0.2);

  IdentificationOptions cauchy;
  cauchy.loss = LossType::kCauchy;
  cauchy.loss_scale = 0.01;  // explicit, m/s and rad/s
  const IdentificationResult rc = IdentifyPlatform({log}, cauchy);
  for (int i = 0; i < 6; ++i) EXPECT_LT(RelativeError(rc.B[i], kCoupledB[i]), 0.03) << "Cauchy B" << i + 1;
  EXPECT_EQ(rc.loss_scale[0], 0.01);
}

TEST(OutputError, JitteredTimeStampsGiveTheSameAnswer) {
  ExcitationConfig c = Experiment(kPaperB);
  const IdentificationResult uniform = IdentifyPlatform({GenerateExcitation(c).log}, IdentificationOptions());
  c.jitter = 0.45 * c.sample_time;
  const ExcitationResult jittered_log = GenerateExcitation(c);
  const IdentificationResult jittered = IdentifyPlatform({jittered_log.log}, IdentificationOptions());
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(jittered.B[i], kPaperB[i]), 1e-6) << "B" << i + 1;
    EXPECT_LT(RelativeError(jittered.B[i], uniform.B[i]), 1e-6) << "B" << i + 1;
  }
  // With noise, the two estimates agree within their uncertainty.
  ExcitationConfig n = Experiment(kCoupledB, 0.01);
  const IdentificationResult nu = IdentifyPlatform({GenerateExcitation(n).log}, IdentificationOptions());
  n.jitter = 0.45 * n.sample_time;
  const IdentificationResult nj = IdentifyPlatform({GenerateExcitation(n).log}, IdentificationOptions());
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(nj.B[i] - nu.B[i]), 4.0 * std::hypot(nj.std_error[i], nu.std_error[i])) << "B" << i + 1;
  }
}

TEST(OutputError, LinearInputHoldFitsLinearlyInterpolatedInputs) {
  // Truth simulated with inputs ramping between the samples.
  PlatformLog log = GenerateExcitation(Experiment(kPaperB)).log;
  SimulatePlatform<double, double>(kPaperB.data(), 0.0, 0.0, log, log.size(), InputHold::kLinear, 0.0005,
                                   [&](std::size_t k, double u, double w) {
                                     log.u[k] = u;
                                     log.omega[k] = w;
                                   });
  IdentificationOptions linear;
  linear.input_hold = InputHold::kLinear;
  const IdentificationResult rl = IdentifyPlatform({log}, linear);
  const IdentificationResult rz = IdentifyPlatform({log}, IdentificationOptions());
  double worst_zoh = 0.0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(rl.B[i], kPaperB[i]), 1e-6) << "B" << i + 1;
    worst_zoh = std::max(worst_zoh, RelativeError(rz.B[i], kPaperB[i]));
  }
  EXPECT_GT(worst_zoh, 1e-3) << "the hold matters";
}

TEST(OutputError, FitsSeveralLogsAndTheirInitialStates) {
  ExcitationConfig a = Experiment(kPaperB);
  a.duration = 30;
  ExcitationConfig b = a;
  b.seed = 7;
  b.u0 = 0.4;
  b.omega0 = -0.6;
  b.u_ref.type = SignalType::kSteps;
  b.u_ref.period = 2.0;
  PlatformLog la = GenerateExcitation(a).log, lb = GenerateExcitation(b).log;
  la.source = "a.csv";
  lb.source = "b.csv";
  const IdentificationResult r = IdentifyPlatform({la, lb}, IdentificationOptions());
  for (int i = 0; i < 6; ++i) EXPECT_LT(RelativeError(r.B[i], kPaperB[i]), 1e-6) << "B" << i + 1;
  ASSERT_EQ(r.logs.size(), 2u);
  EXPECT_EQ(r.logs[1].source, "b.csv");
  EXPECT_NEAR(r.logs[1].x0[0], 0.4, 1e-9);
  EXPECT_NEAR(r.logs[1].x0[1], -0.6, 1e-9);
  EXPECT_EQ(r.free_parameters, 10u);
}

TEST(OutputError, FixedParametersStayAndGetNoInterval) {
  const PlatformLog log = GenerateExcitation(Experiment(kPaperB, 0.01)).log;
  IdentificationOptions o;
  o.fixed[2] = o.fixed[4] = true;
  o.fixed_value[2] = -4.99e-4;
  o.fixed_value[4] = 0.0;
  const IdentificationResult r = IdentifyPlatform({log}, o);
  EXPECT_EQ(r.B[2], -4.99e-4);
  EXPECT_EQ(r.B[4], 0.0);
  EXPECT_EQ(r.equation_error.B[4], 0.0);
  EXPECT_EQ(r.std_error[2], 0.0);
  EXPECT_TRUE(r.fixed[2]);
  EXPECT_EQ(r.free_parameters, 6u);
  for (int i : {0, 1, 3, 5}) EXPECT_LT(RelativeError(r.B[i], kPaperB[i]), 0.03);
}

TEST(OutputError, ActiveBoundStopsTheParameterAndDropsItsInterval) {
  ExcitationConfig c = Experiment(kPaperB);
  c.duration = 20;
  const PlatformLog log = GenerateExcitation(c).log;
  IdentificationOptions o;
  o.upper[3] = 0.9;  // truth 0.9965
  o.weights = std::array<double, 2>{1.0, 1.0};  // one pass
  const IdentificationResult r = IdentifyPlatform({log}, o);
  EXPECT_NEAR(r.B[3], 0.9, 1e-12);
  EXPECT_TRUE(r.at_bound[3]);
  EXPECT_TRUE(std::isnan(r.ci95[3][0]));
  EXPECT_FALSE(r.at_bound[0]);
}

TEST(OutputError, ExcitationWithoutTurningLeavesTheOmegaParametersUnidentifiable) {
  ExcitationConfig c = Experiment(kPaperB);
  c.duration = 20;
  c.omega_ref.type = SignalType::kConstant;
  c.omega_ref.offset = 0.0;  // omega stays exactly 0: B2, B5, B6 and B3 (omega^2) have no effect
  const IdentificationResult r = IdentifyPlatform({GenerateExcitation(c).log}, IdentificationOptions());
  EXPECT_EQ(r.not_identifiable, (std::vector<std::string>{"B2", "B3", "B5", "B6"}));
  for (int i : {1, 2, 4, 5}) {
    EXPECT_FALSE(r.identifiable[i]);
    EXPECT_TRUE(std::isnan(r.std_error[i]));
    EXPECT_TRUE(std::isnan(r.ci95[i][0]) && std::isnan(r.ci95[i][1]));
    EXPECT_TRUE(std::isnan(r.correlation[i][0]));
  }
  for (int i : {0, 3}) {
    EXPECT_TRUE(r.identifiable[i]);
    EXPECT_LT(RelativeError(r.B[i], kPaperB[i]), 1e-6);
    EXPECT_TRUE(std::isfinite(r.std_error[i]));
  }
  EXPECT_TRUE(std::isinf(r.condition_number) || r.condition_number > 1e8);
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || n.find("not identifiable from these logs: B2, B3, B5, B6") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(OutputError, FewerSamplesThanParametersIsBadInput) {
  PlatformLog log = GenerateExcitation(Experiment(kPaperB)).log;
  for (auto* v : {&log.t, &log.command.t, &log.command.u_ref, &log.command.omega_ref, &log.u, &log.omega}) v->resize(10);
  IdentificationOptions o;  // 70 % of 10 samples = 7 < 8 free parameters
  try {
    IdentifyPlatform({log}, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fewer samples than parameters: the estimation data have 7 samples"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("for 8 free parameters"), std::string::npos) << e.what();
  }
  o.validation_fraction = 0.0;  // 10 >= 8: runs
  EXPECT_NO_THROW(IdentifyPlatform({log}, o));
}

TEST(OutputError, CeresFailureCarriesCeresMessage) {
  const PlatformLog log = GenerateExcitation(Experiment(kPaperB)).log;
  IdentificationOptions o;
  o.initial_from_equation_error = false;
  o.initial = {0.26, 0.25, 1e200, 1.0, 0.0, 1.0};  // the simulation overflows at once
  try {
    IdentifyPlatform({log}, o);
    FAIL();
  } catch (const IdentificationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Ceres failed in output error"), std::string::npos) << what;
    EXPECT_NE(what.find("FAILURE"), std::string::npos) << what;
    EXPECT_NE(what.find("evaluation failed"), std::string::npos) << what;
  }
}

TEST(OutputError, OptionsAreValidated) {
  const PlatformLog log = GenerateExcitation(Experiment(kPaperB)).log;
  IdentificationOptions o;
  o.validation_fraction = 1.0;
  EXPECT_THROW(IdentifyPlatform({log}, o), std::invalid_argument);
  o = IdentificationOptions();
  o.initial_from_equation_error = false;
  o.initial[3] = -1.0;  // below B4's default bound
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("initial B4 = -1 is outside its bounds"), std::string::npos) << error;
  EXPECT_THROW(IdentifyPlatform({}, IdentificationOptions()), std::invalid_argument);
}

TEST(FitPercent, IsOneHundredTimesOneMinusTheRelativeErrorNorm) {
  EXPECT_DOUBLE_EQ(FitPercent({1, 2, 3}, {1, 2, 3}), 100.0);
  EXPECT_DOUBLE_EQ(FitPercent({1, 2, 3}, {2, 2, 2}), 0.0);  // the mean predicts 0 %
  EXPECT_NEAR(FitPercent({0, 2}, {0.5, 1.5}), 100.0 * (1.0 - std::sqrt(0.5 / 2.0)), 1e-12);
}

}  // namespace
}  // namespace cleggtune
