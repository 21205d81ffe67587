// What a figure can show: long series thinned to the pixels they are drawn
// on, logarithmic axes fitted to the data with readable tics, and the units
// of the run metrics. Pure functions (no gnuplot): the figure writers of the
// reproduction, the tuning study and the identification share them, and the
// tests check the bounds directly.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace cleggtune {

// The part of the plane a curve is drawn in and its size in pixels.
struct PlotWindow {
  double x0 = 0, x1 = 1;  // the drawn x range
  double y0 = 0, y1 = 1;  // the drawn y range (the data range is enough: wider only makes the thinning stricter)
  int width_px = 800;     // pixel columns of the plot area
  int height_px = 300;    // pixel rows of the plot area
};

// The samples of the curve (x[k], y[k]) to draw in `w` (x increasing):
//  1. in each of the width_px pixel columns of [x0, x1], the sample with the
//     smallest and the one with the largest y, in their time order (the
//     min/max envelope: an oscillation faster than a pixel still fills its
//     band), plus the last sample before x0 and the first after x1 so that
//     the line reaches the plot's edges;
//  2. of these, the Ramer-Douglas-Peucker subset within `tolerance_px`
//     pixels (a straight or smooth stretch needs only its corners).
// At most 2 width_px + 2 indices, increasing. A NaN y breaks the curve: one
// NaN sample is kept per gap, and each piece is thinned on its own.
std::vector<std::size_t> ThinSeries(const std::vector<double>& x, const std::vector<double>& y,
                                    const PlotWindow& w, double tolerance_px = 0.3);

// The smallest and largest finite y over the samples with x in [x0, x1]
// (of several curves); {0, 1} when there is none, widened to a unit range
// around a constant.
std::array<double, 2> DataRange(const std::vector<const std::vector<double>*>& ys, const std::vector<double>& x,
                                double x0, double x1);

// The points of a 3-D path to draw: the Ramer-Douglas-Peucker subset within
// `rel_tolerance` of the path's bounding-box diagonal, then, if still more
// than `max_points`, every n-th of them (and the last). Indices, increasing.
std::vector<std::size_t> ThinPath(const std::vector<std::array<double, 3>>& p, double rel_tolerance = 5e-4,
                                  std::size_t max_points = 2000);

// A log axis over data in [lo, hi] (lo > 0): the range [lo / 1.1, hi x 1.1]
// (gnuplot would round it out to whole decades) and tics that label it:
// decades when they give at least four, else 1-2-5 x 10^k, else 1..9 x 10^k,
// else (a range narrower than a factor of ~2) evenly spaced round values.
struct LogAxis {
  double lo = 1, hi = 10;
  std::vector<double> tics;
};
LogAxis FitLogAxis(double data_lo, double data_hi);

// Evenly spaced round tics over [lo, hi]: a step of 1, 2 or 5 x 10^k giving
// about five of them, each value rounded to 12 significant digits.
std::vector<double> LinearTics(double lo, double hi);

// gnuplot: "set xrange [lo:hi]\nset xtics (...)\n" for `axis` ("x", "y").
std::string GnuplotLogAxis(const std::string& axis, const LogAxis& a);

// Shortest round-trip text of a tic value ("0.005", "20", "1e-05").
std::string TicText(double v);

// The units and labels of the run metrics: metrics/metric_catalogue.h
// (MetricUnit, MetricLabel).

}  // namespace cleggtune
