// Seeded designs and the scaled search space.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "cleggtune/tuning/design.h"
#include "cleggtune/tuning/search_space.h"

namespace cleggtune::tuning {
namespace {

TEST(SobolDesign, EachCoordinateHitsEveryStratumOnceForPowersOfTwo) {
  for (int d = 1; d <= kSobolMaxDimension; ++d) {
    const int n = 64;
    const auto points = SobolDesign(n, d, 3);
    ASSERT_EQ(points.size(), 64u);
    for (int j = 0; j < d; ++j) {
      std::set<int> strata;
      for (const auto& x : points) {
        ASSERT_GT(x[j], 0.0);
        ASSERT_LT(x[j], 1.0);
        strata.insert(static_cast<int>(std::floor(x[j] * n)));
      }
      EXPECT_EQ(strata.size(), 64u) << "dimension " << d << ", coordinate " << j;
    }
  }
}

TEST(SobolDesign, FirstTwoCoordinatesFormANet) {
  // Sobol coordinates 1 and 2 are a (0, m, 2)-net: every box of area 1/n
  // with sides 2^-a x 2^-(m-a) holds exactly one of the first n = 2^m
  // points, and a digital shift keeps that.
  const int m = 6, n = 1 << m;
  const auto points = SobolDesign(n, 2, 12345);
  for (int a = 0; a <= m; ++a) {
    std::set<std::pair<int, int>> boxes;
    for (const auto& x : points)
      boxes.insert({static_cast<int>(std::floor(x[0] * (1 << a))), static_cast<int>(std::floor(x[1] * (1 << (m - a))))});
    EXPECT_EQ(boxes.size(), static_cast<std::size_t>(n)) << "a = " << a;
  }
}

TEST(SobolDesign, SameSeedSameDesignOtherSeedOtherDesign) {
  EXPECT_EQ(SobolDesign(32, 4, 1), SobolDesign(32, 4, 1));
  EXPECT_NE(SobolDesign(32, 4, 1), SobolDesign(32, 4, 2));
}

TEST(LatinHypercube, OnePointPerStratumInEveryCoordinate) {
  const int n = 37;
  const auto points = LatinHypercube(n, 12, 9);
  for (int j = 0; j < 12; ++j) {
    std::set<int> strata;
    for (const auto& x : points) strata.insert(static_cast<int>(std::floor(x[j] * n)));
    EXPECT_EQ(strata.size(), static_cast<std::size_t>(n));
  }
  EXPECT_EQ(LatinHypercube(n, 3, 9), LatinHypercube(n, 3, 9));
}

TEST(GainRange, LogScaleIsEqualRatiosAndTheEndsAreTheBounds) {
  const GainRange g{"lambda1", 1.0, 40.0, GainScale::kLog};
  EXPECT_EQ(g.ToValue(0.0), 1.0);
  EXPECT_EQ(g.ToValue(1.0), 40.0);
  EXPECT_NEAR(g.ToValue(0.5), std::sqrt(40.0), 1e-10);
  EXPECT_NEAR(g.ToScaled(std::sqrt(40.0)), 0.5, 1e-12);
  // A configured gain survives the trip through x exactly.
  EXPECT_EQ(g.ToValue(g.ToScaled(28.0)), 28.0);
  // Out-of-range values are clamped into the box.
  EXPECT_EQ(g.ToScaled(100.0), 1.0);
  EXPECT_EQ(g.ToValue(-0.5), 1.0);
}

TEST(GainRange, LinearScale) {
  const GainRange g{"K_Cl", 0.0, 1.0, GainScale::kLinear};
  EXPECT_EQ(g.ToValue(0.25), 0.25);
  EXPECT_EQ(g.ToScaled(0.75), 0.75);
}

TEST(SearchSpace, FlagsCoordinatesOnTheirBounds) {
  SearchSpace s;
  s.gains = {{"lambda1", 1, 40, GainScale::kLog}, {"kD", 0.1, 20, GainScale::kLog}, {"K_Cl", 0, 1, GainScale::kLinear}};
  EXPECT_EQ(s.OnBound({0.0, 0.5, 0.9995}), (std::vector<std::string>{"lambda1=min", "K_Cl=max"}));
  EXPECT_TRUE(s.OnBound({0.01, 0.5, 0.5}).empty());
}

}  // namespace
}  // namespace cleggtune::tuning
