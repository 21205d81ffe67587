// The Pareto machinery against hand-computed values and brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "cleggtune/tuning/pareto.h"

namespace cleggtune::tuning {
namespace {

// O(n^2) definition: i is kept when no j dominates it and no earlier j equals it.
std::vector<std::size_t> BruteForceNonDominated(const std::vector<ObjectivePoint>& p) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bool keep = true;
    for (std::size_t j = 0; j < p.size() && keep; ++j) {
      if (Dominates(p[j], p[i])) keep = false;
      if (j < i && p[j] == p[i]) keep = false;
    }
    if (keep) out.push_back(i);
  }
  std::sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) { return p[a][0] < p[b][0]; });
  return out;
}

// Exact area of the union of the boxes [p, r] by coordinate compression.
double BruteForceHypervolume(const std::vector<ObjectivePoint>& p, const ObjectivePoint& r) {
  std::vector<double> xs = {r[0]}, ys = {r[1]};
  for (const auto& q : p) {
    if (q[0] < r[0] && q[1] < r[1]) {
      xs.push_back(q[0]);
      ys.push_back(q[1]);
    }
  }
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  double area = 0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
      const double cx = (xs[i] + xs[i + 1]) / 2, cy = (ys[j] + ys[j + 1]) / 2;
      bool covered = false;
      for (const auto& q : p) covered = covered || (q[0] <= cx && q[1] <= cy && q[0] < r[0] && q[1] < r[1]);
      if (covered) area += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j]);
    }
  }
  return area;
}

TEST(Dominance, StrictInOneObjectiveAndNoWorseInTheOther) {
  EXPECT_TRUE(Dominates({1, 1}, {2, 2}));
  EXPECT_TRUE(Dominates({1, 2}, {1, 3}));
  EXPECT_FALSE(Dominates({1, 1}, {1, 1}));
  EXPECT_FALSE(Dominates({1, 3}, {2, 2}));
}

TEST(NonDominatedFilter, HandExampleDropsDominatedWeakAndDuplicatePoints) {
  //          0       1       2       3 (dup of 0) 4 (weakly dominated by 2)  5      6 (nan)
  const std::vector<ObjectivePoint> p = {{1, 5}, {2, 6}, {3, 2}, {1, 5}, {3, 4}, {5, 1}, {NAN, 0}};
  const std::vector<std::size_t> front = NonDominatedIndices(p);
  EXPECT_EQ(front, (std::vector<std::size_t>{0, 2, 5}));
}

TEST(NonDominatedFilter, MatchesBruteForceOnRandomPointsWithTies) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coarse(0, 12);  // many ties
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<ObjectivePoint> p(1 + trial % 40);
    for (auto& q : p) q = {static_cast<double>(coarse(rng)), static_cast<double>(coarse(rng))};
    EXPECT_EQ(NonDominatedIndices(p), BruteForceNonDominated(p)) << "trial " << trial;
  }
}

TEST(Hypervolume2D, HandComputedStaircase) {
  // Points (1,3), (2,2), (3,1), reference (4,4):
  //   [1,2) x (3..4): 1*1 ... sweep: (2-1)*(4-3) + (3-2)*(4-2) + (4-3)*(4-1) = 1 + 2 + 3 = 6.
  EXPECT_DOUBLE_EQ(Hypervolume2D({{1, 3}, {2, 2}, {3, 1}}, {4, 4}), 6.0);
  // Order, duplicates and dominated points change nothing.
  EXPECT_DOUBLE_EQ(Hypervolume2D({{3, 1}, {2.5, 3.5}, {1, 3}, {2, 2}, {2, 2}}, {4, 4}), 6.0);
  // A single point: the rectangle to the reference.
  EXPECT_DOUBLE_EQ(Hypervolume2D({{0.5, 0.25}}, {1, 1}), 0.5 * 0.75);
  // Points on or beyond the reference add nothing.
  EXPECT_DOUBLE_EQ(Hypervolume2D({{4, 0}, {0, 4}, {5, 5}}, {4, 4}), 0.0);
  EXPECT_DOUBLE_EQ(Hypervolume2D({}, {1, 1}), 0.0);
}

TEST(Hypervolume2D, MatchesBruteForceUnionOfBoxes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.2);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<ObjectivePoint> p(1 + trial % 25);
    for (auto& q : p) q = {u(rng), u(rng)};
    const ObjectivePoint r{1.1, 1.1};
    EXPECT_NEAR(Hypervolume2D(p, r), BruteForceHypervolume(p, r), 1e-12) << "trial " << trial;
  }
}

TEST(Hypervolume2D, DenseSampleOfALinearFrontApproachesTheTriangle) {
  // f2 = 1 - f1 on [0, 1], reference (1, 1): HV -> 1/2; with n + 1 evenly
  // spaced points the staircase misses n triangles of area 1 / (2 n^2).
  const int n = 100;
  std::vector<ObjectivePoint> p;
  for (int i = 0; i <= n; ++i) p.push_back({i / double(n), 1 - i / double(n)});
  EXPECT_NEAR(Hypervolume2D(p, {1, 1}), 0.5 - 1.0 / (2 * n), 1e-12);
}

TEST(Normalisation, MapsTheFrontExtremesOntoTheUnitSquareCorners) {
  const std::vector<ObjectivePoint> p = {{0.1, 50}, {0.2, 10}, {0.6, 3}, {0.7, 60}};
  const Normalisation n = NormalisationOf(p);
  EXPECT_EQ(n.ideal, (ObjectivePoint{0.1, 3}));
  EXPECT_EQ(n.nadir, (ObjectivePoint{0.6, 50}));  // (0.7, 60) is dominated: not an extreme
  const ObjectivePoint a = n.Apply({0.1, 50}), b = n.Apply({0.6, 3});
  EXPECT_DOUBLE_EQ(a[0], 0.0);
  EXPECT_DOUBLE_EQ(a[1], 1.0);
  EXPECT_DOUBLE_EQ(b[0], 1.0);
  EXPECT_DOUBLE_EQ(b[1], 0.0);
  const ObjectivePoint back = n.Unapply(n.Apply({0.3, 7}));
  EXPECT_NEAR(back[0], 0.3, 1e-15);
  EXPECT_NEAR(back[1], 7.0, 1e-14);
}

TEST(NormalisedHypervolume, StatesTheReferencePointInObjectiveUnits) {
  const std::vector<ObjectivePoint> p = {{0.1, 50}, {0.6, 3}};
  const HypervolumeReport h = NormalisedHypervolume(p, NormalisationOf(p));
  EXPECT_NEAR(h.reference[0], 0.1 + 1.1 * 0.5, 1e-15);
  EXPECT_NEAR(h.reference[1], 3 + 1.1 * 47, 1e-12);
  // Normalised points (0, 1) and (1, 0), reference (1.1, 1.1):
  // 1 * 0.1 + 0.1 * 1.1 = 0.21.
  EXPECT_NEAR(h.hypervolume, 0.21, 1e-12);
}

TEST(Knee, IsTheFrontPointFarthestBelowTheChord) {
  const std::vector<ObjectivePoint> front = {{0, 1}, {0.1, 0.5}, {0.2, 0.2}, {0.6, 0.1}, {1, 0}};
  EXPECT_EQ(KneeIndex(front), 2u);  // (0.2, 0.2): distance (1 - 0.4) / sqrt(2)
  EXPECT_EQ(KneeIndex({{0, 1}, {1, 0}}), 0u);
}

TEST(DominatedShare, CountsPointsDominatedByTheOtherFront) {
  const std::vector<ObjectivePoint> a = {{1, 4}, {2, 3}, {3, 2}, {4, 1}};
  const std::vector<ObjectivePoint> b = {{1.5, 2.5}, {2.5, 1.5}, {4, 1}};
  EXPECT_DOUBLE_EQ(DominatedShare(a, b), 0.5);  // (2,3) and (3,2); the equal (4,1) is not dominated
  EXPECT_DOUBLE_EQ(DominatedShare(b, a), 0.0);
  EXPECT_DOUBLE_EQ(DominatedShare({}, a), 0.0);
}

}  // namespace
}  // namespace cleggtune::tuning
