// Two-objective Pareto machinery (both objectives minimised): dominance,
// the non-dominated filter, normalisation, the exact 2-D hypervolume, the
// knee point and the share of one front dominated by another.
//
// Nothing here knows about controllers: a point is two numbers.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace cleggtune::tuning {

using ObjectivePoint = std::array<double, 2>;  // (f1, f2), both minimised

// a dominates b: a is no worse in both objectives and better in one.
bool Dominates(const ObjectivePoint& a, const ObjectivePoint& b);

// Indices of the non-dominated points, sorted by f1 ascending (so f2
// strictly descending). Of several equal points only the first (lowest
// index) is kept; weakly dominated points (equal in one objective, worse in
// the other) are removed; points with a non-finite coordinate are ignored.
// O(n log n): sort by (f1, f2, index), keep a point when its f2 is below
// every f2 seen so far.
std::vector<std::size_t> NonDominatedIndices(const std::vector<ObjectivePoint>& points);

// Affine normalisation f~_i = (f_i - ideal_i) / (nadir_i - ideal_i), so the
// front's extremes map to (0, 1) and (1, 0). A degenerate range (nadir_i ==
// ideal_i, e.g. a one-point front) uses a unit scale instead.
struct Normalisation {
  ObjectivePoint ideal{0.0, 0.0};
  ObjectivePoint nadir{1.0, 1.0};

  double Scale(int i) const;
  ObjectivePoint Apply(const ObjectivePoint& f) const;
  ObjectivePoint Unapply(const ObjectivePoint& f_normalised) const;
};

// ideal = component-wise minimum, nadir = component-wise maximum over the
// non-dominated subset of `points` (for a front: its two extreme points).
Normalisation NormalisationOf(const std::vector<ObjectivePoint>& points);

// Exact hypervolume in 2-D: the area of the region dominated by `points` and
// bounded above by `reference`, {y : y <= reference, some p <= y}. Points not
// strictly better than the reference in both objectives add nothing. Sort and
// sweep: HV = sum_i (f1_{i+1} - f1_i) (r2 - f2_i) over the non-dominated
// points sorted by f1, with f1_{n+1} = r1.
double Hypervolume2D(const std::vector<ObjectivePoint>& points, const ObjectivePoint& reference);

// The default margin of the reference point beyond the nadir, in normalised
// units: r~ = (1 + margin, 1 + margin). 0.1 is the common choice that lets the
// two extreme points contribute.
inline constexpr double kReferenceMargin = 0.1;

// A hypervolume together with what it is relative to.
struct HypervolumeReport {
  Normalisation normalisation;
  ObjectivePoint reference_normalised{1.0 + kReferenceMargin, 1.0 + kReferenceMargin};
  ObjectivePoint reference{0.0, 0.0};  // the same point in the objectives' units
  double hypervolume = 0.0;  // area in normalised units (at most (1 + margin)^2)
};

// HV of `points` after normalisation with `normalisation`, reference point at
// (1 + margin, 1 + margin) in normalised units.
HypervolumeReport NormalisedHypervolume(const std::vector<ObjectivePoint>& points,
                                        const Normalisation& normalisation,
                                        double margin = kReferenceMargin);

// The knee of a front (points sorted by f1, as NonDominatedIndices gives):
// in normalised coordinates, the point farthest below the straight line
// through the two extremes (Das 1999). Fronts of 1 or 2 points: index 0.
// Returns the position in `front` (not an archive index).
std::size_t KneeIndex(const std::vector<ObjectivePoint>& front);

// Share in [0, 1] of the points of `a` that are dominated by at least one
// point of `b` (0 for an empty `a`).
double DominatedShare(const std::vector<ObjectivePoint>& a, const std::vector<ObjectivePoint>& b);

}  // namespace cleggtune::tuning
