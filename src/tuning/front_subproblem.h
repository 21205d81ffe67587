// Private: the scalar subproblems that the local and global searches of a
// front search solve (front_search.h), and how an archive entry scores on
// one: normalised objectives, penalties of failed runs, constraint values.
#pragma once

#include <utility>
#include <vector>

#include "cleggtune/tuning/front_search.h"
#include "cleggtune/tuning/pareto.h"
#include "tuning/front_archive.h"

namespace cleggtune::tuning::internal {

// Penalty of a run that stopped early, in normalised objective units (the
// front spans [0, 1]): far worse than any front point, and decreasing with
// the fraction of the run completed.
constexpr double kPenalty = 10.0;
// Augmented Tchebycheff: utopia z = ideal - kUtopiaOffset, augmentation rho.
constexpr double kUtopiaOffset = 0.01;
constexpr double kRho = 0.01;

// 10 + 10 (1 - FailureProgress), FailureProgress clamped to [0, 1].
double Penalty(const Evaluation& e);
// max_i |a_i - b_i|
double Chebyshev(const std::vector<double>& a, const std::vector<double>& b);

enum class SubKind { kObjective, kEpsilon, kTchebycheff };

// One scalar subproblem, fixed before its round.
struct Subproblem {
  SubKind kind = SubKind::kObjective;
  int objective = 0;  // the minimised objective (kObjective, kEpsilon)
  double epsilon = 0.0;  // kEpsilon: f~_{1 - objective} <= epsilon
  ObjectivePoint weights{0.5, 0.5};  // kTchebycheff
  Normalisation norm;
};

// The entry's objectives normalised by n; the penalty (both coordinates) when
// the run did not complete or a constraint metric is not finite.
ObjectivePoint Normalised(const ArchiveEntry& e, const Normalisation& n);
// g_k = sign (value - bound) / scale per bound (<= 0 where satisfied); the
// penalty for a failed run.
std::vector<double> ConstraintValues(const ArchiveEntry& e, const std::vector<Bound>& bounds);
// The subproblem's objective at the entry (bounds of kEpsilon not included).
double SubValue(const ArchiveEntry& e, const Subproblem& s);
// (violation including a kEpsilon bound, SubValue): lexicographic, smaller is better.
std::pair<double, double> Merit(const ArchiveEntry& e, const Subproblem& s);

}  // namespace cleggtune::tuning::internal
