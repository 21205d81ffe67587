// The comparison of fronts (front_comparison.h) on constructed fronts whose
// hypervolumes, dominated shares and local gaps are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cleggtune/tuning/front_comparison.h"
#include "test_util/expect_contains.h"

namespace cleggtune::tuning {
namespace {

ComparedFront Front(const std::string& name, const std::string& type, std::vector<ObjectivePoint> points) {
  ComparedFront f;
  f.name = name;
  f.type = type;
  f.points = std::move(points);
  return f;
}

// A convex front, symmetric in log coordinates: sqrt(u1) + sqrt(u2) = 1
// with u_i = log(f_i / lo_i) / log(hi_i / lo_i), sampled at u1 = (j / n)^2
// (dense at the low-objective-1 end, as the curve's own arc length). Its
// knee in log coordinates is u1 = u2 = 1/4, i.e. t = 1/2.
std::vector<ObjectivePoint> ConvexFront(int n, const std::vector<int>& skip = {}) {
  std::vector<ObjectivePoint> out;
  for (int j = 0; j <= n; ++j) {
    if (std::find(skip.begin(), skip.end(), j) != skip.end()) continue;
    const double r = static_cast<double>(j) / n;  // sqrt(u1)
    const double u1 = r * r, u2 = (1 - r) * (1 - r);
    out.push_back({0.01 * std::pow(100.0, u1), 3.0 * std::pow(20.0, u2)});
  }
  return out;
}

double T(const ObjectivePoint& p) {
  const double u1 = std::log(p[0] / 0.01) / std::log(100.0), u2 = std::log(p[1] / 3.0) / std::log(20.0);
  return 0.5 * (u1 + 1 - u2);
}

TEST(FrontComparison, MultiplicativeGapIsTheShrinkFactorToReachThePoint) {
  const std::vector<ObjectivePoint> f = {{1, 4}, {2, 2}, {4, 1}};
  // (1.5, 3): (1, 4) needs 4/3 in f2, (2, 2) 4/3 in f1, (4, 1) 8/3 in f1.
  EXPECT_DOUBLE_EQ(MultiplicativeGap(f, {1.5, 3.0}), 4.0 / 3.0);
  EXPECT_DOUBLE_EQ(MultiplicativeGap(f, {2.0, 2.0}), 1.0);  // attained
  EXPECT_DOUBLE_EQ(MultiplicativeGap(f, {4.0, 4.0}), 0.5);  // dominated by (2, 2) with room
  EXPECT_TRUE(std::isinf(MultiplicativeGap({}, {1.0, 1.0})));
}

TEST(FrontComparison, AUniformlyScaledFrontIsWorseByThatFactorEverywhere) {
  // t = j / n on this curve; n = 26 puts the knee on a sample (j = 13) and no
  // sample on a region boundary (t = 1/3, 2/3).
  const std::vector<ObjectivePoint> a = ConvexFront(26);
  std::vector<ObjectivePoint> b;
  for (const ObjectivePoint& p : a) b.push_back({1.2 * p[0], 1.2 * p[1]});
  const LocalComparison l = CompareLocally(a, b);
  EXPECT_EQ(l.union_points, a.size());  // b is dominated entirely
  EXPECT_NEAR(l.knee_t, 0.5, 1e-9);     // the symmetric curve's knee
  std::size_t points = 0;
  for (const RegionGap& g : l.regions) {
    ASSERT_GT(g.points, 0u);
    points += g.points;
    EXPECT_NEAR(g.gap_a, 1.0, 1e-12);
    EXPECT_NEAR(g.gap_b, 1.2, 1e-12);
    EXPECT_NEAR(g.advantage, 0.2, 1e-12);
  }
  EXPECT_EQ(points, a.size());
  // The regions cut at t = 1/2 -+ 1/6.
  std::size_t low = 0, high = 0;
  for (const ObjectivePoint& p : a) {
    low += T(p) < 0.5 - 1.0 / 6.0;
    high += T(p) > 0.5 + 1.0 / 6.0;
  }
  EXPECT_EQ(l.regions[0].points, low);
  EXPECT_EQ(l.regions[2].points, high);

  const FrontComparison c = CompareFronts({Front("A", "smc_clegg", a), Front("B", "smc", b)}, {{0, 1}});
  ASSERT_EQ(c.pairs.size(), 1u);
  const PairVerdict& v = c.pairs[0];
  EXPECT_EQ(v.outcome, "helps");
  EXPECT_EQ(v.share_b_dominated_by_a, 1.0);
  EXPECT_EQ(v.share_a_dominated_by_b, 0.0);
  EXPECT_GT(v.hypervolume_change, 0.0);
  EXPECT_CONTAINS(v.text, "A is better (the reset element helps)");
  EXPECT_CONTAINS(v.text, "at the low-IAE end B needs 20 % more IAE and TVu to match A");
  EXPECT_CONTAINS(v.text, "at the log knee B needs 20 % more");
  EXPECT_CONTAINS(v.text, "at the low-TVu end B needs 20 % more");
  EXPECT_CONTAINS(v.text, "100 % of B's front is dominated by A's, 0.0 % of A's by B's");
}

TEST(FrontComparison, WhereEachFrontLeadsIsFoundRegionByRegion) {
  // A and B share the knee region; at the low-IAE end B is A x 1.1 (worse),
  // at the low-TVu end B is A / 1.1 (better). The points lie well inside
  // their regions (t in [0, 0.25], [0.4, 0.6], [0.75, 1]). Within a cluster
  // any other point is worse in one objective, and the clusters lie more
  // than a factor 1.21 apart in objective 1, so every gap is exactly 1.1 or 1.
  std::vector<ObjectivePoint> a, b;
  for (const ObjectivePoint& p : ConvexFront(40)) {
    const double t = T(p);
    if (t <= 0.25) {
      a.push_back(p);
      b.push_back({1.1 * p[0], 1.1 * p[1]});
    } else if (t >= 0.4 && t <= 0.6) {
      a.push_back(p);
      b.push_back(p);
    } else if (t >= 0.75) {
      a.push_back(p);
      b.push_back({p[0] / 1.1, p[1] / 1.1});
    }
  }
  const LocalComparison l = CompareLocally(a, b);
  EXPECT_NEAR(l.knee_t, 0.5, 0.05);
  const RegionGap& low = l.regions[static_cast<int>(FrontRegion::kLowObjective1End)];
  const RegionGap& knee = l.regions[static_cast<int>(FrontRegion::kKnee)];
  const RegionGap& high = l.regions[static_cast<int>(FrontRegion::kLowObjective2End)];
  EXPECT_NEAR(low.gap_a, 1.0, 1e-12);
  EXPECT_NEAR(low.gap_b, 1.1, 1e-12);
  EXPECT_NEAR(low.advantage, 0.1, 1e-12);
  EXPECT_NEAR(knee.gap_a, 1.0, 1e-12);
  EXPECT_NEAR(knee.gap_b, 1.0, 1e-12);
  EXPECT_NEAR(knee.advantage, 0.0, 1e-12);
  EXPECT_NEAR(high.gap_a, 1.1, 1e-12);
  EXPECT_NEAR(high.gap_b, 1.0, 1e-12);
  EXPECT_NEAR(high.advantage, 1 / 1.1 - 1, 1e-12);
  EXPECT_GT(low.points, 2u);
  EXPECT_GT(knee.points, 2u);
  EXPECT_GT(high.points, 2u);

  const FrontComparison c = CompareFronts({Front("A", "sta_reset", a), Front("B", "sta", b)}, {{0, 1}});
  const PairVerdict& v = c.pairs[0];
  EXPECT_EQ(v.outcome, "mixed");
  EXPECT_CONTAINS(v.text, "mixed: each is better somewhere");
  EXPECT_CONTAINS(v.text, "at the low-IAE end B needs 10 % more IAE and TVu to match A");
  EXPECT_CONTAINS(v.text, "at the log knee they agree within 1.0 %");
  EXPECT_CONTAINS(v.text, "at the low-TVu end A needs 10 % more IAE and TVu to match B");
  // The reverse pair reads the other way round.
  const FrontComparison r = CompareFronts({Front("A", "sta_reset", a), Front("B", "sta", b)}, {{1, 0}});
  EXPECT_NEAR(r.pairs[0].local.regions[0].advantage, 1 / 1.1 - 1, 1e-12);
  EXPECT_NEAR(r.pairs[0].local.regions[2].advantage, 0.1, 1e-12);
}

TEST(FrontComparison, IdenticalFrontsMakeNoDifferenceAndSmallGapsAreTies) {
  const std::vector<ObjectivePoint> a = ConvexFront(30);
  std::vector<ObjectivePoint> b;
  for (const ObjectivePoint& p : a) b.push_back({1.005 * p[0], 1.005 * p[1]});
  const FrontComparison same = CompareFronts({Front("A", "smc_reset", a), Front("B", "smc_clegg", a)}, {{0, 1}});
  EXPECT_EQ(same.pairs[0].outcome, "no difference");
  EXPECT_EQ(same.pairs[0].hypervolume_change, 0.0);
  const FrontComparison close = CompareFronts({Front("A", "smc_reset", a), Front("B", "smc_clegg", b)}, {{0, 1}});
  EXPECT_EQ(close.pairs[0].outcome, "no difference");  // 0.5 % <= the 1 % tie
  FrontComparisonOptions strict;
  strict.tie = 0.001;
  const FrontComparison fine =
      CompareFronts({Front("A", "smc_reset", a), Front("B", "smc_clegg", b)}, {{0, 1}}, {"IAE", "TVu"}, strict);
  EXPECT_EQ(fine.pairs[0].outcome, "helps");
  EXPECT_NEAR(fine.pairs[0].local.regions[1].advantage, 0.005, 1e-12);
}

TEST(FrontComparison, CommonHypervolumesAndDominatedSharesOnOneNormalisation) {
  // Union front (1, 3), (2, 2), (3, 1): ideal (1, 1), nadir (3, 3). A's
  // normalised points (0, 1), (1, 0) dominate an area 0.1 + 0.11 = 0.21 up
  // to (1.1, 1.1); B's (0.5, 0.5) dominates 0.6^2 = 0.36; C = (3, 3) is the
  // nadir, 0.1^2 = 0.01, and is dominated by B's point (and weakly by A's).
  const FrontComparison c = CompareFronts(
      {Front("A", "smc", {{1, 3}, {3, 1}}), Front("B", "smc_clegg", {{2, 2}}), Front("C", "sta", {{3, 3}})}, {});
  EXPECT_NEAR(c.hypervolume[0], 0.21, 1e-12);
  EXPECT_NEAR(c.hypervolume[1], 0.36, 1e-12);
  EXPECT_NEAR(c.hypervolume[2], 0.01, 1e-12);
  EXPECT_EQ(c.common.normalisation.ideal, (ObjectivePoint{1, 1}));
  EXPECT_EQ(c.common.normalisation.nadir, (ObjectivePoint{3, 3}));
  EXPECT_EQ(c.dominated_share[0][1], 0.0);
  EXPECT_EQ(c.dominated_share[1][0], 0.0);
  EXPECT_EQ(c.dominated_share[2][1], 1.0);
  EXPECT_EQ(c.dominated_share[2][0], 1.0);  // (1, 3) dominates (3, 3)
  const FrontComparison p = CompareFronts(c.fronts, {{1, 0}});
  EXPECT_NEAR(p.pairs[0].hypervolume_change, (0.36 - 0.21) / 0.21, 1e-12);
  const std::string md = ComparisonMarkdown(c, "constructed");
  EXPECT_CONTAINS(md, "## constructed");
  EXPECT_CONTAINS(md, "| A | smc | 2 | 0.21 | -41.7 % | - | 0.0 % | 0.0 % |");
  EXPECT_CONTAINS(md, "| C | sta | 1 | 0.01 | -97.2 % | 100 % | 100 % | - |");
}

TEST(FrontComparison, AnEmptyFrontIsNotComparable) {
  const FrontComparison c =
      CompareFronts({Front("A", "smc_reset", ConvexFront(10)), Front("B", "smc", {})}, {{0, 1}});
  EXPECT_EQ(c.pairs[0].outcome, "not comparable");
  EXPECT_CONTAINS(c.pairs[0].text, "B has no feasible front");
  EXPECT_THROW(CompareFronts(c.fronts, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(CompareFronts(c.fronts, {{0, 2}}), std::invalid_argument);
}

TEST(FrontComparison, DefaultPairsJudgeEachResetElementAgainstItsBaseLaw) {
  const std::vector<ComparedFront> f = {Front("SMC", "smc", {}),         Front("Clegg", "smc_clegg", {}),
                                        Front("FORE", "smc_reset", {}),  Front("partial", "smc_reset", {}),
                                        Front("STA", "sta", {}),         Front("STA+reset", "sta_reset", {})};
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {
      {1, 0}, {2, 0}, {2, 1}, {3, 0}, {3, 1}, {4, 0}, {5, 4}};
  EXPECT_EQ(DefaultPairs(f), expected);
  // Without a base of that law the pair is left out.
  EXPECT_TRUE(DefaultPairs({Front("STA+reset", "sta_reset", {})}).empty());
}

TEST(FrontComparison, DecimationKeepsTheEndsAndSpreadsThePoints) {
  const std::vector<ObjectivePoint> f = ConvexFront(999);
  const std::vector<std::size_t> d = DecimateFront(f, 50);
  ASSERT_LE(d.size(), 50u);
  ASSERT_GE(d.size(), 40u);
  EXPECT_EQ(d.front(), 0u);
  EXPECT_EQ(d.back(), f.size() - 1);
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_GT(d[i], d[i - 1]);
  EXPECT_EQ(DecimateFront(f, 2000).size(), f.size());
}

TEST(FrontComparison, RelativeAttainmentIsOneOnTheBestFront) {
  const std::vector<ObjectivePoint> a = ConvexFront(20);
  std::vector<ObjectivePoint> b;
  for (const ObjectivePoint& p : a) b.push_back({p[0], 1.5 * p[1]});
  const auto ra = RelativeAttainment(a, {a, b}, 50);
  const auto rb = RelativeAttainment(b, {a, b}, 50);
  ASSERT_EQ(ra.size(), 50u);
  ASSERT_EQ(rb.size(), 50u);
  for (std::size_t k = 0; k < ra.size(); ++k) {
    EXPECT_DOUBLE_EQ(ra[k].second, 1.0);
    EXPECT_NEAR(rb[k].second, 1.5, 1e-12);
  }
  EXPECT_NEAR(ra.front().first, 0.01, 1e-12);
  EXPECT_NEAR(ra.back().first, 1.0, 1e-12);
}

}  // namespace
}  // namespace cleggtune::tuning
