#include <gtest/gtest.h>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/reset_integral.h"

namespace cleggtune {
namespace {

TEST(ResetIntegral, ResetsOnFilteredDerivativeSignChangePerAxis) {
  const double Ts = 0.1;
  const int W = 2;
  ResetIntegral ri(W, Ts);
  // Scripted errors: x rises then falls, y only rises, z falls then rises.
  const std::vector<TaskVector> e = {
      {0.0, 0.0, 0.0}, {1.0, 1.0, -1.0}, {2.0, 2.0, -2.0}, {2.5, 3.0, -2.5},
      {2.0, 4.0, -2.0}, {1.0, 5.0, -1.0}, {0.5, 6.0, 0.0}};
  // Derivatives d_k = (e_k - e_{k-1}) / Ts for x: 10, 10, 5, -5, -10, -5
  // dbar (W = 2) for x:       k=1: 10, k=2: 10, k=3: 7.5, k=4: 0, k=5: -7.5, k=6: -7.5
  // sign (> 0):                      T      T       T        F       F        F
  // => the x reset fires at k = 4 only (dbar_4 = 0 is not > 0).
  // z: d = -10,-10,-5,5,10,10  dbar: -10,-10,-7.5,0,7.5,10 -> (>0): F F F F T T: reset at k = 5.
  // y: all positive: never.
  std::vector<unsigned> fired;
  std::vector<TaskVector> values;
  for (const auto& ek : e) {
    fired.push_back(ri.Step(ek));
    values.push_back(ri.value());
  }
  EXPECT_EQ(fired, (std::vector<unsigned>{0, 0, 0, 0, 1u, 4u, 0}));
  EXPECT_EQ(ri.resets(), 2);
  // Integral of the errors before k, Ts * sum_{j<k} e_j, restarted at resets.
  EXPECT_DOUBLE_EQ(values[3][0], Ts * (0.0 + 1.0 + 2.0));
  EXPECT_DOUBLE_EQ(values[4][0], 0.0);            // reset at k = 4
  EXPECT_DOUBLE_EQ(values[5][0], Ts * 2.0);       // e_4 only
  EXPECT_DOUBLE_EQ(values[6][0], Ts * (2.0 + 1.0));
  EXPECT_DOUBLE_EQ(values[6][1], Ts * (0 + 1 + 2 + 3 + 4 + 5));
  EXPECT_DOUBLE_EQ(values[5][2], 0.0);            // reset at k = 5
  EXPECT_DOUBLE_EQ(values[6][2], Ts * -1.0);
  EXPECT_DOUBLE_EQ(ri.filtered_derivative()[0], -7.5);
}

TEST(ResetIntegral, MovingAverageUsesAvailableSamplesUntilWindowFills) {
  ResetIntegral ri(5, 1.0);
  ri.Step(TaskVector(0, 0, 0));
  ri.Step(TaskVector(2, 0, 0));  // d_1 = 2: dbar = 2
  EXPECT_DOUBLE_EQ(ri.filtered_derivative()[0], 2.0);
  ri.Step(TaskVector(6, 0, 0));  // d_2 = 4: dbar = 3
  EXPECT_DOUBLE_EQ(ri.filtered_derivative()[0], 3.0);
  for (double x : {7.0, 8.0, 9.0, 10.0}) ri.Step(TaskVector(x, 0, 0));
  // last five d: 4, 1, 1, 1, 1 -> 1.6
  EXPECT_DOUBLE_EQ(ri.filtered_derivative()[0], 1.6);
}

TEST(ResetIntegral, NoResetBeforeSampleTwo) {
  ResetIntegral ri(1, 1.0);
  EXPECT_EQ(ri.Step(TaskVector(0, 0, 0)), 0u);
  EXPECT_EQ(ri.Step(TaskVector(-1, 1, -1)), 0u);  // dbar_1 exists but there is no dbar_0
  EXPECT_EQ(ri.Step(TaskVector(0, 0, 0)), 7u);    // all three axes change sign
}

TEST(SlidingModeController, SurfaceWeightsFollowThePapersText) {
  const double Ts = 0.5;
  ControllerConfig cfg;
  cfg.type = "smc_clegg";
  cfg.lambda1 = 2.0;
  cfg.k_cl = 0.25;
  cfg.reset_filter_window = 1;
  const auto ctrl_ptr = MakeController(cfg, Ts);
  const Controller& ctrl = *ctrl_ptr;
  ControllerState st = ctrl.MakeState();
  TaskJacobian J = TaskJacobian::Zero();
  J.leftCols<3>().setIdentity();
  ctrl.Step(st, TaskVector(1, 1, 1), TaskVector::Zero(), J);
  ctrl.Step(st, TaskVector(2, 2, 2), TaskVector::Zero(), J);  // d > 0
  // k = 2: d < 0 -> reset on all axes; I_all = 0.5 (1 + 2) = 1.5, I_reset = 0.
  const ControlOutput out = ctrl.Step(st, TaskVector(1, 1, 1), TaskVector::Zero(), J);
  EXPECT_EQ(out.resets, 3);
  // s = e + lambda1 ((1 - K_Cl) I_all + K_Cl I_reset) = 1 + 2 (0.75 * 1.5) = 3.25
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(out.s[i], 3.25);
  // U_C = J+ (hd_dot + lambda1 e) = 2; U_D = kD s / (||s|| + delta)
  const double ud = 11.5 * 3.25 / (std::sqrt(3.0) * 3.25 + 0.8);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out.U_C[i], 2.0, 1e-12);
    EXPECT_NEAR(out.U_D[i], ud, 1e-12);
    EXPECT_NEAR(out.U[i], 2.0 + ud, 1e-12);
  }
  EXPECT_NEAR(out.U[3], 0.0, 1e-12);
}

}  // namespace
}  // namespace cleggtune
