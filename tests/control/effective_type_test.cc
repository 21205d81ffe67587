// EffectiveControllerOf: a gain whose term the solver cannot resolve over
// the run (bounds of control/effective_type.h) makes the config the simpler
// law; just above each bound it does not.
#include "cleggtune/control/effective_type.h"

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

constexpr double kT = 40.0, kRtol = 1e-8;

ControllerConfig Of(const std::string& type) {
  ControllerConfig c;
  c.type = type;
  c.lambda1 = 20.0;
  return c;
}

TEST(EffectiveController, ResetProportionBelowTheBoundIsTheLawWithoutTheReset) {
  // 2 lambda1 K_Cl T <= rtol  <=>  K_Cl <= 1e-8 / 1600 = 6.25e-12.
  for (const char* type : {"smc_clegg", "smc_reset", "sta_reset"}) {
    ControllerConfig c = Of(type);
    if (c.HasKey("pole")) c.pole = 1.0;  // a FORE: not the Clegg integrator either way
    c.k_cl = 6.2e-12;
    const EffectiveController e = EffectiveControllerOf(c, kT, kRtol);
    EXPECT_EQ(e.type, std::string(type) == "sta_reset" ? "sta" : "smc") << type;
    ASSERT_EQ(e.gains.size(), 1u) << type;
    EXPECT_EQ(e.gains[0].key, "K_Cl");
    EXPECT_EQ(e.gains[0].acts_as, 0.0);
    c.k_cl = 6.3e-12;
    EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c)) << type;
  }
  ControllerConfig c = Of("smc_clegg");
  c.k_cl = 3.5e-19;
  EXPECT_EQ(EffectiveControllerOf(c, kT, kRtol).Text(c),
            "effectively smc: K_Cl 3.5e-19 acts as 0 (2 lambda1 K_Cl T = 5.6e-16 <= rtol 1e-08, T = 40 s)");
  c.k_cl = 0.0;  // exactly: SMC's surface
  EXPECT_EQ(EffectiveControllerOf(c, kT, kRtol).type, "smc");
}

TEST(EffectiveController, APoleBelowTheBoundIsTheCleggIntegrator) {
  ControllerConfig c = Of("smc_reset");
  c.k_cl = 0.5;
  c.gamma = 0.0;
  c.pole = 2.4e-10;  // pole T = 9.6e-9 <= 1e-8
  EffectiveController e = EffectiveControllerOf(c, kT, kRtol);
  EXPECT_EQ(e.type, "smc_clegg");
  ASSERT_EQ(e.gains.size(), 1u);
  EXPECT_EQ(e.gains[0].key, "pole");
  c.pole = 2.6e-10;
  EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c));
  // On super-twisting's reset surface there is no simpler type: the gain is named.
  ControllerConfig s = Of("sta_reset");
  s.k_cl = 0.5;
  s.pole = 1e-12;
  e = EffectiveControllerOf(s, kT, kRtol);
  EXPECT_EQ(e.type, "sta_reset");
  EXPECT_EQ(e.Text(s).rfind("effectively sta_reset with pole 1e-12 acts as 0", 0), 0u) << e.Text(s);
}

TEST(EffectiveController, AResetFactorOfOneNeverResetsAndWithAZeroPoleIsSmc) {
  ControllerConfig c = Of("smc_reset");
  c.k_cl = 0.5;
  c.pole = 0.0;
  c.gamma = 1.0 - 5e-9;
  EXPECT_EQ(EffectiveControllerOf(c, kT, kRtol).type, "smc");
  c.gamma = 1.0;
  EXPECT_EQ(EffectiveControllerOf(c, kT, kRtol).type, "smc");
  c.pole = 1.0;  // a FORE that never resets: no simpler registered type
  const EffectiveController e = EffectiveControllerOf(c, kT, kRtol);
  EXPECT_EQ(e.type, "smc_reset");
  c.gamma = 0.9;
  EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c));
}

TEST(EffectiveController, ASuperTwistingRateBelowTheBoundActsAsZero) {
  ControllerConfig c = Of("sta");
  c.k1 = 1.0;
  c.delta = 0.25;  // k1 sqrt(delta) = 0.5: k2 T <= 5e-9  <=>  k2 <= 1.25e-10
  c.k2 = 1.2e-10;
  EffectiveController e = EffectiveControllerOf(c, kT, kRtol);
  EXPECT_EQ(e.type, "sta");
  ASSERT_EQ(e.gains.size(), 1u);
  EXPECT_EQ(e.gains[0].key, "k2");
  c.k2 = 1.3e-10;
  EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c));
}

TEST(EffectiveController, PlainGainsAreWhatTheySay) {
  ControllerConfig c = Of("smc");
  EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c));
  EXPECT_EQ(EffectiveControllerOf(c, kT, kRtol).Text(c), "");
  c = Of("smc_clegg");
  c.k_cl = 0.5;
  EXPECT_FALSE(EffectiveControllerOf(c, kT, kRtol).Simpler(c));
}

}  // namespace
}  // namespace cleggtune
