// identify's fit figure: the measured trace is drawn first as a broad
// coloured band and the simulation over it as a thin line (at a 98 % fit
// both stay visible), and the commands u_r and omega_r get their own
// panels, over the stretch of the fit that is drawn.
#include "ident/identify_figures.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_util/expect_contains.h"

namespace cleggtune::internal {
namespace {

TEST(FitFigure, MeasuredIsDrawnUnderTheSimulationAndTheCommandsHaveTheirPanels) {
  // A single-rate log of 6 samples; the fit's validation starts at sample 3.
  PlatformLog log = SingleRateLog({0, 1, 2, 3, 4, 5}, {0.1, 0.1, 0.2, 0.2, 0.3, 0.3}, {0, 0, 1, 1, 0.5, 0.5},
                                  {0, 0.05, 0.1, 0.15, 0.2, 0.25}, {0, 0.4, 0.8, 0.9, 0.7, 0.6});
  IdentificationResult r;
  r.fit_on_validation = true;
  LogFit fit;
  fit.estimation_samples = 3;
  fit.u_sim = {0, 0.05, 0.1, 0.14, 0.21, 0.24};
  fit.omega_sim = {0, 0.4, 0.8, 0.88, 0.71, 0.62};
  r.logs = {fit};
  r.fit_u = 98.1;
  r.fit_omega = 97.5;
  const Figure f = FitFigure("fit", {log}, r);
  ASSERT_EQ(f.data.size(), 2u);
  EXPECT_EQ(f.data[0].first, "fit.dat");
  EXPECT_EQ(f.data[0].second, "3 0.15 0.14 0.9 0.88\n4 0.2 0.21 0.7 0.71\n5 0.25 0.24 0.6 0.62\n");
  EXPECT_EQ(f.data[1].first, "commands.dat");
  EXPECT_EQ(f.data[1].second, "3 0.2 1\n4 0.3 0.5\n5 0.3 0.5\n");
  // Measured first (under), broad and coloured; simulated after it, thin.
  const std::size_t measured = f.body.find("using 1:2 with lines lw 4 lc rgb '#f4a261' title 'measured'");
  const std::size_t simulated = f.body.find("using 1:3 with lines lw 1.2");
  ASSERT_NE(measured, std::string::npos) << f.body;
  ASSERT_NE(simulated, std::string::npos) << f.body;
  EXPECT_LT(measured, simulated);
  EXPECT_EQ(f.body.find("#aaaaaa"), std::string::npos) << "no thin grey measured trace";
  EXPECT_CONTAINS(f.body, "set multiplot layout 3,2");
  EXPECT_CONTAINS(f.body, "set ylabel 'u_r command (m/s)' noenhanced");
  EXPECT_CONTAINS(f.body, "set ylabel 'omega_r command (rad/s)' noenhanced");
  EXPECT_CONTAINS(f.body, "datadir.'/commands.dat' using 1:2 with steps");
  EXPECT_CONTAINS(f.body, "datadir.'/commands.dat' using 1:3 with steps");
  EXPECT_CONTAINS(f.body, "simulated (fit 98.1 %)");
}

}  // namespace
}  // namespace cleggtune::internal
