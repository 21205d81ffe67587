// An explorable Pareto-front figure for a self-contained HTML page (no
// network, no library: plain SVG drawn by a small script written here, the
// data as JSON in the page). Zoom with the wheel or the +/- buttons, pan by
// dragging, double-click or "reset view" to refit; click a legend entry to
// hide or show its series; click a point to see, in the panel below the
// plot, its gains, its metrics, the command that picks it and its time
// response (the error per axis, each input in its unit against its limit)
// when the point carries one.
//
// The initial view is fitted to the staircase series (the fronts) only: a
// marker of a non-staircase series (the configured gains) outside it is
// drawn at the edge as an arrow with its label, not allowed to squeeze the
// fronts into a corner. Axes are logarithmic when every value of an axis is
// > 0, else linear.
//
// Elements a test or a page script can select: each point is an SVG element
// with data-series="<series key>" and data-rank="<rank>"; each series' group
// is g[data-series-group="<key>"] (style display:none and data-hidden="1"
// while hidden); each legend entry is [data-legend="<key>"]; the panel is
// [data-role="details"] and fills with td[data-gain="<name>"],
// td[data-metric="<name>"] and code[data-role="pick"].
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/sim/thinned_response.h"

namespace cleggtune {

struct ExplorerPoint {
  double x = 0, y = 0;  // plotted; a non-finite value (or <= 0 on a log axis) is left out
  int rank = 0;         // data-rank (e.g. the row of front_<controller>.csv)
  std::string label;    // panel heading, e.g. "SMC+Clegg #12 (knee)"
  bool marked = false;  // drawn larger (the knee)
  // (name, text) pairs shown as they are: the gains exactly as the CSV
  // writes them, the metrics with their units.
  std::vector<std::pair<std::string, std::string>> gains, metrics;
  std::string command;  // shown under the tables ("" = the series' command)
  std::string note;     // a line of the panel, e.g. what the metrics are ("" = none)
  std::optional<ThinnedResponse> response;
};

struct ExplorerSeries {
  std::string key;     // data-series (unique in the figure)
  std::string name;    // legend text
  std::string colour;  // CSS colour
  bool staircase = true;  // a front: joined by its attained staircase, and the view is fitted to it
  bool square = false;    // square markers (e.g. the configured gains), else circles
  bool dashed = false;    // dashed staircase and open circles (e.g. a comparison front)
  bool hidden = false;    // hidden at first (its legend entry shows it)
  // The command of a point without its own, "{rank}" replaced by its rank
  // (written once for the series: a page of a thousand points stays small);
  // "" = none.
  std::string command;
  std::vector<ExplorerPoint> points;
};

// ExplorerSeries::command for the front of `controller` in the results
// directory `results_dir`: `cleggtune pick DIR --controller NAME --rank
// {rank} --out picked.yaml`, each word in single quotes unless it is plain
// (letters, digits and -_./+=:,).
std::string PickCommandTemplate(const std::string& results_dir, const std::string& controller);

struct ExplorerOptions {
  std::string id = "explorer";  // the element id prefix (unique in the page)
  std::string title, x_label, y_label;
  std::string help;  // a sentence after the figure's own help, e.g. what the markers mean
  std::string response_label;  // heading of the time response, e.g. "nominal run (the scenario's plant)"
  // Shown instead of the interactive figure where scripts do not run (e.g.
  // the static FrontSvg); "" = a sentence saying scripts are needed.
  std::string fallback_html;
};

// The figure as an HTML fragment (a <div> with the SVG, the legend, the
// panel, a <script type="application/json"> with the data and the script);
// the script draws it at once when the fragment is parsed, so that a later
// script of the page can click its points. Several fragments can share a
// page (each with its own id).
std::string FrontExplorerHtml(const std::vector<ExplorerSeries>& series, const ExplorerOptions& options);

}  // namespace cleggtune
