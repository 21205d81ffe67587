#include "cleggtune/tuning/search_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cleggtune::tuning {
namespace {

// 12 significant digits: far below any step the search takes (>= 1e-4 in x),
// and it lets a gain typed in a config (28) survive the trip through x
// (exp(log(28)) = 27.999999999999996), so the configured gains, a front
// point pasted back into a study and its row in evaluations.csv coincide.
double Round12(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", v);
  return std::strtod(buffer, nullptr);
}

}  // namespace

const char* ToString(GainScale scale) { return scale == GainScale::kLog ? "log" : "linear"; }

double GainRange::ToValue(double x) const {
  x = std::clamp(x, 0.0, 1.0);
  // The ends map exactly onto the bounds (no exp/log round-off), so a gain on
  // its bound is written as the bound.
  if (x == 0.0) return min;
  if (x == 1.0) return max;
  const double v = scale == GainScale::kLog ? min * std::exp(x * std::log(max / min))
                                            : min + x * (max - min);
  return std::clamp(Round12(v), min, max);
}

double GainRange::ToScaled(double value) const {
  const double x = scale == GainScale::kLog ? std::log(value / min) / std::log(max / min)
                                            : (value - min) / (max - min);
  return std::clamp(std::isfinite(x) ? x : 0.0, 0.0, 1.0);
}

std::vector<double> SearchSpace::ToValues(const std::vector<double>& x) const {
  std::vector<double> v(gains.size());
  for (std::size_t i = 0; i < gains.size(); ++i) v[i] = gains[i].ToValue(x[i]);
  return v;
}

std::vector<double> SearchSpace::ToScaled(const std::vector<double>& values) const {
  std::vector<double> x(gains.size());
  for (std::size_t i = 0; i < gains.size(); ++i) x[i] = gains[i].ToScaled(values[i]);
  return x;
}

std::vector<std::string> SearchSpace::OnBound(const std::vector<double>& x, double tolerance) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < gains.size() && i < x.size(); ++i) {
    if (x[i] <= tolerance) out.push_back(gains[i].name + "=min");
    else if (x[i] >= 1.0 - tolerance) out.push_back(gains[i].name + "=max");
  }
  return out;
}

}  // namespace cleggtune::tuning
