#include "cleggtune/tuning/pareto.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace cleggtune::tuning {

bool Dominates(const ObjectivePoint& a, const ObjectivePoint& b) {
  return a[0] <= b[0] && a[1] <= b[1] && (a[0] < b[0] || a[1] < b[1]);
}

std::vector<std::size_t> NonDominatedIndices(const std::vector<ObjectivePoint>& points) {
  std::vector<std::size_t> order;
  order.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::isfinite(points[i][0]) && std::isfinite(points[i][1])) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (points[a][0] != points[b][0]) return points[a][0] < points[b][0];
    if (points[a][1] != points[b][1]) return points[a][1] < points[b][1];
    return a < b;
  });
  std::vector<std::size_t> front;
  double best_f2 = std::numeric_limits<double>::infinity();
  for (std::size_t i : order) {
    // Sorted by f1 (ties by f2): a point is dominated iff an earlier one has
    // f2 <= its f2; equal points are dominated by the first of them.
    if (points[i][1] < best_f2) {
      front.push_back(i);
      best_f2 = points[i][1];
    }
  }
  return front;
}

double Normalisation::Scale(int i) const {
  const double range = nadir[i] - ideal[i];
  return range > 0 && std::isfinite(range) ? range : 1.0;
}

ObjectivePoint Normalisation::Apply(const ObjectivePoint& f) const {
  return {(f[0] - ideal[0]) / Scale(0), (f[1] - ideal[1]) / Scale(1)};
}

ObjectivePoint Normalisation::Unapply(const ObjectivePoint& g) const {
  return {ideal[0] + g[0] * Scale(0), ideal[1] + g[1] * Scale(1)};
}

Normalisation NormalisationOf(const std::vector<ObjectivePoint>& points) {
  Normalisation n;
  const std::vector<std::size_t> front = NonDominatedIndices(points);
  if (front.empty()) return n;
  // Sorted by f1 ascending, f2 descending: the extremes are the ends.
  const ObjectivePoint& first = points[front.front()];
  const ObjectivePoint& last = points[front.back()];
  n.ideal = {first[0], last[1]};
  n.nadir = {last[0], first[1]};
  return n;
}

double Hypervolume2D(const std::vector<ObjectivePoint>& points, const ObjectivePoint& reference) {
  std::vector<ObjectivePoint> inside;
  for (const ObjectivePoint& p : points) {
    if (p[0] < reference[0] && p[1] < reference[1]) inside.push_back(p);
  }
  const std::vector<std::size_t> front = NonDominatedIndices(inside);
  double area = 0.0;
  for (std::size_t k = 0; k < front.size(); ++k) {
    const ObjectivePoint& p = inside[front[k]];
    const double next_f1 = k + 1 < front.size() ? inside[front[k + 1]][0] : reference[0];
    area += (next_f1 - p[0]) * (reference[1] - p[1]);
  }
  return area;
}

HypervolumeReport NormalisedHypervolume(const std::vector<ObjectivePoint>& points,
                                        const Normalisation& normalisation, double margin) {
  HypervolumeReport r;
  r.normalisation = normalisation;
  r.reference_normalised = {1.0 + margin, 1.0 + margin};
  r.reference = normalisation.Unapply(r.reference_normalised);
  std::vector<ObjectivePoint> normalised;
  normalised.reserve(points.size());
  for (const ObjectivePoint& p : points) normalised.push_back(normalisation.Apply(p));
  r.hypervolume = Hypervolume2D(normalised, r.reference_normalised);
  return r;
}

std::size_t KneeIndex(const std::vector<ObjectivePoint>& front) {
  if (front.size() < 3) return 0;
  const Normalisation n = NormalisationOf(front);
  const ObjectivePoint a = n.Apply(front.front());
  const ObjectivePoint b = n.Apply(front.back());
  // Signed distance below the chord a-b (positive towards the ideal point).
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double length = std::hypot(dx, dy);
  std::size_t best = 0;
  double best_distance = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < front.size(); ++i) {
    const ObjectivePoint p = n.Apply(front[i]);
    const double distance = length > 0 ? (dy * (p[0] - a[0]) - dx * (p[1] - a[1])) / length : 0.0;
    if (distance > best_distance) {
      best_distance = distance;
      best = i;
    }
  }
  return best;
}

double DominatedShare(const std::vector<ObjectivePoint>& a, const std::vector<ObjectivePoint>& b) {
  if (a.empty()) return 0.0;
  std::size_t dominated = 0;
  for (const ObjectivePoint& p : a) {
    for (const ObjectivePoint& q : b) {
      if (Dominates(q, p)) {
        ++dominated;
        break;
      }
    }
  }
  return static_cast<double>(dominated) / static_cast<double>(a.size());
}

}  // namespace cleggtune::tuning
