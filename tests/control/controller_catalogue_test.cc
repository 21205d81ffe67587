// The controller-type catalogue: what each type declares about itself
// (baselines, whether it resets) is consistent with the registry, and each
// type's run state is its own (ControllerMemory) behind the interface.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/sliding_mode.h"

namespace cleggtune {
namespace {

TEST(ControllerCatalogue, BaselinesAreOtherRegisteredTypesThatDoNotLeadBack) {
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    std::set<std::string> seen;
    for (const std::string& b : t.baselines) {
      const ControllerTypeInfo* base = FindControllerType(b);
      ASSERT_NE(base, nullptr) << t.name << "'s baseline " << b << " is not registered";
      EXPECT_NE(b, t.name) << t.name << " is its own baseline";
      EXPECT_TRUE(seen.insert(b).second) << t.name << " lists " << b << " twice";
      // No pair in both directions: a baseline is never judged against its variant.
      for (const std::string& bb : base->baselines) EXPECT_NE(bb, t.name) << t.name << " <-> " << b;
    }
  }
}

TEST(ControllerCatalogue, TheBuiltInTypesDeclareThePapersComparisons) {
  const auto baselines = [](const char* name) { return FindControllerType(name)->baselines; };
  EXPECT_TRUE(baselines("smc").empty());
  EXPECT_EQ(baselines("smc_clegg"), (std::vector<std::string>{"smc"}));
  EXPECT_EQ(baselines("smc_reset"), (std::vector<std::string>{"smc", "smc_clegg"}));
  EXPECT_EQ(baselines("sta"), (std::vector<std::string>{"smc"}));
  EXPECT_EQ(baselines("sta_reset"), (std::vector<std::string>{"sta"}));
}

// A type resets exactly when it has a reset proportion to weigh its reset
// element with; an unknown name does not reset.
TEST(ControllerCatalogue, ResetTypesAreTheTypesWithAResetProportion) {
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    EXPECT_EQ(t.resets, t.FindKey("K_Cl") != nullptr) << t.name;
    EXPECT_EQ(IsResetType(t.name), t.resets) << t.name;
  }
  EXPECT_FALSE(IsResetType("no_such_type"));
  EXPECT_FALSE(IsResetType(""));
}

// The run state is the type's memory: independent per run, reachable only
// through the controller (the loop counts damped samples and logs dbar from
// the output), and the stability analysis's integral is the memory's I_all.
TEST(ControllerCatalogue, EachRunHasItsOwnMemoryBehindTheInterface) {
  for (const ControllerTypeInfo& t : ControllerTypes()) {
    ControllerConfig c;
    c.name = t.name;
    c.type = t.name;
    const auto law = MakeController(c, 0.01);
    ControllerState a = law->MakeState(), b = law->MakeState();
    TaskJacobian J = TaskJacobian::Zero();
    J.leftCols<3>().setIdentity();
    const TaskVector e(0.1, -0.2, 0.05);
    law->Step(a, e, TaskVector::Zero(), J);
    const ControlOutput out = law->Step(a, 2.0 * e, TaskVector::Zero(), J);
    TaskVector* Ia = law->SurfaceIntegral(a);
    TaskVector* Ib = law->SurfaceIntegral(b);
    ASSERT_NE(Ia, nullptr) << t.name;
    ASSERT_NE(Ib, nullptr) << t.name;
    EXPECT_NE(Ia, Ib) << t.name;
    // I_all = Ts (e + 2 e) after two samples; the other run is untouched.
    for (int i = 0; i < kTaskSize; ++i) EXPECT_DOUBLE_EQ((*Ia)[i], 0.01 * 3.0 * e[i]) << t.name;
    EXPECT_TRUE(Ib->isZero()) << t.name;
    EXPECT_EQ(out.dbar, a.memory<SlidingModeMemory>().reset.dbar) << t.name;
    EXPECT_FALSE(out.damped) << t.name;
  }
}

}  // namespace
}  // namespace cleggtune
