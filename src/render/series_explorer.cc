// The explorable time series (series_explorer.h): the data as JSON, drawn
// by SeriesScript() (series_explorer_script.cc).
#include "cleggtune/render/series_explorer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cleggtune/common/number_format.h"
#include "cleggtune/render/page_script.h"
#include "cleggtune/render/plot_data.h"
#include "render/series_explorer_script.h"

namespace cleggtune {
namespace {

using page_script::JsonNumber;
using page_script::JsonString;

const char* StyleName(SeriesLegendEntry::Style s) {
  switch (s) {
    case SeriesLegendEntry::Style::kDashed: return "dashed";
    case SeriesLegendEntry::Style::kBand: return "band";
    case SeriesLegendEntry::Style::kLimits: return "limits";
    case SeriesLegendEntry::Style::kLine: break;
  }
  return "line";
}

// The times: {"t0", "dt", "n"} when they are evenly spaced (to 1e-9 of the
// step: a controller's instants k Ts), else every time at 9 significant digits.
std::string Times(const std::vector<double>& t) {
  std::ostringstream s;
  const std::size_t n = t.size();
  const double dt = n > 1 ? (t[n - 1] - t[0]) / static_cast<double>(n - 1) : 0.0;
  bool even = n > 1 && dt > 0;
  for (std::size_t k = 0; even && k < n; ++k)
    even = std::abs(t[k] - (t[0] + static_cast<double>(k) * dt)) <= 1e-9 * dt;
  if (even) {
    s << "{\"t0\":" << Significant(t[0], 17) << ",\"dt\":" << Significant(dt, 17) << ",\"n\":" << n << "}";
    return s.str();
  }
  s << "{\"ts\":[";
  for (std::size_t k = 0; k < n; ++k) s << (k ? "," : "") << (std::isfinite(t[k]) ? Significant(t[k], 9) : "null");
  s << "]}";
  return s.str();
}

// A curve: the kept indices (differences from the previous one, comma
// separated; omitted when every sample is kept), its scale s and its values
// as three base-64 characters each, an 18-bit level of [-s, s] ("..." for
// NaN, a gap).
std::string Curve(const std::vector<double>& y, const std::vector<std::size_t>& keep) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  double scale = 0;
  for (std::size_t k : keep)
    if (std::isfinite(y[k])) scale = std::max(scale, std::abs(y[k]));
  if (!(scale > 0)) scale = 1;
  std::string s = "{\"s\":" + Significant(scale, 17);
  if (keep.size() != y.size()) {
    s += ",\"i\":\"";
    std::size_t prev = 0;
    for (std::size_t j = 0; j < keep.size(); ++j) {
      if (j) s += ',';
      s += std::to_string(j ? keep[j] - prev : keep[j]);
      prev = keep[j];
    }
    s += '"';
  }
  s += ",\"v\":\"";
  constexpr long kTop = 64L * 64L * 64L - 1L;
  for (std::size_t k : keep) {
    if (!std::isfinite(y[k])) {
      s += "...";
      continue;
    }
    const long q = std::clamp(std::lround((y[k] / scale + 1.0) / 2.0 * static_cast<double>(kTop)), 0L, kTop);
    s += kDigits[q / 4096];
    s += kDigits[q / 64 % 64];
    s += kDigits[q % 64];
  }
  s += "\"}";
  return s;
}

std::string DataJson(const SeriesFigure& f, const SeriesExplorerOptions& o) {
  std::set<std::string> keys;
  std::ostringstream s;
  s << "{\"title\":" << JsonString(o.title) << ",\"help\":" << JsonString(o.help) << ",\"tl\":" << JsonString(f.t_label)
    << ",\"tu\":" << JsonString(f.t_unit) << ",\"time\":" << Times(f.t) << ",\"legend\":[";
  for (std::size_t i = 0; i < f.legend.size(); ++i) {
    const SeriesLegendEntry& e = f.legend[i];
    keys.insert(e.key);
    s << (i ? "," : "") << "{\"key\":" << JsonString(e.key) << ",\"name\":" << JsonString(e.name)
      << ",\"colour\":" << JsonString(e.colour) << ",\"style\":\"" << StyleName(e.style) << "\",\"hidden\":"
      << (e.hidden ? "true" : "false") << "}";
  }
  s << "],\"panels\":[";
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const SeriesPanel& panel = f.panels[p];
    s << (p ? ",\n" : "\n") << "{\"key\":" << JsonString(panel.key) << ",\"title\":" << JsonString(panel.title)
      << ",\"unit\":" << JsonString(panel.unit) << ",\"L\":" << JsonNumber(panel.limit)
      << ",\"lk\":" << JsonString(panel.limit_key) << ",\"traces\":[";
    if (std::isfinite(panel.limit) && !keys.count(panel.limit_key))
      throw std::invalid_argument("SeriesExplorerHtml: panel " + panel.key + ": no legend entry " + panel.limit_key);
    for (std::size_t k = 0; k < panel.traces.size(); ++k) {
      const SeriesTrace& tr = panel.traces[k];
      if (!keys.count(tr.key))
        throw std::invalid_argument("SeriesExplorerHtml: panel " + panel.key + ": no legend entry " + tr.key);
      if (tr.y.size() != f.t.size() || (!tr.y_hi.empty() && tr.y_hi.size() != f.t.size()))
        throw std::invalid_argument("SeriesExplorerHtml: panel " + panel.key + ", series " + tr.key + ": " +
                                    std::to_string(tr.y.size()) + " values for " + std::to_string(f.t.size()) +
                                    " times");
      std::vector<std::size_t> keep = ThinTrace(f.t, tr.y);
      if (!tr.y_hi.empty()) {
        // A band's two edges at the same times (the union of what each keeps).
        std::vector<std::size_t> hi = ThinTrace(f.t, tr.y_hi), both;
        std::set_union(keep.begin(), keep.end(), hi.begin(), hi.end(), std::back_inserter(both));
        keep = std::move(both);
      }
      s << (k ? ",\n" : "\n") << "{\"key\":" << JsonString(tr.key) << ",\"y\":" << Curve(tr.y, keep);
      if (!tr.y_hi.empty()) s << ",\"hi\":" << Curve(tr.y_hi, keep);
      s << "}";
    }
    s << "]}";
  }
  s << "]}";
  return s.str();
}

}  // namespace

std::vector<std::size_t> ThinTrace(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = std::min(t.size(), y.size());
  std::vector<std::size_t> all(n);
  for (std::size_t k = 0; k < n; ++k) all[k] = k;
  if (n <= 2 * static_cast<std::size_t>(kSeriesColumns) + 2) return all;
  PlotWindow w;
  w.x0 = t.front();
  w.x1 = t[n - 1];
  const std::array<double, 2> r = DataRange({&y}, t, w.x0, w.x1);
  w.y0 = r[0];
  w.y1 = r[1];
  w.width_px = kSeriesColumns;
  w.height_px = kSeriesRows;
  return ThinSeries(t, y, w, kSeriesTolerancePx);
}

std::string SeriesExplorerHtml(const SeriesFigure& figure, const SeriesExplorerOptions& o) {
  return page_script::Fragment("cg-series", "series-explorer", o.id, o.fallback_html, DataJson(figure, o),
                               internal::SeriesScript());
}

}  // namespace cleggtune
