#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/pseudoinverse.h"
#include "cleggtune/control/sliding_mode.h"
#include "cleggtune/control/sliding_surface.h"

namespace cleggtune {
namespace {

template <typename V>
bool SameBits(const V& a, const V& b) {
  for (int i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

TEST(SlidingSurface, HandComputedSurfaceAndBoundaryLayer) {
  // s = e + lambda1 ((1 - K_Cl) I_all + K_Cl R) = 1 + 2 (0.75 * 1.5 + 0.25 * 0.5) = 3.5 (x);
  // K_Cl = 0 is SMC's e + lambda1 I_all.
  const TaskVector s = SlidingSurface(TaskVector(1, -1, 0), TaskVector(1.5, 0, 2), TaskVector(0.5, 4, -8),
                                      2.0, 0.25);
  EXPECT_EQ(s, TaskVector(3.5, -1 + 2 * 1.0, 2 * (1.5 - 2)));
  EXPECT_EQ(SlidingSurface(TaskVector(1, 2, 3), TaskVector(1, 1, 1), TaskVector(9, 9, 9), 2.0, 0.0),
            TaskVector(3, 4, 5));
  // kD s / (||s|| + delta) with ||(3, 0, 4)|| = 5: 2 (3, 0, 4) / 5.5.
  const TaskVector u = BoundaryLayer(TaskVector(3, 0, 4), 2.0, 0.5);
  EXPECT_DOUBLE_EQ(u[0], 6.0 / 5.5);
  EXPECT_EQ(u[1], 0.0);
  EXPECT_DOUBLE_EQ(u[2], 8.0 / 5.5);
  EXPECT_EQ(BoundaryLayer(TaskVector::Zero(), 2.0, 0.5), TaskVector::Zero());
}

// Routing SMC and SMC+Clegg through the shared helpers leaves their
// arithmetic unchanged: the helpers, fed the controller's own integrals,
// reproduce its s and U_D bit for bit over long random runs.
TEST(SlidingSurface, ReproducesTheSlidingModeControllerBitForBit) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const std::string type : {"smc", "smc_clegg"}) {
    ControllerConfig cfg;
    cfg.type = type;
    cfg.lambda1 = 10;
    cfg.k_d = 1;
    cfg.delta = 0.2;
    cfg.k_cl = 0.5;
    const double Ts = 0.01;
    const auto ctrl_ptr = MakeController(cfg, Ts);
    const Controller& ctrl = *ctrl_ptr;
    ControllerState st = ctrl.MakeState();
    TaskVector walk = TaskVector::Zero();
    long resets = 0;
    for (int k = 0; k < 5000; ++k) {
      for (int i = 0; i < kTaskSize; ++i) walk[i] += 1e-3 * normal(rng);
      TaskJacobian J = TaskJacobian::Random();
      J.leftCols<3>() += TaskJacobian::Identity().leftCols<3>();
      const TaskVector hd_dot(0.1 * normal(rng), 0.1 * normal(rng), 0.0);
      const SlidingModeMemory& memory = st.memory<SlidingModeMemory>();
      const TaskVector integral_all = memory.integral_all;  // I_all_k, before the step
      const ControlOutput out = ctrl.Step(st, walk, hd_dot, J);
      resets += out.resets;
      const TaskVector s = SlidingSurface(walk, integral_all, memory.reset.value, cfg.lambda1,
                                          cfg.EffectiveKcl());
      const Pseudoinverse pinv = ComputePseudoinverse(J, cfg.sigma_min, cfg.damping);
      const Input U_D = pinv.matrix * BoundaryLayer(s, cfg.k_d, cfg.delta);
      ASSERT_TRUE(SameBits(s, out.s)) << type << " k " << k;
      ASSERT_TRUE(SameBits(U_D, out.U_D)) << type << " k " << k;
    }
    if (type == "smc_clegg") {
      EXPECT_GT(resets, 1000);
    }
  }
}

}  // namespace
}  // namespace cleggtune
