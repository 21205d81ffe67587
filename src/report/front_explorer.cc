// The explorable front (front_explorer.h): the data as JSON, drawn by
// kExplorerScript (front_explorer_script.cc).
#include "cleggtune/report/front_explorer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cleggtune/common/number_format.h"
#include "report/front_explorer_script.h"

namespace cleggtune {
namespace {

// A JSON string literal that is also safe inside <script>: '<' as \u003c,
// so that no "</script>" can end the element.
std::string Json(const std::string& text) {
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

// A number for the script: 6 significant digits, null when not finite.
std::string Num(double v) { return std::isfinite(v) ? Significant(v, 6) : std::string("null"); }

std::string Pairs(const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::string s = "[";
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (i) s += ',';
    s += '[';
    s += Json(pairs[i].first);
    s += ',';
    s += Json(pairs[i].second);
    s += ']';
  }
  s += ']';
  return s;
}

// A signal's values as two characters each of the base-64 alphabet (a
// 12-bit level of the signal's range [-s, s], a plot's resolution in two
// bytes: a 200-interval run of 8 signals is 6 kB); '.' marks a non-finite
// value.
std::string Levels(const std::vector<double>& v, double scale) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve(2 * v.size());
  for (double x : v) {
    if (!std::isfinite(x)) {
      out += "..";
      continue;
    }
    const long q = std::clamp(std::lround((x / scale + 1.0) / 2.0 * 4095.0), 0L, 4095L);
    out += kDigits[q / 64];
    out += kDigits[q % 64];
  }
  return out;
}

std::string Signal(const ThinnedSignal& sig) {
  double scale = 0;
  for (const auto* v : {&sig.lo, &sig.hi})
    for (double x : *v)
      if (std::isfinite(x)) scale = std::max(scale, std::abs(x));
  if (!(scale > 0)) scale = 1;
  std::ostringstream s;
  s << "{\"n\":" << Json(sig.name) << ",\"u\":" << Json(sig.unit) << ",\"L\":" << Num(sig.limit)
    << ",\"s\":" << Num(scale) << ",\"lo\":\"" << Levels(sig.lo, scale) << "\",\"hi\":\"" << Levels(sig.hi, scale)
    << "\"}";
  return s.str();
}

// The names of `pairs` (a table's first column).
std::vector<std::string> Names(const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::vector<std::string> n;
  for (const auto& p : pairs) n.push_back(p.first);
  return n;
}
std::string Strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += Json(v[i]);
  }
  s += ']';
  return s;
}
// pairs as [values] when their names are `names` (the series' shared
// column names, written once), else as [[name, value], ...].
std::string Table(const std::vector<std::pair<std::string, std::string>>& pairs, const std::vector<std::string>* names) {
  if (names && Names(pairs) == *names) {
    std::vector<std::string> values;
    for (const auto& p : pairs) values.push_back(p.second);
    return Strings(values);
  }
  return Pairs(pairs);
}

std::string Response(const ThinnedResponse& r) {
  std::ostringstream s;
  s << "{\"t0\":" << Num(r.t0) << ",\"t1\":" << Num(r.t1) << ",\"e\":[";
  for (std::size_t i = 0; i < r.errors.size(); ++i) s << (i ? "," : "") << Signal(r.errors[i]);
  s << "],\"u\":[";
  for (std::size_t i = 0; i < r.inputs.size(); ++i) s << (i ? "," : "") << Signal(r.inputs[i]);
  s << "]}";
  return s.str();
}

std::string DataJson(const std::vector<ExplorerSeries>& series, const ExplorerOptions& o) {
  std::ostringstream s;
  s << "{\"title\":" << Json(o.title) << ",\"x\":" << Json(o.x_label) << ",\"y\":" << Json(o.y_label)
    << ",\"resp\":" << Json(o.response_label) << ",\"help\":" << Json(o.help) << ",\"series\":[";
  for (std::size_t i = 0; i < series.size(); ++i) {
    const ExplorerSeries& f = series[i];
    // The column names the series' points share, once.
    const std::vector<std::string> gn = f.points.empty() ? std::vector<std::string>() : Names(f.points[0].gains);
    const std::vector<std::string> mn = f.points.empty() ? std::vector<std::string>() : Names(f.points[0].metrics);
    s << (i ? ",\n" : "\n") << "{\"key\":" << Json(f.key) << ",\"name\":" << Json(f.name) << ",\"colour\":"
      << Json(f.colour) << ",\"stair\":" << (f.staircase ? "true" : "false") << ",\"square\":"
      << (f.square ? "true" : "false") << ",\"dashed\":" << (f.dashed ? "true" : "false")
      << ",\"hidden\":" << (f.hidden ? "true" : "false") << ",\"gn\":" << Strings(gn) << ",\"mn\":" << Strings(mn)
      << ",\"cmd\":" << Json(f.command) << ",\"points\":[";
    for (std::size_t k = 0; k < f.points.size(); ++k) {
      const ExplorerPoint& p = f.points[k];
      s << (k ? ",\n" : "\n") << "{\"x\":" << Num(p.x) << ",\"y\":" << Num(p.y) << ",\"r\":" << p.rank
        << ",\"l\":" << Json(p.label) << (p.marked ? ",\"k\":1" : "") << ",\"g\":" << Table(p.gains, &gn)
        << ",\"m\":" << Table(p.metrics, &mn);
      if (!p.command.empty()) s << ",\"c\":" << Json(p.command);
      if (!p.note.empty()) s << ",\"n\":" << Json(p.note);
      if (p.response) s << ",\"t\":" << Response(*p.response);
      s << "}";
    }
    s << "]}";
  }
  s << "]}";
  return s.str();
}

std::string Attr(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string FrontExplorerHtml(const std::vector<ExplorerSeries>& series, const ExplorerOptions& o) {
  const std::string id = Attr(o.id);
  std::ostringstream s;
  s << "<div class=\"cg-explorer\" id=\"" << id << "\" data-explorer=\"" << id << "\">\n"
    << "<noscript>" << (o.fallback_html.empty() ? "<p>The interactive figure needs JavaScript.</p>" : o.fallback_html)
    << "</noscript>\n"
    << "<script type=\"application/json\" id=\"" << id << "-data\">" << DataJson(series, o) << "</script>\n"
    << "<script>" << internal::kExplorerScript << "</script>\n</div>\n";
  return s.str();
}

}  // namespace cleggtune
