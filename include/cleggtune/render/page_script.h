// Pieces shared by the explorable figures of the HTML reports (the Pareto
// front of report/front_explorer.h, the time series of
// render/series_explorer.h): the data they embed as JSON inside a
// <script> element, and the few script functions both draw with, written
// once here and pasted into each figure's own function scope.
#pragma once

#include <string>

namespace cleggtune::page_script {

// A JSON string literal that is also safe inside <script>: '<', '>' and '&'
// as \u003c, \u003e, \u0026, so that no "</script>" can end the element.
std::string JsonString(const std::string& text);
// A number for a script: 6 significant digits, null when not finite.
std::string JsonNumber(double v);

// A figure's HTML fragment: <div class="`css_class`" id="`id`"
// data-`kind`="`id`"> holding a <noscript> (`fallback_html`, or "" for a
// sentence saying the figure needs JavaScript), <script
// type="application/json" id="`id`-data"> with `data_json`, and <script>
// with `script`, which finds its data by its parent's id.
std::string Fragment(const std::string& css_class, const std::string& kind, const std::string& id,
                     const std::string& fallback_html, const std::string& data_json, const std::string& script);

// Script text. kOpen opens a figure's function scope, `(function () {`,
// with `root` (the fragment's <div>) and `D` (its parsed data); the figure
// closes it. Then function declarations, two-space indented, for the inside:
//  - kDom: NS (the SVG namespace), el(tag, attrs, parent, text) an SVG
//    element, h(tag, attrs, parent, text) an HTML element;
//  - kNumbers: fmt(v) a tic label (3 significant digits, exponent form
//    below 1e-3 and from 1e5 on), linTics(a, b) about six round tics over
//    [a, b] (a step of 1, 2 or 5 x 10^k).
extern const char* const kOpen;
extern const char* const kDom;
extern const char* const kNumbers;

}  // namespace cleggtune::page_script
