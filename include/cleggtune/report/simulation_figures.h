// The time-response figures of `cleggtune simulate --plot`: every logged run
// of a study on the same axes, one colour per controller.
//
//   errors         e_x, e_y, e_z (m) against t (s), one panel per axis
//   control_norms  ||U|| and ||U_D|| (SI input units: m/s and rad/s) against t
//   resets         the cumulative count of axis resets against t
//
// Disturbance windows are shaded. Long logs are thinned for drawing (the
// smallest and largest value of each of at most kFigureBuckets stretches,
// in time order), so a figure never holds more than 2 kFigureBuckets points
// per curve and its peaks are kept.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/study/simulation_study.h"

namespace cleggtune {

// 1000 stretches: at most ~2000 points per curve, more than a figure's pixel
// columns (a 900-px figure), so nothing visible is lost.
inline constexpr std::size_t kFigureBuckets = 1000;

// The figure names (without extension) in the order SimulationFigures
// returns them.
const std::vector<std::string>& SimulationFigureNames();

// The figures of `result`'s logged runs, stems `dir`/<name> (dir "" for the
// current directory). Runs without a log are left out.
std::vector<Figure> SimulationFigures(const SimulationResult& result, const std::string& dir);

// Thinning for drawing: indices into a series of n values (in increasing
// order) that keep, for each of at most `buckets` consecutive stretches, the
// index of its smallest and of its largest value (in time order; once when
// they coincide), and always the first and last index. All indices when
// n <= 2 buckets.
std::vector<std::size_t> EnvelopeIndices(const std::vector<double>& values, std::size_t buckets);

}  // namespace cleggtune
