// The stages of IdentifyPlatform one by one (ident/identification_stages.h),
// on hand-made inputs with answers worked out by hand, and composed: the
// stages run in turn give IdentifyPlatform's result bit for bit.
#include "ident/identification_stages.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cleggtune/ident/excitation.h"
#include "test_util/expect_contains.h"

namespace cleggtune::internal {
namespace {

// t = 0, 1, ..., n - 1 s; inputs and outputs that vary (CheckLog only needs
// finite values and increasing stamps).
PlatformLog Ramp(int n, std::string source = "ramp") {
  std::vector<double> t, a, b, c, d;
  for (int k = 0; k < n; ++k) {
    t.push_back(k);
    a.push_back(0.1 * k);
    b.push_back(-0.1 * k);
    c.push_back(0.05 * k);
    d.push_back(0.02 * k);
  }
  return SingleRateLog(t, a, b, c, d, std::move(source));
}

TEST(PrepareData, SplitsEachLogAtItsLastValidationFraction) {
  IdentificationOptions o;
  o.validation_fraction = 0.3;
  const IdentificationData d = PrepareData({Ramp(10), Ramp(21, "long")}, o);
  ASSERT_EQ(d.logs.size(), 2u);
  // Log 0: the split is at 0.7 x 9 = 6.3 s, so samples 0..6 estimate.
  EXPECT_DOUBLE_EQ(d.logs[0].split_time, 6.3);
  EXPECT_EQ(d.logs[0].estimation_samples, 7u);
  EXPECT_EQ(d.logs[0].samples, 10u);
  // Log 1: 0.7 x 20 = 14 s; the sample at 14 s is the first validation one.
  EXPECT_DOUBLE_EQ(d.logs[1].split_time, 14.0);
  EXPECT_EQ(d.logs[1].estimation_samples, 14u);
  EXPECT_EQ(d.logs[1].source, "long");
  EXPECT_EQ(d.estimation_samples, 21u);
  EXPECT_EQ(d.free_b, 6);
  EXPECT_EQ(d.free_parameters, 6u + 2u * 2u);  // B and [u0, omega0] per log

  o.fixed[2] = o.fixed[4] = true;
  o.estimate_initial_state = false;
  const IdentificationData f = PrepareData({Ramp(10)}, o);
  EXPECT_EQ(f.free_b, 4);
  EXPECT_EQ(f.free_parameters, 4u);
  o.validation_fraction = 0.0;
  EXPECT_EQ(PrepareData({Ramp(10)}, o).logs[0].estimation_samples, 10u);
}

TEST(PrepareData, RefusesWhatCannotBeFitted) {
  IdentificationOptions o;
  o.validation_fraction = 0.9;  // split at 0.9 s of a 9 s log: 1 sample left
  try {
    PrepareData({Ramp(10)}, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "log 0 (ramp): validation_fraction 0.9 leaves 1 sample(s) for estimation");
  }
  o = IdentificationOptions();
  try {
    PrepareData({Ramp(5)}, o);  // split at 2.8 s: 3 estimation samples for 8 free parameters
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "the estimation data have 3 samples (1 log(s), after the validation split) for 8 free "
                              "parameters (6 of B, 2 initial states per log)");
  }
  o.fixed.fill(true);
  o.fixed_value = {0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768};
  o.estimate_initial_state = false;
  try {
    PrepareData({Ramp(10)}, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_CONTAINS(e.what(), "nothing to estimate");
  }
  EXPECT_THROW(PrepareData({}, IdentificationOptions()), std::invalid_argument);
}

ExcitationConfig Short() {
  ExcitationConfig c;
  c.duration = 10;
  return c;
}

TEST(EquationErrorStart, FixedValuesAndBoundsShapeTheStart) {
  const std::vector<PlatformLog> logs = {GenerateExcitation(Short()).log};
  IdentificationOptions o;
  o.upper[0] = 0.1;  // below the true B1 = 0.2604
  o.fixed[4] = true;
  o.fixed_value[4] = 0.00263;  // the truth
  const StartingPoint s = EquationErrorStart(logs, PrepareData(logs, o), o);
  EXPECT_TRUE(s.from_equation_error);
  EXPECT_EQ(s.B[0], 0.1);
  EXPECT_EQ(s.B[4], 0.00263);
  EXPECT_EQ(s.equation_error.B[4], 0.00263);  // held in the equation-error fit too
  // Noise-free data: the equation-error estimate is close to the truth.
  EXPECT_NEAR(s.equation_error.B[3], 0.9965, 0.01 * 0.9965);
  EXPECT_EQ(s.B[3], s.equation_error.B[3]);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_CONTAINS(s.notes[0], "the equation-error start of B1 = ");
  EXPECT_CONTAINS(s.notes[0], " is outside its bounds; starting at 0.1");

  o.initial_from_equation_error = false;
  o.upper[0] = 1e300;
  o.initial = {0.3, 0.3, 0, 1, 0, 1};
  const StartingPoint given = EquationErrorStart(logs, PrepareData(logs, o), o);
  EXPECT_FALSE(given.from_equation_error);
  EXPECT_EQ(given.B, (std::array<double, 6>{0.3, 0.3, 0, 1, 0.00263, 1}));
  EXPECT_TRUE(given.notes.empty());
}

// A fit whose Jacobian has orthogonal columns, B5's zero.
OutputErrorFit HandMadeFit() {
  OutputErrorFit fit;
  OutputErrorSolution& s = fit.solution;
  s.B = {0.3, 0.2, -0.01, 1e-6, 0.02, 1.1};
  s.free_B = {0, 1, 2, 3, 4, 5};
  s.jacobian = Eigen::MatrixXd::Zero(10, 6);
  for (int c = 0; c < 6; ++c) s.jacobian(c, c) = c == 4 ? 0.0 : c + 1.0;
  s.covariance_ok = true;
  s.covariance = Eigen::Matrix<double, 6, 6>::Identity();
  s.covariance(0, 0) = 4;
  s.covariance(1, 1) = 9;
  s.covariance(0, 1) = s.covariance(1, 0) = 3;
  s.residual_variance = 2;
  return fit;
}

TEST(AnalyseUncertainty, ClosedFormOnAnOrthogonalJacobian) {
  IdentificationOptions o;
  o.estimate_initial_state = false;  // the Jacobian has B's 6 columns only
  const Uncertainty u = AnalyseUncertainty(HandMadeFit(), o);
  EXPECT_EQ(u.residuals, 10u);
  EXPECT_EQ(u.free_parameters, 6u);
  // Unit-norm orthogonal columns and one zero column: singular values 1 (x5) and 0.
  ASSERT_EQ(u.singular_values.size(), 6u);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(u.singular_values[j], 1.0, 1e-12);
  EXPECT_EQ(u.singular_values[5], 0.0);
  EXPECT_EQ(u.condition_number, std::numeric_limits<double>::infinity());
  EXPECT_EQ(u.identifiable, (std::array<bool, 6>{true, true, true, true, false, true}));
  EXPECT_EQ(u.not_identifiable, std::vector<std::string>{"B5"});
  // std = sqrt(s^2 C_ii); the interval is B +- 1.959964 std.
  EXPECT_DOUBLE_EQ(u.std_error[0], std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(u.std_error[1], std::sqrt(18.0));
  EXPECT_DOUBLE_EQ(u.ci95[0][0], 0.3 - 1.959963984540054 * std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(u.ci95[0][1], 0.3 + 1.959963984540054 * std::sqrt(8.0));
  EXPECT_TRUE(std::isnan(u.std_error[4]));
  EXPECT_TRUE(std::isnan(u.ci95[4][0]));
  EXPECT_DOUBLE_EQ(u.correlation[0][1], 0.5);  // 3 / sqrt(4 x 9)
  EXPECT_DOUBLE_EQ(u.correlation[1][1], 1.0);
  EXPECT_TRUE(std::isnan(u.correlation[0][4]));
  // B4 = 1e-6 sits on its default lower bound: no interval.
  EXPECT_TRUE(u.at_bound[3]);
  EXPECT_FALSE(u.at_bound[0]);
  EXPECT_TRUE(std::isnan(u.ci95[3][0]));
  EXPECT_DOUBLE_EQ(u.std_error[3], std::sqrt(2.0));
  ASSERT_EQ(u.notes.size(), 2u);
  EXPECT_EQ(u.notes[0], "B4 ended at its bound 1e-06; its interval is not meaningful");
  EXPECT_CONTAINS(u.notes[1], "not identifiable from these logs: B5 (condition number of the scaled Jacobian inf, "
                              "limit 1e+08)");

  // A fixed parameter is known exactly.
  o.fixed[0] = true;
  const Uncertainty f = AnalyseUncertainty(HandMadeFit(), o);
  EXPECT_TRUE(f.identifiable[0]);
  EXPECT_EQ(f.std_error[0], 0.0);
  EXPECT_EQ(f.ci95[0], (std::array<double, 2>{0.3, 0.3}));
  EXPECT_TRUE(std::isnan(f.correlation[0][1]));
}

TEST(Accept, FitAndIdentifiabilityDecide) {
  IdentificationOptions o;
  o.min_fit_percent = 50;
  EXPECT_TRUE(Accept(50, 99, true, 3, 6, o).usable);  // 3 of 6 is not more than half
  const Acceptance low = Accept(40, 80, true, 0, 6, o);
  EXPECT_FALSE(low.usable);
  EXPECT_EQ(low.reasons, std::vector<std::string>{"the validation fit of u is 40 %, below min_fit_percent = 50 %"});
  const Acceptance flat = Accept(90, std::numeric_limits<double>::quiet_NaN(), false, 4, 6, o);
  ASSERT_EQ(flat.reasons.size(), 2u);
  EXPECT_EQ(flat.reasons[0],
            "the estimation fit of omega is undefined (constant data), below min_fit_percent = 50 %");
  EXPECT_EQ(flat.reasons[1], "4 of the 6 free parameters are not identifiable");
  EXPECT_TRUE(Accept(90, 90, true, 0, 0, o).usable);  // nothing free: identifiability does not apply
}

TEST(IdentificationStages, ComposedTheyAreIdentifyPlatform) {
  ExcitationConfig c = Short();
  c.u_noise_std = c.omega_noise_std = 0.01;
  c.relative_noise = true;
  const std::vector<PlatformLog> logs = {GenerateExcitation(c).log};
  IdentificationOptions o;
  o.loss = LossType::kHuber;
  o.estimate_input_delay = false;  // the stages of a fit at a given delay (input_delay_test.cc: estimated)
  const IdentificationResult whole = IdentifyPlatform(logs, o);

  const IdentificationData data = PrepareData(logs, o);
  const StartingPoint start = EquationErrorStart(logs, data, o);
  const OutputErrorFit fit = FitOutputError(logs, data, start.B, o);
  const Uncertainty u = AnalyseUncertainty(fit, o);
  const ValidationFit v = ValidateFit(logs, data, fit.solution.B, fit.solution.x0, o);
  const ResidualAnalysis r = AnalyseFitResiduals(logs, v.logs, o);
  const Acceptance a = Accept(v.fit_u, v.fit_omega, v.fit_on_validation, u.not_identifiable.size(), data.free_b, o);

  EXPECT_EQ(start.B, whole.start);
  EXPECT_EQ(fit.solution.B, whole.B);
  EXPECT_EQ(fit.passes, whole.passes);
  EXPECT_GT(fit.passes, 1);  // automatic weights and loss scale re-estimate
  EXPECT_EQ(fit.iterations, whole.iterations);
  EXPECT_EQ(fit.weights, whole.weights);
  EXPECT_EQ(fit.loss_scale, whole.loss_scale);
  EXPECT_EQ(fit.noise_sigma, whole.noise_sigma);
  EXPECT_EQ(u.std_error, whole.std_error);
  EXPECT_EQ(u.singular_values, whole.singular_values);
  EXPECT_EQ(v.fit_u, whole.fit_u);
  EXPECT_EQ(v.fit_omega, whole.fit_omega);
  EXPECT_EQ(v.logs[0].u_sim, whole.logs[0].u_sim);
  EXPECT_EQ(r.autocorrelation[0].r, whole.residual_analysis.autocorrelation[0].r);
  EXPECT_EQ(a.usable, whole.usable);
  EXPECT_TRUE(whole.usable);
  // The identified B is the truth within 4 standard errors.
  for (int i = 0; i < 6; ++i) EXPECT_LE(std::abs(whole.B[i] - c.B[i]), 4 * whole.std_error[i]) << "B" << i + 1;
}

}  // namespace
}  // namespace cleggtune::internal
