// A Pareto-front figure as standalone SVG markup, written without gnuplot,
// for inline use in an HTML page: every point is a <circle> whose <title>
// (the gains and the objective values) a browser shows on hover, with no
// JavaScript. The axes are fitted to the data (render/plot_data.h
// FitLogAxis when every value is > 0, else a linear axis), so a front that
// spans 0.0055-0.0105 fills the plot rather than a sliver of 0.001-0.1.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace cleggtune {

struct FrontSvgPoint {
  double x = 0, y = 0;
  std::string title;  // shown on hover (plain text; escaped when written)
};

struct FrontSvgSeries {
  std::string name;    // legend text
  std::string colour;  // CSS colour, e.g. "#1f77b4"
  std::vector<FrontSvgPoint> points;  // in increasing x (a front): joined by its attained staircase
  std::optional<std::size_t> highlight;  // index drawn larger (the knee)
  std::vector<FrontSvgPoint> extra;      // drawn as squares, not joined (the configured gains)
};

struct FrontSvgOptions {
  std::string title, x_label, y_label;
  int width = 900, height = 560;
};

// The <svg>...</svg> element (no XML prolog). Points with a non-finite
// coordinate (or <= 0 on a log axis) are left out.
std::string FrontSvg(const std::vector<FrontSvgSeries>& series, const FrontSvgOptions& options);

// `text` with &, <, >, " and ' escaped for XML character data and attributes.
std::string XmlEscape(const std::string& text);

}  // namespace cleggtune
