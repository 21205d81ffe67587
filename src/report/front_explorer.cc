// The explorable front (front_explorer.h): the data as JSON, drawn by
// ExplorerScript() (front_explorer_script.cc).
#include "cleggtune/report/front_explorer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <string>

#include "cleggtune/render/page_script.h"
#include "report/front_explorer_script.h"

namespace cleggtune {
namespace {

// The page's JSON (page_script.h: also safe inside <script>).
std::string Json(const std::string& text) { return page_script::JsonString(text); }
std::string Num(double v) { return page_script::JsonNumber(v); }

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

std::string ShellWord(const std::string& text) {
  bool plain = !text.empty();
  for (char c : text)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || std::string("-_./+=:,").find(c) != std::string::npos);
  if (plain) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string PickCommandTemplate(const std::string& results_dir, const std::string& controller) {
  return "cleggtune pick " + ShellWord(results_dir) + " --controller " + ShellWord(controller) +
         " --rank {rank} --out picked.yaml";
}

std::string FrontExplorerHtml(const std::vector<ExplorerSeries>& series, const ExplorerOptions& o) {
  return page_script::Fragment("cg-explorer", "explorer", o.id, o.fallback_html, DataJson(series, o),
                               internal::ExplorerScript());
}

}  // namespace cleggtune
