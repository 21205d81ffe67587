// The thinning of long series for figures and the fitted log axes
// (render/plot_data.h): bounded point counts with the true extrema kept.
#include "cleggtune/render/plot_data.h"
#include "cleggtune/metrics/metric_catalogue.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

// A 40-s run at Ts = 1e-3 (40 001 samples): a decaying 7 Hz oscillation (far
// faster than a pixel column of an 800-px panel, 50 ms) plus one
// single-sample spike, the kind of peak a naive every-n-th decimation drops.
struct Signal {
  std::vector<double> t, y;
  std::size_t spike = 27345;
  Signal() {
    for (std::size_t k = 0; k <= 40000; ++k) {
      const double tk = 1e-3 * static_cast<double>(k);
      t.push_back(tk);
      y.push_back(0.05 * std::exp(-tk / 10) * std::sin(2 * M_PI * 7 * tk) + 1e-3 * tk);
    }
    y[spike] = 0.3;   // the true maximum
    y[31000] = -0.2;  // the true minimum
  }
};

TEST(ThinSeries, AFortySecondRunIsBoundedAndKeepsItsTrueExtrema) {
  const Signal s;
  PlotWindow w;
  w.x0 = 0;
  w.x1 = 40;
  w.y0 = -0.2;
  w.y1 = 0.3;
  w.width_px = 800;
  w.height_px = 250;
  const std::vector<std::size_t> keep = ThinSeries(s.t, s.y, w);
  // At most two samples per pixel column (+ the edges): <= 1602, far below 40 001.
  EXPECT_LE(keep.size(), 2u * 800u + 2u);
  EXPECT_GT(keep.size(), 100u);  // an oscillation filling its band is not a straight line
  for (std::size_t i = 1; i < keep.size(); ++i) ASSERT_LT(keep[i - 1], keep[i]);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), s.t.size() - 1);
  double lo = 1e9, hi = -1e9;
  for (std::size_t k : keep) lo = std::min(lo, s.y[k]), hi = std::max(hi, s.y[k]);
  EXPECT_EQ(hi, 0.3);
  EXPECT_EQ(lo, -0.2);
  EXPECT_NE(std::find(keep.begin(), keep.end(), s.spike), keep.end());
  // What is dropped is invisible: the smallest and largest sample of every
  // pixel column lies within the tolerance (0.3 px) of the drawn segment
  // between the kept samples around it, in pixel coordinates.
  auto px = [&](std::size_t k) {
    return std::array<double, 2>{s.t[k] / 40.0 * 800, (s.y[k] + 0.2) / 0.5 * 250};
  };
  for (int c = 0; c < 800; ++c) {
    std::size_t kmin = 0, kmax = 0;
    bool any = false;
    for (std::size_t k = static_cast<std::size_t>(c) * 50; k < s.t.size() && k < (c + 1) * 50u; ++k) {
      if (!any || s.y[k] < s.y[kmin]) kmin = k;
      if (!any || s.y[k] > s.y[kmax]) kmax = k;
      any = true;
    }
    for (std::size_t k : {kmin, kmax}) {
      const auto after = std::lower_bound(keep.begin(), keep.end(), k);
      ASSERT_NE(after, keep.end());
      if (*after == k) continue;
      const std::array<double, 2> p = px(k), a = px(*(after - 1)), b = px(*after);
      const double dx = b[0] - a[0], dy = b[1] - a[1];
      const double u = std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      const double d = std::hypot(a[0] + u * dx - p[0], a[1] + u * dy - p[1]);
      EXPECT_LE(d, 0.3 + 1e-9) << "column " << c << ", sample " << k;
    }
  }
}

TEST(ThinSeries, AStraightLineNeedsOnlyItsEnds) {
  std::vector<double> x, y;
  for (int k = 0; k <= 10000; ++k) x.push_back(k * 1e-3), y.push_back(2.0 * k * 1e-3 - 1);
  PlotWindow w;
  w.x0 = 0;
  w.x1 = 10;
  w.y0 = -1;
  w.y1 = 19;
  EXPECT_EQ(ThinSeries(x, y, w), (std::vector<std::size_t>{0, 10000}));
}

TEST(ThinSeries, AZoomKeepsTheSamplesJustOutsideItsWindowAndANanGap) {
  std::vector<double> x, y;
  for (int k = 0; k <= 100; ++k) x.push_back(k), y.push_back(k % 2 ? 1.0 : 0.0);
  y[50] = std::nan("");
  PlotWindow w;
  w.x0 = 40.5;
  w.x1 = 59.5;
  w.width_px = 400;  // wider than the samples: all of them kept
  const std::vector<std::size_t> keep = ThinSeries(x, y, w);
  ASSERT_FALSE(keep.empty());
  EXPECT_EQ(keep.front(), 40u);  // the last sample before the window
  EXPECT_EQ(keep.back(), 60u);   // the first after it
  EXPECT_EQ(std::count(keep.begin(), keep.end(), 50u), 1);  // the gap is kept once: gnuplot breaks the line there
  EXPECT_EQ(keep.size(), 21u);
}

TEST(ThinPath, BoundsA3dPathAndKeepsItsCorners) {
  // A square of side 0.2 m walked in 40 001 samples: its four corners and ends suffice.
  std::vector<std::array<double, 3>> p;
  for (int k = 0; k <= 40000; ++k) {
    const double s = 4.0 * k / 40000.0;  // 0..4 edges
    const int e = std::min(3, static_cast<int>(s));
    const double f = s - e;
    const double xs[] = {f, 1, 1 - f, 0}, ys[] = {0, f, 1, 1 - f};
    p.push_back({0.2 * xs[e], 0.2 * ys[e], 0.5});
  }
  const std::vector<std::size_t> keep = ThinPath(p);
  EXPECT_LE(keep.size(), 8u);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 40000u);
  for (std::size_t corner : {10000u, 20000u, 30000u})
    EXPECT_NE(std::find(keep.begin(), keep.end(), corner), keep.end()) << corner;
}

TEST(FitLogAxis, ANarrowFrontFillsItsAxisWithReadableTics) {
  // A front over IAE 0.0055-0.0105: not the decades 0.001-0.1 gnuplot would pick.
  const LogAxis a = FitLogAxis(0.0055, 0.0105);
  EXPECT_DOUBLE_EQ(a.lo, 0.0055 / 1.1);
  EXPECT_DOUBLE_EQ(a.hi, 0.0105 * 1.1);
  EXPECT_LT(a.hi / a.lo, 2.5);
  ASSERT_GE(a.tics.size(), 3u);
  for (double t : a.tics) {
    EXPECT_GE(t, a.lo);
    EXPECT_LE(t, a.hi);
  }
  EXPECT_NE(std::find(a.tics.begin(), a.tics.end(), 0.01), a.tics.end());
  // Tics at 1..9 x 10^-3 (1-2-5 would give only 0.005 and 0.01), labelled as typed.
  EXPECT_NE(GnuplotLogAxis("x", a).find("set xtics ('0.005' 0.005, '0.006' 0.006, '0.007' 0.007, '0.008' 0.008, "
                                        "'0.009' 0.009, '0.01' 0.01)\nset mxtics 1\n"),
            std::string::npos)
      << GnuplotLogAxis("x", a);
  // Four decades or more: the decades themselves.
  EXPECT_EQ(FitLogAxis(1.0, 1e4).tics, (std::vector<double>{1, 10, 100, 1000, 10000}));
}

TEST(MetricLabel, NamesTheUnitOfEachMetric) {
  EXPECT_EQ(MetricLabel("IAE"), "IAE (m·s)");
  EXPECT_EQ(MetricLabel("ISE"), "ISE (m²·s)");
  EXPECT_EQ(MetricLabel("TVu"), "TVu (m/s + rad/s)");
  EXPECT_EQ(MetricLabel("max_error"), "max_error (m)");
  EXPECT_EQ(MetricLabel("resets"), "resets");
}

}  // namespace
}  // namespace cleggtune
