// The time-response figures of `cleggtune simulate --plot`: every logged run
// of a study on the same axes, one colour per controller.
//
//   errors         e_x, e_y, e_z (m) against t (s), one panel per axis, and
//                  ||e|| (m) on a log axis; when some runs settle and some do
//                  not (sim/settling.h), the axis panels are fitted to the
//                  runs that settle and the others are clipped, "(does not
//                  settle; clipped)" in the key
//   control_norms  U and U_D split by unit, on log axes: |u| (m/s), the norm
//                  of (omega, dth1..3) (rad/s), the same for U_D
//   resets         the cumulative count of axis resets against t
//   inputs         each input in its own unit (u m/s; omega, dth1..3 rad/s;
//                  the wheel speeds in rad/s when limits.wheel_speed is
//                  given) against its limit (dashed) when there is one
//
// Disturbance windows are shaded. Long logs are thinned for drawing (the
// smallest and largest value of each of at most kFigureBuckets stretches,
// in time order), so a figure never holds more than 2 kFigureBuckets points
// per curve and its peaks are kept.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/study/simulation_study.h"

namespace cleggtune {

// 1000 stretches: at most ~2000 points per curve, more than a figure's pixel
// columns (a 900-px figure), so nothing visible is lost.
inline constexpr std::size_t kFigureBuckets = 1000;

// One panel of the `inputs` figure: a run's input (after the limits) in its
// own unit, and the limit it is held to (none: unset).
struct InputSeries {
  std::string name;  // u, omega, dth1..3, wheel_R, wheel_L
  std::string unit;  // m/s, rad/s
  std::optional<double> limit;
  std::vector<double> values;  // one per logged sample
};
// u, omega, dth1..3 of log.U, then omega_R, omega_L when the scenario has
// wheel limits; each input's limit is its `limits` entry (the smaller with
// the joint limit for a joint).
std::vector<InputSeries> InputSeriesOf(const Scenario& scenario, const RunLog& log);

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
