// The shared pieces of the explorable figures (page_script.h).
#include "cleggtune/render/page_script.h"

#include <cmath>
#include <cstdio>

#include "cleggtune/common/number_format.h"
#include "cleggtune/render/document.h"

namespace cleggtune::page_script {

std::string JsonString(const std::string& text) {
  std::string out(1, '"');
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

std::string JsonNumber(double v) { return std::isfinite(v) ? Significant(v, 6) : std::string("null"); }

std::string Fragment(const std::string& css_class, const std::string& kind, const std::string& id,
                     const std::string& fallback_html, const std::string& data_json, const std::string& script) {
  const std::string i = HtmlEscape(id);
  return "<div class=\"" + css_class + "\" id=\"" + i + "\" data-" + kind + "=\"" + i + "\">\n<noscript>" +
         (fallback_html.empty() ? "<p>The interactive figure needs JavaScript.</p>" : fallback_html) +
         "</noscript>\n<script type=\"application/json\" id=\"" + i + "-data\">" + data_json + "</script>\n<script>" +
         script + "</script>\n</div>\n";
}

const char* const kOpen = R"JS(
(function () {
  var root = document.currentScript.parentNode;
  var D = JSON.parse(document.getElementById(root.id + '-data').textContent);
)JS";

const char* const kDom = R"JS(  var NS = 'http://www.w3.org/2000/svg';
  function el(tag, attrs, parent, text) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function h(tag, attrs, parent, text) {
    var e = document.createElement(tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
)JS";

const char* const kNumbers = R"JS(  function fmt(v) {
    if (v === null || !isFinite(v)) return String(v);
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(1).replace('e+', 'e');
    return String(Number(v.toPrecision(3)));
  }
  function linTics(a, b) {
    var raw = (b - a) / 6;
    if (!(raw > 0)) return [a];
    var mag = Math.pow(10, Math.floor(Math.log10(raw))), n = raw / mag;
    var step = (n < 1.5 ? 1 : n < 3.5 ? 2 : n < 7.5 ? 5 : 10) * mag, out = [];
    for (var v = Math.ceil(a / step) * step; v <= b + 1e-9 * step; v += step) out.push(Math.abs(v) < 1e-9 * step ? 0 : v);
    return out;
  }
)JS";

}  // namespace cleggtune::page_script
