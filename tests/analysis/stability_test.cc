// The local stability analysis against cases with a known answer (issue 5).
#include "cleggtune/analysis/stability.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "cleggtune/sim/closed_loop.h"

namespace cleggtune {
namespace {

Scenario Kinematic(double Ts = 0.01) {
  Scenario s;
  s.plant.platform = PlatformMode::kKinematic;
  s.simulation.sample_time = Ts;
  return s;
}

ControllerConfig Smc(double lambda1, double k_d, double delta = 0.8) {
  ControllerConfig c;
  c.name = "SMC";
  c.type = "smc";
  c.lambda1 = lambda1;
  c.k_d = k_d;
  c.delta = delta;
  return c;
}

ControllerConfig Clegg(double lambda1, double k_d, double delta, double k_cl) {
  ControllerConfig c = Smc(lambda1, k_d, delta);
  c.name = "SMC+Clegg";
  c.type = "smc_clegg";
  c.k_cl = k_cl;
  return c;
}

int CountNear(const std::vector<std::complex<double>>& z, std::complex<double> target, double tol) {
  return static_cast<int>(std::count_if(z.begin(), z.end(), [&](auto v) { return std::abs(v - target) < tol; }));
}

// Finite differences through an ERK step at rtol 1e-12 with a Richardson
// step: the map is reproduced to ~1e-9, eigenvalues of simple modes likewise.
constexpr double kEigTol = 1e-7;

TEST(LocalStability, KinematicWithoutSwitchingGainHasTaskEigenvaluesOneMinusLambdaTs) {
  for (const double Ts : {0.01, 0.02}) {
    for (const double lambda1 : {10.0, 28.0}) {
      SCOPED_TRACE("Ts = " + std::to_string(Ts) + ", lambda1 = " + std::to_string(lambda1));
      const StabilityResult r = AnalyseLocalStability(Kinematic(Ts), Smc(lambda1, 0.0), ResetMode::kFlow);
      const double task = 1.0 - lambda1 * Ts;
      ASSERT_EQ(r.eigenvalues.size(), static_cast<std::size_t>(kMapSize));
      EXPECT_EQ(CountNear(r.eigenvalues, task, kEigTol), 3);  // the three task-space directions
      // 3 redundant (null-space) plant directions + 6 integrals the law does
      // not use (kD = 0: neither I_all nor I_reset reaches U) sit at z = 1 ...
      EXPECT_EQ(CountNear(r.eigenvalues, 1.0, kEigTol), 9);
      EXPECT_EQ(r.neutral_count, 9);
      EXPECT_EQ(r.neutral_plant_directions, 3);
      EXPECT_EQ(r.neutral_integral_directions, 6);
      EXPECT_TRUE(r.neutral_semisimple);
      // ... and u, omega are overwritten by the command (z = 0).
      EXPECT_EQ(CountNear(r.eigenvalues, 0.0, kEigTol), 2);
      // Marginal, not unstable: nothing outside the unit circle, z = 1 semisimple.
      EXPECT_EQ(r.verdict, StabilityVerdict::kMarginal);
      EXPECT_TRUE(r.decays_except_neutral);
      EXPECT_NEAR(r.spectral_radius, 1.0, kEigTol);
      EXPECT_NEAR(r.radius_excluding_neutral, std::abs(task), kEigTol);
      EXPECT_NEAR(r.dominant.eigenvalue.real(), task, kEigTol);
    }
  }
}

TEST(LocalStability, KinematicBeyondLambdaTsTwoIsUnstableAtNyquist) {
  // 1 - lambda1 Ts = -1.5: the sampled loop overshoots and grows.
  const StabilityResult r = AnalyseLocalStability(Kinematic(0.01), Smc(250.0, 0.0), ResetMode::kFlow);
  EXPECT_EQ(r.verdict, StabilityVerdict::kUnstable);
  EXPECT_FALSE(r.decays_except_neutral);
  EXPECT_NEAR(r.dominant.eigenvalue.real(), -1.5, kEigTol);
  EXPECT_NEAR(r.dominant.frequency_hz, 50.0, 1e-6);  // 1 / (2 Ts)
  EXPECT_NEAR(r.dominant.growth_per_s, std::log(1.5) / 0.01, 1e-4);
}

// Per axis, with the boundary layer linearised (kD s / (||s|| + delta) ~ kD s / delta):
//   e' = e - Ts ((lambda1 + kD/delta) e + (kD/delta) lambda1 c w),  w' = w + Ts e,
// c = 1 between resets and c = 1 - K_Cl with I_reset held at 0.
std::pair<double, double> AxisEigenvalues(double lambda1, double k_d, double delta, double c, double Ts) {
  const double g = k_d / delta;
  const double a = 1.0 - Ts * (lambda1 + g);
  const double b = -Ts * g * lambda1 * c;
  const double trace = a + 1.0, det = a - b * Ts;
  const double disc = trace * trace / 4.0 - det;
  EXPECT_GE(disc, 0.0);
  return {trace / 2.0 + std::sqrt(disc), trace / 2.0 - std::sqrt(disc)};
}

TEST(LocalStability, KinematicWithSwitchingGainMatchesTheLinearisedBoundaryLayer) {
  const double Ts = 0.01;
  {
    const StabilityResult r = AnalyseLocalStability(Kinematic(Ts), Smc(28, 11.5, 0.8), ResetMode::kFlow);
    const auto [z1, z2] = AxisEigenvalues(28, 11.5, 0.8, 1.0, Ts);  // 0.85625, 0.72
    EXPECT_EQ(CountNear(r.eigenvalues, z1, 1e-6), 3);
    EXPECT_EQ(CountNear(r.eigenvalues, z2, 1e-6), 3);
    EXPECT_NEAR(r.radius_excluding_neutral, z1, 1e-6);
    // I_reset is not used by SMC: 3 plant + 3 integral neutral directions.
    EXPECT_EQ(r.neutral_plant_directions, 3);
    EXPECT_EQ(r.neutral_integral_directions, 3);
  }
  {
    // SMC+Clegg between resets: the same modes; I_reset - I_all is neutral.
    const StabilityResult r =
        AnalyseLocalStability(Kinematic(Ts), Clegg(28, 11.5, 0.8, 0.5), ResetMode::kFlow);
    const auto [z1, z2] = AxisEigenvalues(28, 11.5, 0.8, 1.0, Ts);
    EXPECT_EQ(CountNear(r.eigenvalues, z1, 1e-6), 3);
    EXPECT_EQ(CountNear(r.eigenvalues, z2, 1e-6), 3);
    EXPECT_EQ(r.neutral_integral_directions, 3);
    EXPECT_EQ(r.verdict, StabilityVerdict::kMarginal);
  }
  {
    // Reset at every sample: only (1 - K_Cl) of the integral action is left.
    const StabilityResult r =
        AnalyseLocalStability(Kinematic(Ts), Clegg(28, 11.5, 0.8, 0.5), ResetMode::kResetEverySample);
    const auto [z1, z2] = AxisEigenvalues(28, 11.5, 0.8, 0.5, Ts);  // 0.9455, 0.6308
    EXPECT_EQ(CountNear(r.eigenvalues, z1, 1e-6), 3);
    EXPECT_EQ(CountNear(r.eigenvalues, z2, 1e-6), 3);
    EXPECT_EQ(r.neutral_count, 3);  // the redundancy only; I_reset is 0 (z = 0)
    EXPECT_EQ(r.neutral_integral_directions, 0);
  }
}

TEST(LocalStability, OneStepMapIsTheRealSmcCleggStep) {
  // The map folds the memory into an SMC-law run; at rest (no reset can
  // change a zero integral) the real SMC+Clegg controller must give the same
  // next plant state for perturbed plant states and I_all.
  Scenario s;  // dynamic platform
  s.disturbances.clear();
  s.simulation.integrator = StabilityOptions{}.integrator;
  const ControllerConfig clegg = Clegg(28, 11.5, 0.8, 0.5);
  MapVector x = MapVector::Zero();
  x.head<kStateSize>() = s.initial_state;
  x[kX] += 1e-3;
  x[kTheta2] -= 2e-3;
  x[kU] += 0.01;
  x[kStateSize + 1] = 1e-3;  // I_all_y
  const MapVector y = OneStepMap(s, clegg, ResetMode::kFlow, x, s.simulation.integrator);

  const ClosedLoop loop(s);
  RunOptions options;
  options.hold_reference = true;
  ClosedLoopRun run(loop, clegg, options);
  run.state() = x.head<kStateSize>();
  TaskVector* integral = run.controller().SurfaceIntegral(run.controller_state());
  ASSERT_NE(integral, nullptr);
  *integral = x.segment<kTaskSize>(kStateSize);
  ASSERT_TRUE(run.Step());
  for (int i = 0; i < kStateSize; ++i) EXPECT_NEAR(y[i], run.state()[i], 1e-13) << i;
  // I_all_{k+1} = I_all_k + Ts e_k, as the controller keeps it.
  for (int i = 0; i < kTaskSize; ++i)
    EXPECT_NEAR(y[kStateSize + i], (*integral)[i], 1e-15) << i;
}

TEST(LocalStability, PaperGainsOnTheDynamicPlatformGrowAsAnOscillation) {
  // The dynamic platform's first-order velocity lag (B1/B4 ~ 0.26 s) cannot
  // follow lambda1 = 28: a complex pair outside the unit circle.
  Scenario s;
  const StabilityResult r = AnalyseLocalStability(s, Smc(28, 11.5, 0.8), ResetMode::kFlow);
  EXPECT_EQ(r.verdict, StabilityVerdict::kUnstable);
  EXPECT_GT(r.radius_excluding_neutral, 1.01);
  EXPECT_GT(std::abs(r.dominant.eigenvalue.imag()), 0.05);
  EXPECT_GT(r.dominant.frequency_hz, 1.0);
  EXPECT_LT(r.dominant.frequency_hz, 4.0);
  // The check-value gains of SPEC §4 settle on the same platform.
  const StabilityResult ok = AnalyseLocalStability(s, Smc(10, 1, 0.2), ResetMode::kFlow);
  EXPECT_TRUE(ok.decays_except_neutral);
  EXPECT_EQ(ok.verdict, StabilityVerdict::kMarginal);
}

TEST(LocalStability, MapMarksTheBoundaryAndIsThreadIndependent) {
  GridAxis lambda1{100.0, 300.0, 3, false};  // lambda1 Ts = 1, 2, 3 on the kinematic platform
  GridAxis k_d{0.0, 0.0, 1, false};
  const StabilityMap one =
      ComputeStabilityMap(Kinematic(0.01), Smc(1, 0), ResetMode::kFlow, lambda1, k_d, {}, 1);
  const StabilityMap two =
      ComputeStabilityMap(Kinematic(0.01), Smc(1, 0), ResetMode::kFlow, lambda1, k_d, {}, 2);
  ASSERT_EQ(one.radius.size(), 3u);
  ASSERT_EQ(one.radius.rows(), 3u);
  ASSERT_EQ(one.radius.cols(), 1u);
  EXPECT_EQ(one.lambda1(), (std::vector<double>{100.0, 200.0, 300.0}));
  EXPECT_EQ(one.k_d(), (std::vector<double>{0.0}));
  EXPECT_NEAR(one.radius.At(0, 0), 0.0, 1e-5);  // 1 - 1 (a repeated z = 0: less accurate)
  EXPECT_NEAR(one.radius.At(1, 0), 1.0, kEigTol);  // 1 - 2 = -1: on the circle
  EXPECT_NEAR(one.radius.At(2, 0), 2.0, kEigTol);  // 1 - 3 = -2
  EXPECT_EQ(one.verdict.At(2, 0), StabilityVerdict::kUnstable);
  EXPECT_EQ(one.radius, two.radius);
  EXPECT_EQ(one.verdict, two.verdict);
}

TEST(StabilityMap, StableShareCountsTheCellsStrictlyInsideTheUnitCircle) {
  StabilityMap map;
  EXPECT_EQ(map.StableShare(), 0.0);  // an empty grid
  map.radius = Grid2D<double>({1.0, 2.0}, {0.1, 0.2, 0.3}, 0.0);
  map.radius.At(0, 0) = 0.5;
  map.radius.At(0, 1) = 1.0;  // on the circle: not decaying
  map.radius.At(0, 2) = 1.5;
  map.radius.At(1, 0) = 0.999;
  map.radius.At(1, 1) = 2.0;
  map.radius.At(1, 2) = 1.0000001;
  EXPECT_DOUBLE_EQ(map.StableShare(), 2.0 / 6.0);
  EXPECT_EQ(map.lambda1(), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(map.k_d(), (std::vector<double>{0.1, 0.2, 0.3}));
}

TEST(LocalStability, MapOnASharedTaskListEqualsTheMapComputedAlone) {
  const GridAxis lambda1{5.0, 50.0, 2, true};
  const GridAxis k_d{0.5, 2.0, 2, true};
  const Scenario s = Kinematic(0.01);
  const ControllerConfig c = Clegg(1, 1, 0.5, 0.5);
  const StabilityMap alone = ComputeStabilityMap(s, c, ResetMode::kResetEverySample, lambda1, k_d, {}, 2);
  // The same map added to a list after other work, each cell one job.
  TaskList tasks;
  StabilityResult other;
  tasks.Add("other", [&] { other = AnalyseLocalStability(s, c, ResetMode::kFlow); });
  StabilityMap shared;
  AddStabilityMap(s, c, ResetMode::kResetEverySample, lambda1, k_d, {}, &shared, &tasks);
  EXPECT_EQ(tasks.size(), 5u);
  EXPECT_EQ(tasks.Count("stability map"), 4u);
  tasks.Run(2);
  EXPECT_EQ(shared.radius, alone.radius);
  EXPECT_EQ(shared.verdict, alone.verdict);
  EXPECT_EQ(shared.delta, 0.5);
  EXPECT_EQ(shared.k_cl, 0.5);
  EXPECT_EQ(shared.mode, ResetMode::kResetEverySample);
  // Cell (i, j) is the gain pair (lambda1_i, kD_j).
  ControllerConfig at = c;
  at.lambda1 = 50.0;
  at.k_d = 0.5;
  EXPECT_EQ(shared.radius.At(1, 0),
            AnalyseLocalStability(s, at, ResetMode::kResetEverySample).radius_excluding_neutral);
}

TEST(LocalStability, RejectsBadOptions) {
  StabilityOptions o;
  o.epsilon = 0.5;
  EXPECT_THROW(LineariseOneStepMap(Kinematic(), Smc(10, 0), ResetMode::kFlow, o), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
