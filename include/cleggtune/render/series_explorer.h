// An explorable figure of time series for a self-contained HTML page (no
// network, no library: plain SVG drawn by a small script written here, the
// data embedded in the page): one panel per signal (e.g. per axis, per
// input), all on one time axis.
//  - Zoom the time axis with the wheel over a panel or the +/- buttons, pan
//    by dragging, double-click or "reset" to see the whole run; every panel
//    follows (they share one time view), and each panel's y axis is fitted
//    to the data it shows (the visible series over the visible time).
//  - Click a legend entry to hide or show that series in every panel.
//  - Hover over a panel to read, below the figure, the time and the value of
//    each visible series at that time in its unit (a band: its two edges; the
//    limits: +-L); a click pins that time (a vertical line in every panel).
// The values read are those of the drawn curve (linear between its points).
//
// The data are thinned first, so that a long run stays a small page: a
// curve of more than 2 kSeriesColumns + 2 samples keeps, of each of
// kSeriesColumns equal intervals of the run's time, its smallest and its
// largest sample (the min/max envelope: a peak survives), then only those of
// them a straight line between its neighbours would miss by more than
// kSeriesTolerancePx of a kSeriesColumns x kSeriesRows plot
// (render/plot_data.h ThinSeries): at most 2 kSeriesColumns + 2 points a
// curve (a band: its two edges at the union of the times each keeps, at most
// twice that). So the drawn curve at a time of interval c lies within the
// data of intervals c-1..c+1, moved by at most kSeriesTolerancePx either way;
// zoomed in, the page shows that resolution, not every sample. Each value
// is a level of 18 bits of the curve's range [-s, s] (s its largest
// |value|), three characters; evenly spaced times are written as t0, dt, n.
//
// Elements a test or a page script can select: each panel is
// svg[data-panel="<key>"] with data-view="t0 t1" (the visible time),
// data-y="y0 y1" (its y axis) and data-plot="left right width" (the plot
// area in the SVG's own units); each series in it is
// g[data-series-group="<key>"] (style display:none and data-hidden="1"
// while hidden); each legend entry is [data-legend="<key>"]; the buttons are
// button[data-role="zoom-in" | "zoom-out" | "reset"]; the readout is
// [data-role="readout"] with data-t="<s>" and a td[data-readout="<panel>
// <series>"] per visible series with data-value="<value>" (a band:
// data-lo, data-hi; limits: data-limit).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace cleggtune {

// A legend entry: a series drawn in any number of panels.
struct SeriesLegendEntry {
  enum class Style { kLine, kDashed, kBand, kLimits };
  std::string key;     // data-legend and data-series-group (unique in the figure)
  std::string name;    // legend text and readout label
  std::string colour;  // CSS colour
  Style style = Style::kLine;
  bool hidden = false;  // hidden at first
};

// One series of a panel: values at the figure's times (NaN: a gap).
struct SeriesTrace {
  std::string key;         // its legend entry (kLine / kDashed: y; kBand: [y, y_hi])
  std::vector<double> y;   // the line, or the band's lower edge
  std::vector<double> y_hi;  // the band's upper edge (kBand only)
};

struct SeriesPanel {
  std::string key;    // data-panel (unique in the figure), e.g. "e_x"
  std::string title;  // e.g. "e_x (m)"
  std::string unit;   // of its values, e.g. "m" ("" = none)
  std::vector<SeriesTrace> traces;
  // |signal| <= limit, drawn as dashed lines at +-limit under the legend
  // entry `limit_key` (NaN: none).
  double limit = std::numeric_limits<double>::quiet_NaN();
  std::string limit_key = "limits";
};

struct SeriesFigure {
  std::vector<double> t;  // increasing; every trace has one value per t
  std::string t_label;    // e.g. "t (s from the task start)"
  std::string t_unit = "s";  // of the readout's time
  std::vector<SeriesLegendEntry> legend;
  std::vector<SeriesPanel> panels;
};

struct SeriesExplorerOptions {
  std::string id = "series";  // the element id prefix (unique in the page)
  std::string title;
  std::string help;  // a sentence after the figure's own help
  // Shown where scripts do not run; "" = a sentence saying scripts are needed.
  std::string fallback_html;
};

// The thinning (see above).
inline constexpr int kSeriesColumns = 1000;
inline constexpr int kSeriesRows = 400;
inline constexpr double kSeriesTolerancePx = 0.3;

// The indices of t (increasing) a curve `y` keeps: every one when it has at
// most 2 kSeriesColumns + 2 samples, else the thinned subset.
std::vector<std::size_t> ThinTrace(const std::vector<double>& t, const std::vector<double>& y);

// The figure as an HTML fragment (a <div> with a <script
// type="application/json"> holding the data and the script that draws it at
// once when the fragment is parsed). Several can share a page (each its own
// id). Throws std::invalid_argument when a trace's length is not t's or a
// trace names no legend entry.
std::string SeriesExplorerHtml(const SeriesFigure& figure, const SeriesExplorerOptions& options);

}  // namespace cleggtune
