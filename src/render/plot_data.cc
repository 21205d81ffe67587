#include "cleggtune/render/plot_data.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace cleggtune {
namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

template <std::size_t D>
using Point = std::array<double, D>;

// Distance from p to the segment [a, b].
template <std::size_t D>
double SegmentDistance(const Point<D>& p, const Point<D>& a, const Point<D>& b) {
  double ab2 = 0, t = 0;
  for (std::size_t i = 0; i < D; ++i) {
    ab2 += (b[i] - a[i]) * (b[i] - a[i]);
    t += (p[i] - a[i]) * (b[i] - a[i]);
  }
  t = ab2 > 0 ? std::clamp(t / ab2, 0.0, 1.0) : 0.0;
  double d2 = 0;
  for (std::size_t i = 0; i < D; ++i) {
    const double q = a[i] + t * (b[i] - a[i]) - p[i];
    d2 += q * q;
  }
  return std::sqrt(d2);
}

// Ramer-Douglas-Peucker over pts[first..last] (inclusive): marks in `keep`
// the points that a polyline within `tolerance` of all of them needs. The
// recursion is an explicit stack (a noisy series would recurse ~n deep).
template <std::size_t D>
void Rdp(const std::vector<Point<D>>& pts, std::size_t first, std::size_t last, double tolerance,
         std::vector<char>* keep) {
  (*keep)[first] = (*keep)[last] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack = {{first, last}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    double worst = -1;
    std::size_t at = a;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double d = SegmentDistance<D>(pts[k], pts[a], pts[b]);
      if (d > worst) worst = d, at = k;
    }
    if (worst > tolerance) {
      (*keep)[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
}

// 1, 2, 5 x 10^e (etc.) within [lo, hi], each rounded to 12 digits so that
// 0.3 reads "0.3", not "0.30000000000000004".
std::vector<double> MantissaTics(double lo, double hi, const std::vector<double>& mantissas) {
  std::vector<double> out;
  const int e0 = static_cast<int>(std::floor(std::log10(lo))) - 1;
  const int e1 = static_cast<int>(std::ceil(std::log10(hi))) + 1;
  for (int e = e0; e <= e1; ++e)
    for (double m : mantissas) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", m * std::pow(10.0, e));
      const double v = std::strtod(buf, nullptr);
      if (v >= lo && v <= hi) out.push_back(v);
    }
  return out;
}


}  // namespace

std::vector<double> LinearTics(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  std::vector<double> out;
  for (double k = std::ceil(lo / step); k * step <= hi * (1 + 1e-12) + 1e-300; k += 1) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", k * step);
    out.push_back(std::strtod(buf, nullptr));
  }
  return out;
}

std::vector<std::size_t> ThinSeries(const std::vector<double>& x, const std::vector<double>& y, const PlotWindow& w,
                                    double tolerance_px) {
  const std::size_t n = std::min(x.size(), y.size());
  const int columns = std::max(1, w.width_px);
  const double xspan = w.x1 > w.x0 ? w.x1 - w.x0 : 1.0;
  const double yspan = w.y1 > w.y0 ? w.y1 - w.y0 : 1.0;
  auto finite = [&](std::size_t k) { return std::isfinite(x[k]) && std::isfinite(y[k]); };

  // 1. The min/max envelope per pixel column.
  std::vector<std::size_t> env;
  std::size_t before = kNone;
  long column = -1;
  std::size_t lo = kNone, hi = kNone;
  auto flush = [&] {
    if (lo == kNone) return;
    env.push_back(std::min(lo, hi));
    if (hi != lo) env.push_back(std::max(lo, hi));
    lo = hi = kNone;
  };
  auto gap = [&](std::size_t k) {
    flush();
    if (!env.empty() && finite(env.back())) env.push_back(k);
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (x[k] < w.x0) {
      before = finite(k) ? k : kNone;
      continue;
    }
    if (before != kNone) {
      env.push_back(before);
      before = kNone;
    }
    if (x[k] > w.x1) {
      flush();
      if (finite(k)) env.push_back(k);
      break;
    }
    if (!finite(k)) {
      gap(k);
      column = -1;
      continue;
    }
    const long c = std::min<long>(columns - 1, static_cast<long>((x[k] - w.x0) / xspan * columns));
    if (c != column) {
      flush();
      column = c;
    }
    if (lo == kNone || y[k] < y[lo]) lo = k;
    if (hi == kNone || y[k] > y[hi]) hi = k;
  }
  flush();
  if (!env.empty() && !finite(env.back())) env.pop_back();

  // 2. Ramer-Douglas-Peucker in pixels, per piece between NaN gaps.
  std::vector<Point<2>> px(env.size());
  for (std::size_t i = 0; i < env.size(); ++i) {
    const std::size_t k = env[i];
    px[i] = {(x[k] - w.x0) / xspan * columns, (y[k] - w.y0) / yspan * std::max(1, w.height_px)};
  }
  std::vector<char> keep(env.size(), 0);
  std::size_t start = 0;
  for (std::size_t i = 0; i <= env.size(); ++i) {
    if (i == env.size() || !finite(env[i])) {
      if (i > start) Rdp<2>(px, start, i - 1, tolerance_px, &keep);
      if (i < env.size()) keep[i] = 1;  // the gap marker
      start = i + 1;
    }
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < env.size(); ++i)
    if (keep[i]) out.push_back(env[i]);
  return out;
}

std::array<double, 2> DataRange(const std::vector<const std::vector<double>*>& ys, const std::vector<double>& x,
                                double x0, double x1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const std::vector<double>* y : ys)
    for (std::size_t k = 0; k < y->size() && k < x.size(); ++k) {
      if (x[k] < x0 || x[k] > x1 || !std::isfinite((*y)[k])) continue;
      lo = std::min(lo, (*y)[k]);
      hi = std::max(hi, (*y)[k]);
    }
  if (!(lo <= hi)) return {0.0, 1.0};
  if (hi == lo) return {lo - 0.5, hi + 0.5};
  return {lo, hi};
}

std::vector<std::size_t> ThinPath(const std::vector<std::array<double, 3>>& p, double rel_tolerance,
                                  std::size_t max_points) {
  std::vector<std::size_t> out;
  if (p.empty()) return out;
  Point<3> lo = p[0], hi = p[0];
  for (const auto& q : p)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], q[i]), hi[i] = std::max(hi[i], q[i]);
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  std::vector<char> keep(p.size(), 0);
  Rdp<3>(p, 0, p.size() - 1, rel_tolerance * diag, &keep);
  for (std::size_t k = 0; k < p.size(); ++k)
    if (keep[k]) out.push_back(k);
  if (max_points >= 2 && out.size() > max_points) {
    const std::size_t stride = (out.size() + max_points - 2) / (max_points - 1);
    std::vector<std::size_t> strided;
    for (std::size_t i = 0; i < out.size(); i += stride) strided.push_back(out[i]);
    if (strided.back() != out.back()) strided.push_back(out.back());
    out = std::move(strided);
  }
  return out;
}

LogAxis FitLogAxis(double data_lo, double data_hi) {
  LogAxis a;
  if (!(data_lo > 0) || !std::isfinite(data_hi) || !std::isfinite(data_lo)) return a;
  if (data_hi < data_lo) std::swap(data_lo, data_hi);
  a.lo = data_lo / 1.1;
  a.hi = data_hi * 1.1;
  std::vector<double> t = MantissaTics(a.lo, a.hi, {1});
  if (t.size() >= 4) {
    // Many decades: every k-th, so that at most eight are labelled.
    const std::size_t stride = (t.size() + 7) / 8;
    for (std::size_t i = 0; i < t.size(); i += stride) a.tics.push_back(t[i]);
    return a;
  }
  for (const std::vector<double>& m : {std::vector<double>{1, 2, 5}, std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}}) {
    t = MantissaTics(a.lo, a.hi, m);
    if (t.size() >= (m.size() == 3 ? 4u : 3u)) {
      a.tics = t;
      return a;
    }
  }
  a.tics = LinearTics(a.lo, a.hi);
  return a;
}

std::string TicText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string GnuplotLogAxis(const std::string& axis, const LogAxis& a) {
  std::string s = "set logscale " + axis + "\nset " + axis + "range [" + TicText(a.lo) + ":" + TicText(a.hi) + "]\n";
  s += "set " + axis + "tics (";
  for (std::size_t i = 0; i < a.tics.size(); ++i)
    s += (i ? ", '" : "'") + TicText(a.tics[i]) + "' " + TicText(a.tics[i]);
  s += ")\nset m" + axis + "tics 1\n";
  return s;
}

}  // namespace cleggtune
