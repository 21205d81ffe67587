// The reset family's controller types in the registry: their keys, their
// default search spaces, validation, and their laws at the controller level
// (the closed loop is tests/sim/reset_family_test.cc).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cleggtune/control/controller.h"
#include "cleggtune/control/sliding_surface.h"

namespace cleggtune {
namespace {

std::vector<std::string> KeysOf(const std::string& type) {
  const ControllerTypeInfo* t = FindControllerType(type);
  std::vector<std::string> out;
  if (!t) return out;
  for (const ControllerKey& k : t->keys) out.push_back(k.name);
  return out;
}

const TunableGain* Tunable(const std::string& type, const std::string& gain) {
  const ControllerTypeInfo* t = FindControllerType(type);
  if (!t) return nullptr;
  for (const TunableGain& g : t->tunable)
    if (g.name == gain) return &g;
  return nullptr;
}

ControllerConfig Config(const std::string& type) {
  ControllerConfig c;
  c.name = type;
  c.type = type;
  return c;
}

TEST(ControllerTypes, TheFamilyIsRegisteredWithItsKeys) {
  EXPECT_EQ(ControllerTypeNames(), (std::vector<std::string>{"smc", "smc_clegg", "smc_reset", "sta", "sta_reset"}));
  EXPECT_EQ(KeysOf("smc_reset"), (std::vector<std::string>{"lambda1", "kD", "delta", "K_Cl", "pole", "gamma",
                                                           "reset_filter_window", "reset_dwell", "reset_deadband",
                                                           "sigma_min", "damping"}));
  EXPECT_EQ(KeysOf("sta"),
            (std::vector<std::string>{"lambda1", "k1", "k2", "delta", "reset_filter_window", "sigma_min", "damping"}));
  EXPECT_EQ(KeysOf("sta_reset"), (std::vector<std::string>{"lambda1", "k1", "k2", "delta", "K_Cl", "pole", "gamma",
                                                           "reset_filter_window", "reset_dwell", "reset_deadband",
                                                           "sigma_min", "damping"}));
  // kD is not a key of the super-twisting types; K_Cl only of the reset types.
  EXPECT_FALSE(Config("sta").HasKey("kD"));
  EXPECT_FALSE(Config("sta_reset").HasKey("kD"));
  EXPECT_FALSE(Config("sta").HasKey("K_Cl"));
  EXPECT_THROW(Config("sta").Get("kD"), std::invalid_argument);
  EXPECT_EQ(Config("sta").EffectiveKcl(), 0.0);
  ControllerConfig sr = Config("sta_reset");
  sr.k_cl = 0.25;
  EXPECT_EQ(sr.EffectiveKcl(), 0.25);
}

TEST(ControllerTypes, DefaultSearchSpacesOfTheNewGains) {
  for (const char* type : {"smc_reset", "sta_reset"}) {
    const TunableGain* pole = Tunable(type, "pole");
    ASSERT_NE(pole, nullptr) << type;
    EXPECT_EQ(pole->min, 0.05);
    EXPECT_EQ(pole->max, 50.0);
    EXPECT_TRUE(pole->log_scale);
    EXPECT_TRUE(pole->zero_case) << "pole = 0 (the Clegg integrator) is searched";
    const TunableGain* gamma = Tunable(type, "gamma");
    ASSERT_NE(gamma, nullptr) << type;
    EXPECT_EQ(gamma->min, -0.5);
    EXPECT_EQ(gamma->max, 1.0);
    EXPECT_FALSE(gamma->log_scale);
    EXPECT_FALSE(gamma->zero_case);
  }
  for (const char* type : {"sta", "sta_reset"}) {
    const TunableGain* k1 = Tunable(type, "k1");
    const TunableGain* k2 = Tunable(type, "k2");
    ASSERT_NE(k1, nullptr);
    ASSERT_NE(k2, nullptr);
    EXPECT_TRUE(k1->log_scale);
    EXPECT_TRUE(k2->log_scale);
    // The check gains k1 = 1, k2 = 0.5 lie inside the boxes.
    EXPECT_LT(k1->min, 1.0);
    EXPECT_GT(k1->max, 1.0);
    EXPECT_LT(k2->min, 0.5);
    EXPECT_GT(k2->max, 0.5);
    EXPECT_EQ(Tunable(type, "kD"), nullptr);
    EXPECT_EQ(Tunable(type, "lambda1")->max, 40.0);
  }
  EXPECT_EQ(Tunable("sta", "pole"), nullptr);
  EXPECT_EQ(Tunable("smc_clegg", "pole"), nullptr);
  // The paper's types keep their spaces (the reset rule's regularisation
  // follows, opt-in: searched only when a recipe names it).
  const ControllerTypeInfo* clegg = FindControllerType("smc_clegg");
  ASSERT_EQ(clegg->tunable.size(), 6u);
  EXPECT_EQ(clegg->tunable[3].name, "K_Cl");
  for (std::size_t i = 0; i < clegg->tunable.size(); ++i) EXPECT_EQ(clegg->tunable[i].opt_in, i >= 4) << i;
}

TEST(ControllerTypes, OutOfRangeGainsAreNamedWithTheirRange) {
  std::string why;
  ControllerConfig c = Config("smc_reset");
  c.pole = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("pole = -1 must be >= 0"), std::string::npos) << why;
  c.pole = 2;
  c.gamma = 1.5;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("gamma = 1.5 must be in [-1, 1]"), std::string::npos) << why;
  c.gamma = -1;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  ControllerConfig s = Config("sta");
  s.k1 = 0;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("k1 = 0 must be > 0"), std::string::npos) << why;
  s.k1 = 1;
  s.k2 = -0.5;
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("k2 = -0.5 must be >= 0"), std::string::npos) << why;
  s.k2 = 0;  // no integral term: allowed
  EXPECT_TRUE(s.IsValid(&why)) << why;
  s.k2 = -0.5;
  EXPECT_THROW(MakeController(s, 0.01), std::invalid_argument);
  // A pole on a type without a reset element is ignored by validation: it
  // is no key of that type (the reader refuses it in a file).
  ControllerConfig sta_with_pole = Config("sta");
  sta_with_pole.pole = -3;
  EXPECT_TRUE(sta_with_pole.IsValid(&why)) << why;
}

// A random but reproducible sample sequence: error, reference velocity and a
// well-conditioned Jacobian.
struct Sample {
  TaskVector e, hd_dot;
  TaskJacobian J;
};

std::vector<Sample> RandomSamples(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  TaskVector e = TaskVector::Zero();
  for (int k = 0; k < n; ++k) {
    Sample s;
    // A random walk, so that the filtered derivative changes sign now and then.
    for (int i = 0; i < 3; ++i) e[i] += 0.002 * g(rng);
    s.e = e;
    s.hd_dot = TaskVector(0.1, 0.05 * std::sin(0.01 * k), 0.0);
    s.J = TaskJacobian::Zero();
    for (int r = 0; r < 3; ++r) {
      s.J(r, r) = 1.0 + 0.1 * g(rng);
      s.J(r, 3 + r % 2) = 0.3 * g(rng);
    }
    out.push_back(s);
  }
  return out;
}

bool SameBits(const Input& a, const Input& b) {
  for (int i = 0; i < kInputSize; ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

TEST(ControllerTypes, SmcResetWithPoleAndGammaZeroIsSmcCleggBitForBit) {
  ControllerConfig clegg = Config("smc_clegg");
  ControllerConfig reset = Config("smc_reset");
  for (ControllerConfig* c : {&clegg, &reset}) {
    c->lambda1 = 10;
    c->k_d = 1;
    c->delta = 0.2;
    c->k_cl = 0.5;
  }
  reset.pole = 0;
  reset.gamma = 0;
  const auto a = MakeController(clegg, 0.01);
  const auto b = MakeController(reset, 0.01);
  ControllerState sa = a->MakeState(), sb = b->MakeState();
  long resets = 0;
  for (const Sample& s : RandomSamples(3000, 7)) {
    const ControlOutput oa = a->Step(sa, s.e, s.hd_dot, s.J);
    const ControlOutput ob = b->Step(sb, s.e, s.hd_dot, s.J);
    ASSERT_TRUE(SameBits(oa.U, ob.U));
    ASSERT_TRUE(SameBits(oa.U_D, ob.U_D));
    ASSERT_EQ(oa.resets, ob.resets);
    resets += oa.resets;
  }
  EXPECT_GT(resets, 50) << "the sequence must exercise the resets";
}

TEST(ControllerTypes, SuperTwistingTypesComputeWOnTheirSurface) {
  // J = [I 0]: J+ = [I; 0] exactly, so U_D's first three entries are w.
  TaskJacobian J = TaskJacobian::Zero();
  J.leftCols<3>().setIdentity();
  const double Ts = 0.01, lambda1 = 2.0, k1 = 1.5, k2 = 4.0, delta = 0.05;
  for (const char* type : {"sta", "sta_reset"}) {
    ControllerConfig c = Config(type);
    c.lambda1 = lambda1;
    c.k1 = k1;
    c.k2 = k2;
    c.delta = delta;
    c.k_cl = 0.5;
    c.pole = 3.0;
    c.gamma = 0.5;
    const auto law = MakeController(c, Ts);
    ControllerState st = law->MakeState();
    // The error falls linearly, then rises: the filtered derivative changes
    // sign once per axis (a reset instant for sta_reset).
    TaskVector I = TaskVector::Zero(), R = TaskVector::Zero(), v = TaskVector::Zero(), e_prev = TaskVector::Zero();
    const double a = std::exp(-3.0 * Ts), b = -std::expm1(-3.0 * Ts) / 3.0;
    long resets = 0;
    for (int k = 0; k < 200; ++k) {
      const double ramp = k < 100 ? 0.02 - 0.0004 * k : -0.02 + 0.0004 * (k - 100);
      const TaskVector e(ramp, -0.5 * ramp, 0.0);
      const ControlOutput out = law->Step(st, e, TaskVector::Zero(), J);
      resets += out.resets;
      // The reset element's state by its recurrence. The ramp turns at
      // k = 100; the filtered derivative (W = 5 samples of -0.04 or +0.04
      // m/s) takes the new sign at k = 103: (-2 + 3) 0.04 / 5 > 0.
      if (k >= 1) R = a * R + b * e_prev;
      if (k == 103) R.head<2>() *= 0.5;
      e_prev = e;
      const TaskVector s = std::string(type) == "sta" ? TaskVector(e + lambda1 * I)
                                                      : TaskVector(e + lambda1 * (0.5 * I + 0.5 * R));
      for (int i = 0; i < 3; ++i) {
        const double sat = std::clamp(s[i] / delta, -1.0, 1.0);
        const double w = k1 * std::sqrt(std::abs(s[i])) * sat + v[i];
        EXPECT_NEAR(out.s[i], s[i], 1e-13) << type << " k " << k << " axis " << i;
        EXPECT_NEAR(out.U_D[i], w, 1e-12) << type << " k " << k << " axis " << i;
        v[i] += Ts * k2 * sat;  // v is never reset
      }
      EXPECT_EQ(out.U_D[3], 0.0);
      EXPECT_EQ(out.U_D[4], 0.0);
      I += Ts * e;
    }
    // Axes x and y turn once; z (e = 0) never does. Only sta_reset counts.
    EXPECT_EQ(resets, std::string(type) == "sta" ? 0 : 2) << type;
  }
}

}  // namespace
}  // namespace cleggtune
