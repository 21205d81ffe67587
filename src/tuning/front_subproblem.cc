#include "tuning/front_subproblem.h"

#include <algorithm>
#include <cmath>

namespace cleggtune::tuning::internal {

double Penalty(const Evaluation& e) {
  const double p = FailureProgress(e);
  return kPenalty + kPenalty * (1.0 - std::clamp(std::isfinite(p) ? p : 1.0, 0.0, 1.0));
}

double Chebyshev(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

ObjectivePoint Normalised(const ArchiveEntry& e, const Normalisation& n) {
  if (!e.evaluation.completed || !std::isfinite(e.violation)) {
    const double p = Penalty(e.evaluation);
    return {p, p};
  }
  return n.Apply(e.objectives);
}

std::vector<double> ConstraintValues(const ArchiveEntry& e, const std::vector<Bound>& bounds) {
  std::vector<double> g(bounds.size());
  const bool failed = !e.evaluation.completed || !std::isfinite(e.violation);
  for (std::size_t k = 0; k < bounds.size(); ++k) {
    if (failed) {
      g[k] = Penalty(e.evaluation);
      continue;
    }
    const Bound& b = bounds[k];
    const double v = e.evaluation.metrics[static_cast<std::size_t>(b.metric)];
    g[k] = std::isfinite(v) ? b.sign * (v - b.bound) / b.scale : kPenalty;
  }
  return g;
}

double SubValue(const ArchiveEntry& e, const Subproblem& s) {
  const ObjectivePoint f = Normalised(e, s.norm);
  if (s.kind == SubKind::kTchebycheff) {
    const double z = -kUtopiaOffset;
    return std::max(s.weights[0] * (f[0] - z), s.weights[1] * (f[1] - z)) +
           kRho * (s.weights[0] * f[0] + s.weights[1] * f[1]);
  }
  return f[static_cast<std::size_t>(s.objective)];
}

std::pair<double, double> Merit(const ArchiveEntry& e, const Subproblem& s) {
  double violation = e.violation;
  if (s.kind == SubKind::kEpsilon && std::isfinite(violation)) {
    const ObjectivePoint f = Normalised(e, s.norm);
    violation += std::max(0.0, f[static_cast<std::size_t>(1 - s.objective)] - s.epsilon);
  }
  return {violation, SubValue(e, s)};
}

}  // namespace cleggtune::tuning::internal
