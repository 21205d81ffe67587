// Comparing the Pareto fronts of several controllers tuned on one scenario
// (the reset-family study: which reset element helps which sliding-mode law,
// by how much, and where on the front). Pure functions of the fronts: no
// files, no simulation; `cleggtune compare` reads the fronts of finished
// tuning studies and writes what these functions compute.
//
// Per front, on the common normalisation of all fronts (the one `tune`
// uses, tuning_study.h CommonHypervolumes): the hypervolume, and the share
// of its points dominated by each other front.
//
// Per pair (A, B), "where" is measured by the local multiplicative gap.
// Let U be the non-dominated union of A and B (both objectives > 0). For a
// point p of U and a front F,
//
//   gap_F(p) = min over q in F of max(q_1 / p_1, q_2 / p_2)  >= 1,
//
// the factor by which F's best point near p must shrink in both objectives
// at once to reach p (1: F attains p; 1.2: F needs 20 % more of both). It is
// the multiplicative epsilon indicator of Zitzler et al. (2003) at one point,
// and it does not depend on the units or the normalisation. U is split into
// three regions along its own log-normalised coordinates,
//
//   u_i = (log f_i - log min_U f_i) / (log max_U f_i - log min_U f_i),
//   t   = (u_1 + 1 - u_2) / 2   in [0, 1]
//
// (t = 0 at U's low-objective-1 end, 1 at its low-objective-2 end; the
// fronts span one to two decades in each objective, so a linear
// normalisation would crowd most of them against the axes). With t_k the
// position of U's knee (KneeIndex of the log coordinates) and w the half
// width (default 1/6):
//
//   low-objective-1 end: t < t_k - w,   knee: |t - t_k| <= w,   low-objective-2 end: t > t_k + w.
//
// In each region the gaps are averaged geometrically over U's points there,
// G_F = exp(mean log gap_F(p)), and the advantage of A over B is
// G_B / G_A - 1: B needs that much more of both objectives, on average over
// the region, to match A (negative: A needs -(G_A / G_B - 1) more to match
// B). |advantage| <= `tie` counts as no difference.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/tuning/pareto.h"

namespace cleggtune::tuning {

// One controller's front: objective points (in the objectives' units) and,
// per point, the gains (gain_names order; may be empty).
struct ComparedFront {
  std::string name;  // controller name
  std::string type;  // controller type (smc, smc_clegg, smc_reset, sta, sta_reset)
  std::vector<ObjectivePoint> points;
  std::vector<std::string> gain_names;
  std::vector<std::vector<double>> gains;
  // Where the points come from (compare's report.html: `pick DIR --rank N`):
  // the results directory and each point's `rank` in its front CSV.
  std::string dir;
  std::vector<int> ranks;
};

enum class FrontRegion { kLowObjective1End = 0, kKnee = 1, kLowObjective2End = 2 };
inline constexpr int kFrontRegions = 3;

struct RegionGap {
  std::size_t points = 0;  // points of U in the region (0: the region is empty)
  double gap_a = 1.0;      // G_A
  double gap_b = 1.0;      // G_B
  double advantage = 0.0;  // G_B / G_A - 1 (> 0: A is better there)
};

struct FrontComparisonOptions {
  double tie = 0.01;                   // |advantage| <= tie: no difference
  double knee_half_width = 1.0 / 6.0;  // w, in t
};

// The local comparison of two fronts (the "where"): regions of U as above.
struct LocalComparison {
  std::size_t union_points = 0;  // |U| (points with both objectives > 0)
  double knee_t = 0.5;           // t of U's knee
  ObjectivePoint knee{0.0, 0.0}; // U's knee in the objectives' units
  std::array<RegionGap, kFrontRegions> regions;
};

struct PairVerdict {
  std::size_t a = 0, b = 0;  // indices into the fronts; A is the variant, B the base
  double hypervolume_a = 0.0, hypervolume_b = 0.0;  // common normalisation
  double hypervolume_change = 0.0;  // (HV_A - HV_B) / HV_B (0 when HV_B = 0)
  double share_b_dominated_by_a = 0.0;
  double share_a_dominated_by_b = 0.0;
  LocalComparison local;
  // "helps" | "hurts" | "mixed" | "no difference" | "not comparable", from
  // the regions: helps when no region favours B beyond `tie` and one favours
  // A beyond it; hurts the other way round; mixed when both happen; not
  // comparable when a front is empty.
  std::string outcome;
  std::string text;  // the verdict in plain words
};

struct FrontComparison {
  std::array<std::string, 2> objectives{"IAE", "TVu"};
  std::vector<ComparedFront> fronts;
  HypervolumeReport common;         // normalisation of the union of all fronts
  std::vector<double> hypervolume;  // per front, on `common`
  // dominated_share[i][j]: share of front i's points dominated by front j's.
  std::vector<std::vector<double>> dominated_share;
  std::vector<PairVerdict> pairs;
  FrontComparisonOptions options;
};

// gap_F(p) above; +infinity for an empty front.
double MultiplicativeGap(const std::vector<ObjectivePoint>& front, const ObjectivePoint& p);

// The regions of the union of a and b and each front's gap there.
LocalComparison CompareLocally(const std::vector<ObjectivePoint>& a, const std::vector<ObjectivePoint>& b,
                               const FrontComparisonOptions& options = {});

// The pairs judged by default, from the controllers' types: every front with
// a reset element against the sliding-mode law without one (smc_clegg and
// smc_reset against smc, sta_reset against sta), every smc_reset against
// smc_clegg (does the FORE pole or the partial reset add to the Clegg
// integrator?), and sta against smc. The first front of a base type is
// the base.
std::vector<std::pair<std::size_t, std::size_t>> DefaultPairs(const std::vector<ComparedFront>& fronts);

// Everything above for `fronts` (empty fronts allowed) and `pairs` (indices).
// Throws std::invalid_argument for a pair index out of range or a front
// compared with itself.
FrontComparison CompareFronts(std::vector<ComparedFront> fronts,
                              const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                              const std::array<std::string, 2>& objectives = {"IAE", "TVu"},
                              const FrontComparisonOptions& options = {});

// "low-IAE end", "knee", "low-TVu end".
std::string RegionName(FrontRegion region, const std::array<std::string, 2>& objectives);

// The Markdown section of one comparison (heading level 2 and below),
// `title` its heading.
std::string ComparisonMarkdown(const FrontComparison& comparison, const std::string& title);

// One figure of every front of every comparison, a column per comparison:
// on top the fronts (log axes, attained staircases, knees), each decimated
// to at most `max_points` points evenly spread along it so the SVG stays
// small; below, RelativeAttainment of each front on `max_points` levels.
Figure ComparisonFigure(const std::vector<FrontComparison>& comparisons, const std::vector<std::string>& titles,
                        const std::string& stem, std::size_t max_points = 160);

// (x, g_F(x) / g_U(x)) at `levels` values of objective 1 spaced evenly in
// log between the ends of U, the non-dominated union of `all`: g_F(x) is the
// lowest objective 2 of F's points with objective 1 <= x. 1 means F attains
// the best known objective 2 at that objective 1. Levels F does not reach
// are left out.
std::vector<std::pair<double, double>> RelativeAttainment(const std::vector<ObjectivePoint>& front,
                                                          const std::vector<std::vector<ObjectivePoint>>& all,
                                                          std::size_t levels);
// At most `max_points` indices of the front (sorted by objective 1), the two
// ends always among them, the rest evenly spaced in log-normalised arc
// length.
std::vector<std::size_t> DecimateFront(const std::vector<ObjectivePoint>& front, std::size_t max_points);

}  // namespace cleggtune::tuning
