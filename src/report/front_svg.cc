#include "cleggtune/report/front_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "cleggtune/render/plot_data.h"

namespace cleggtune {
namespace {

// Pixel coordinates with one decimal: enough for a screen, and the same
// text on every run.
std::string Px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// One axis: data value -> pixel, and the labelled tics.
struct Axis {
  bool log = true;
  double lo = 0, hi = 1;     // drawn range (data units)
  std::vector<double> tics;  // data units
  double p0 = 0, p1 = 1;     // pixels of lo and hi
  double Map(double v) const {
    const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
    const double u = log ? std::log10(v) : v;
    return p0 + (u - a) / (b - a) * (p1 - p0);
  }
  bool Drawable(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

Axis FitAxis(const std::vector<double>& values, double p0, double p1) {
  Axis a;
  a.p0 = p0;
  a.p1 = p1;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool positive = true;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    positive = positive && v > 0;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(lo <= hi)) lo = 1, hi = 10;
  if (positive) {
    // 3 % of the span beyond FitLogAxis's factor 1.1 on each side: a marker
    // at an end of a wide range is not cut by the border.
    const double pad = std::pow(hi / lo, 0.03);
    const LogAxis l = FitLogAxis(lo / pad, hi * pad);
    a.lo = l.lo;
    a.hi = l.hi;
    a.tics = l.tics;
    return a;
  }
  a.log = false;
  const double pad = hi > lo ? 0.05 * (hi - lo) : 0.5;
  a.lo = lo - pad;
  a.hi = hi + pad;
  a.tics = LinearTics(a.lo, a.hi);
  return a;
}

}  // namespace

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string FrontSvg(const std::vector<FrontSvgSeries>& series, const FrontSvgOptions& o) {
  // Plot area: room for the tic labels and axis labels left and below, the
  // legend in its own column on the right (clear of every point).
  const double left = 95, right = o.width - 235.0, top = 45, bottom = o.height - 60.0;
  std::vector<double> xs, ys;
  for (const FrontSvgSeries& s : series)
    for (const auto* pts : {&s.points, &s.extra})
      for (const FrontSvgPoint& p : *pts) xs.push_back(p.x), ys.push_back(p.y);
  const Axis ax = FitAxis(xs, left, right), ay = FitAxis(ys, bottom, top);

  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << o.width << "\" height=\"" << o.height
    << "\" viewBox=\"0 0 " << o.width << " " << o.height
    << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << Px((left + right) / 2) << "\" y=\"25\" text-anchor=\"middle\" font-size=\"14\">"
    << XmlEscape(o.title) << "</text>\n";
  // Grid and tics.
  s << "<g stroke=\"#dddddd\" stroke-width=\"1\">\n";
  for (double t : ax.tics)
    s << "<line x1=\"" << Px(ax.Map(t)) << "\" y1=\"" << Px(top) << "\" x2=\"" << Px(ax.Map(t)) << "\" y2=\""
      << Px(bottom) << "\"/>\n";
  for (double t : ay.tics)
    s << "<line x1=\"" << Px(left) << "\" y1=\"" << Px(ay.Map(t)) << "\" x2=\"" << Px(right) << "\" y2=\""
      << Px(ay.Map(t)) << "\"/>\n";
  s << "</g>\n<rect x=\"" << Px(left) << "\" y=\"" << Px(top) << "\" width=\"" << Px(right - left) << "\" height=\""
    << Px(bottom - top) << "\" fill=\"none\" stroke=\"black\"/>\n<g>\n";
  for (double t : ax.tics)
    s << "<text x=\"" << Px(ax.Map(t)) << "\" y=\"" << Px(bottom + 17) << "\" text-anchor=\"middle\">"
      << TicText(t) << "</text>\n";
  for (double t : ay.tics)
    s << "<text x=\"" << Px(left - 6) << "\" y=\"" << Px(ay.Map(t) + 4) << "\" text-anchor=\"end\">" << TicText(t)
      << "</text>\n";
  s << "</g>\n<text x=\"" << Px((left + right) / 2) << "\" y=\"" << Px(o.height - 18.0)
    << "\" text-anchor=\"middle\">" << XmlEscape(o.x_label + (ax.log ? " (log scale)" : "")) << "</text>\n"
    << "<text transform=\"translate(22," << Px((top + bottom) / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << XmlEscape(o.y_label + (ay.log ? " (log scale)" : "")) << "</text>\n";

  // The series: the staircase of each front, then its points with titles.
  double legend_y = top + 10;
  for (const FrontSvgSeries& f : series) {
    std::vector<const FrontSvgPoint*> pts;
    for (const FrontSvgPoint& p : f.points)
      if (ax.Drawable(p.x) && ay.Drawable(p.y)) pts.push_back(&p);
    if (pts.size() > 1) {
      s << "<path fill=\"none\" stroke=\"" << f.colour << "\" stroke-width=\"1.3\" d=\"M" << Px(ax.Map(pts[0]->x))
        << "," << Px(ay.Map(pts[0]->y));
      for (std::size_t k = 1; k < pts.size(); ++k)
        s << " H" << Px(ax.Map(pts[k]->x)) << " V" << Px(ay.Map(pts[k]->y));
      s << "\"/>\n";
    }
    s << "<g fill=\"" << f.colour << "\">\n";
    for (std::size_t k = 0; k < f.points.size(); ++k) {
      const FrontSvgPoint& p = f.points[k];
      if (!ax.Drawable(p.x) || !ay.Drawable(p.y)) continue;
      const bool big = f.highlight && *f.highlight == k;
      s << "<circle cx=\"" << Px(ax.Map(p.x)) << "\" cy=\"" << Px(ay.Map(p.y)) << "\" r=\"" << (big ? "7" : "3.5")
        << "\"" << (big ? " fill-opacity=\"0.5\" stroke=\"black\"" : "") << "><title>" << XmlEscape(p.title)
        << "</title></circle>\n";
    }
    for (const FrontSvgPoint& p : f.extra) {
      if (!ax.Drawable(p.x) || !ay.Drawable(p.y)) continue;
      s << "<rect x=\"" << Px(ax.Map(p.x) - 5) << "\" y=\"" << Px(ay.Map(p.y) - 5)
        << "\" width=\"10\" height=\"10\" stroke=\"black\"><title>" << XmlEscape(p.title) << "</title></rect>\n";
    }
    s << "</g>\n";
    // Legend entry.
    s << "<circle cx=\"" << Px(right + 20) << "\" cy=\"" << Px(legend_y) << "\" r=\"4\" fill=\"" << f.colour
      << "\"/><text x=\"" << Px(right + 32) << "\" y=\"" << Px(legend_y + 4) << "\">" << XmlEscape(f.name)
      << "</text>\n";
    legend_y += 20;
  }
  s << "<text x=\"" << Px(right + 14) << "\" y=\"" << Px(legend_y + 4)
    << "\" font-size=\"10\" fill=\"#444444\">large: knee; square: configured</text>\n"
    << "<text x=\"" << Px(right + 14) << "\" y=\"" << Px(legend_y + 18)
    << "\" font-size=\"10\" fill=\"#444444\">hover a point for its gains</text>\n</svg>\n";
  return s.str();
}

}  // namespace cleggtune
