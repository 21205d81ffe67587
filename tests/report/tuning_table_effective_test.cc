// tune's summary table says when a knee is a simpler law in practice (its
// K_Cl too small to move the surface over the run), as pick does.
#include <string>

#include <gtest/gtest.h>

#include "cleggtune/report/tuning_report.h"
#include "test_util/expect_contains.h"

namespace cleggtune::tuning {
namespace {

TEST(TuningTableEffective, AKneeWithAVanishingResetProportionIsNamedTheLawWithoutIt) {
  TuningStudyResult r;
  r.study.recipe.objectives = {"IAE", "TVu"};
  r.parameter_names = {"lambda1", "kD", "delta", "K_Cl"};
  ControllerTuning c;
  c.configured.name = "SMC+Clegg";
  c.configured.type = "smc_clegg";
  TunedPoint knee;
  knee.controller = c.configured;
  knee.controller.lambda1 = 18.464;
  knee.controller.k_cl = 3.51718e-19;
  knee.gains = {18.464, 0.1, 2.0, 3.51718e-19};
  knee.objectives = {0.087, 12.2};
  c.knee = knee;
  r.controllers.push_back(c);
  std::string table = TuningTable(r);
  EXPECT_CONTAINS(table, "\n  SMC+Clegg knee is effectively smc: K_Cl 3.52e-19 acts as 0 (2 lambda1 K_Cl T = 5.2e-16 "
                         "<= rtol 1e-08, T = 40 s)\n");
  r.controllers[0].knee->controller.k_cl = 0.5;
  table = TuningTable(r);
  EXPECT_EQ(table.find("effectively"), std::string::npos) << table;
}

}  // namespace
}  // namespace cleggtune::tuning
