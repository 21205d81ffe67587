// The explorable figures of validate's report.html (render/series_explorer.h),
// driven in headless Chromium once for the whole file: one real validate
// run on the shipped fixture (studies/validate_inside.yaml, in process, so
// that the test holds the exact series the page thins), its report.html with
// a second figure of known data appended (a sine, a fast oscillation, a band
// and limits: several figures share a page), and one page script that acts
// as a user would (MouseEvent clicks at computed positions, a wheel event, a
// legend click) and writes what the DOM shows after each step into a <pre>.
// Checked: a click at a known time reads back each series' value at that
// time (to the bound the thinning and the pixel give), a legend click hides
// that series in every panel, a zoom on one panel moves every panel's time
// view and refits its y axis, "reset" restores the whole run.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cleggtune/common/output_directory.h"
#include "cleggtune/render/gnuplot.h"
#include "cleggtune/render/series_explorer.h"
#include "cleggtune/validate/validate.h"
#include "test_util/cli_runner.h"

namespace cleggtune {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_util::Output;
using testing_util::ReadText;
using testing_util::RunCommand;

constexpr const char* kChromium = "/usr/bin/chromium";
const fs::path kSource = CLEGGTUNE_SOURCE_DIR;

// The known figure: 10 s at 1 kHz (10001 samples: thinned), a sine of
// 0.5 Hz with a band of +-0.1 around it, a 40-Hz oscillation of amplitude
// 0.2 in a panel of its own, limits +-1.5.
constexpr int kKnownSamples = 10001;
double Sine(double t) { return std::sin(std::numbers::pi * t); }
double Fast(double t) { return 0.2 * std::sin(2 * std::numbers::pi * 40 * t); }

SeriesFigure KnownFigure() {
  SeriesFigure f;
  for (int k = 0; k < kKnownSamples; ++k) f.t.push_back(0.001 * k);
  f.t_label = "t (s)";
  using Style = SeriesLegendEntry::Style;
  f.legend = {{"sine", "sine", "#d62728", Style::kLine, false},
              {"band", "band", "#c6dbef", Style::kBand, false},
              {"fast", "fast", "#1f77b4", Style::kDashed, false},
              {"limits", "limits", "#555555", Style::kLimits, false}};
  SeriesPanel a{"a", "a (V)", "V", {}, 1.5, "limits"};
  SeriesTrace sine{"sine", {}, {}}, band{"band", {}, {}}, fast{"fast", {}, {}};
  for (double t : f.t) {
    sine.y.push_back(Sine(t));
    band.y.push_back(Sine(t) - 0.1);
    band.y_hi.push_back(Sine(t) + 0.1);
    fast.y.push_back(Fast(t));
  }
  a.traces = {band, sine};
  SeriesPanel b{"b", "b (A)", "A", {fast}};
  f.panels = {a, b};
  return f;
}

// The bound of a value read from the drawn curve of (t, y) at time `at`
// (series_explorer.h): the min/max envelope keeps, of each of the 1000
// columns of the run, its extreme samples, so the drawn line at a time of
// column c lies within the data of columns c-1..c+1; the simplification
// moves it by at most 0.3 px of a 1000 x 400 plot, either way; each value is
// a level of 2 s / (2^18 - 1). Returns [lo, hi] the value must lie in.
std::array<double, 2> ReadBound(const std::vector<double>& t, const std::vector<double>& y, double at) {
  const double column = (t.back() - t.front()) / kSeriesColumns;
  const double reach = 2 * column + kSeriesTolerancePx * column;
  double lo = INFINITY, hi = -INFINITY, ymin = INFINITY, ymax = -INFINITY, s = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(y[k])) continue;
    ymin = std::min(ymin, y[k]);
    ymax = std::max(ymax, y[k]);
    s = std::max(s, std::abs(y[k]));
    // The samples in reach and the one on each side of it (the line between them).
    const bool in = std::abs(t[k] - at) <= reach || (k + 1 < t.size() && t[k] < at - reach && t[k + 1] > at - reach) ||
                    (k > 0 && t[k] > at + reach && t[k - 1] < at + reach);
    if (in) {
      lo = std::min(lo, y[k]);
      hi = std::max(hi, y[k]);
    }
  }
  const double e = kSeriesTolerancePx / kSeriesRows * (ymax - ymin) + 2 * s / 262143.0 + 1e-12 * s;
  return {lo - e, hi + e};
}

// The sample-by-sample value at `at` (linear between samples).
double Interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return y.front();
  if (it == t.end()) return y.back();
  const std::size_t k = static_cast<std::size_t>(it - t.begin());
  return y[k - 1] + (at - t[k - 1]) / (t[k] - t[k - 1]) * (y[k] - y[k - 1]);
}

// The page script: every step's DOM state into <pre id="probe">.
constexpr const char* kProbe = R"JS(
(function () {
  var out = {};
  function panels(fig) {
    return Array.prototype.map.call(document.querySelectorAll('#' + fig + ' svg[data-panel]'), function (s) {
      return {key: s.getAttribute('data-panel'), view: s.getAttribute('data-view').split(' ').map(Number),
              y: s.getAttribute('data-y').split(' ').map(Number)};
    });
  }
  function svg(fig, key) { return document.querySelector('#' + fig + ' svg[data-panel="' + key + '"]'); }
  // The client x of time t in a panel (its plot area in SVG units, the SVG drawn scaled).
  function clientX(fig, key, t) {
    var s = svg(fig, key), b = s.getBoundingClientRect(), p = s.getAttribute('data-plot').split(' ').map(Number);
    var v = s.getAttribute('data-view').split(' ').map(Number);
    return b.left + (p[0] + (t - v[0]) / (v[1] - v[0]) * (p[1] - p[0])) * b.width / p[2];
  }
  function pixel(fig, key) {
    var s = svg(fig, key), b = s.getBoundingClientRect(), p = s.getAttribute('data-plot').split(' ').map(Number);
    var v = s.getAttribute('data-view').split(' ').map(Number);
    return (v[1] - v[0]) / ((p[1] - p[0]) * b.width / p[2]);
  }
  function mouse(fig, key, type, t, extra) {
    var s = svg(fig, key), b = s.getBoundingClientRect(), init = {bubbles: true, cancelable: true, view: window,
      clientX: clientX(fig, key, t), clientY: b.top + b.height / 2};
    for (var k in extra) init[k] = extra[k];
    s.dispatchEvent(type === 'wheel' ? new WheelEvent('wheel', init) : new MouseEvent(type, init));
  }
  function readout(fig) {
    var r = document.querySelector('#' + fig + ' [data-role="readout"]'), cells = {};
    Array.prototype.forEach.call(r.querySelectorAll('td[data-readout]'), function (td) {
      var c = {text: td.textContent};
      ['data-value', 'data-lo', 'data-hi', 'data-limit'].forEach(function (a) {
        if (td.hasAttribute(a)) c[a.slice(5)] = Number(td.getAttribute(a));
      });
      cells[td.getAttribute('data-readout')] = c;
    });
    return {t: Number(r.getAttribute('data-t')), cells: cells, time: r.querySelector('[data-role="readout-time"]').textContent};
  }
  function groups(fig, key) {
    return Array.prototype.map.call(document.querySelectorAll('#' + fig + ' g[data-series-group="' + key + '"]'), function (g) {
      return (g.getAttribute('data-hidden') || '0') + ':' + (g.getAttribute('style') || '') + ':' +
        g.closest('svg').getAttribute('data-panel');
    });
  }
  out.ready = [document.getElementById('recording0').getAttribute('data-ready'),
               document.getElementById('known').getAttribute('data-ready')];
  out.home = panels('recording0');
  out.known_home = panels('known');
  // 1. A click at a known time.
  out.pixel = pixel('recording0', 'e_x');
  mouse('recording0', 'e_x', 'click', 15.5);
  out.click = readout('recording0');
  out.known_pixel = pixel('known', 'a');
  mouse('known', 'a', 'click', 2.25);
  out.known_click = readout('known');
  // 2. A legend click hides that series in every panel (and only it).
  document.querySelector('#recording0 [data-legend="band"]').dispatchEvent(new MouseEvent('click', {bubbles: true}));
  out.band = groups('recording0', 'band');
  out.achieved = groups('recording0', 'achieved');
  out.legend_class = document.querySelector('#recording0 [data-legend="band"]').className;
  out.after_hide = readout('recording0');
  out.known_band = groups('known', 'band');
  document.querySelector('#known [data-legend="limits"]').dispatchEvent(new MouseEvent('click', {bubbles: true}));
  out.known_limits = groups('known', 'limits');
  out.known_hidden_limits = panels('known');
  out.known_after_limits = readout('known');
  // 3. The wheel over one panel zooms every panel's time axis about the pointer.
  mouse('recording0', 'u', 'wheel', 30.5, {deltaY: -100});
  out.zoomed = panels('recording0');
  out.known_after_zoom = panels('known');
  document.querySelector('#recording0 [data-role="zoom-in"]').click();
  out.zoomed2 = panels('recording0');
  document.querySelector('#recording0 [data-role="reset"]').click();
  out.reset = panels('recording0');
  var pre = document.createElement('pre');
  pre.id = 'probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
})();
)JS";

class ValidateExplorer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cleggtune-validate-explorer-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    if (!fs::exists(kSource / "tests/data/validate/inside.mcap")) return;
    // One validate run of the shipped example as the CLI makes it (with
    // `plots`, the default, RunValidate keeps the band's per-instant series).
    const ValidateStudy study = LoadValidateStudy((kSource / "studies/validate_inside.yaml").string());
    result_ = new ValidateResult(RunValidate(study));
    OutputDirectory out = OutputDirectory::Open((*dir_ / "out").string(), "validate");
    WriteValidate(out, *result_);
    html_ = new std::string(ReadText(*dir_ / "out/report.html"));
    if (!fs::exists(kChromium)) return;
    SeriesExplorerOptions o;
    o.id = "known";
    const std::string page = *html_;
    const std::size_t body = page.rfind("</body>");
    const fs::path file = *dir_ / "probe.html";
    std::ofstream(file) << page.substr(0, body) << SeriesExplorerHtml(KnownFigure(), o) << "<script>" << kProbe
                        << "</script>\n" << page.substr(body);
    const std::string cmd = std::string("timeout 120 ") + kChromium +
                            " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                            " --disable-background-networking --disable-component-update --disable-sync"
                            " --virtual-time-budget=5000 --user-data-dir='" + (*dir_ / "profile").string() +
                            "' --dump-dom 'file://" + file.string() + "'";
    const Output o2 = RunCommand(cmd, *dir_);
    chromium_err_ = new std::string(o2.code == 0 ? "" : "chromium failed:\n" + o2.err.substr(0, 4000));
    const std::smatch m = [&] {
      std::smatch s;
      static const std::regex pre("<pre id=\"probe\">([^<]*)</pre>");
      std::regex_search(o2.out, s, pre);
      return s;
    }();
    if (m.size() > 1) {
      std::string text = m[1].str();
      for (const auto& [from, to] : {std::pair<std::string, std::string>{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"},
                                     {"&amp;", "&"}})
        for (std::size_t p; (p = text.find(from)) != std::string::npos;) text.replace(p, from.size(), to);
      probe_ = new json(json::parse(text));
    } else if (chromium_err_->empty()) {
      *chromium_err_ = "no probe in the DOM:\n" + o2.out.substr(0, 3000);
    }
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
    delete result_;
    delete html_;
    delete probe_;
    delete chromium_err_;
  }
  void SetUp() override {
    if (!result_) GTEST_SKIP() << "tests/data/validate/inside.mcap is not in this tree";
  }
  static void CheckPage();
  static void CheckClick(const json& P);
  static void CheckLegend(const json& P);
  static void CheckZoom(const json& P);
  // The DOM's record, or a skip (no Chromium) / a failure (Chromium failed).
  const json* Probe() {
    if (!fs::exists(kChromium)) return nullptr;
    EXPECT_TRUE(chromium_err_ && chromium_err_->empty()) << (chromium_err_ ? *chromium_err_ : "");
    EXPECT_TRUE(probe_);
    return probe_;
  }
  static const ValidateSeries& Series() { return result_->logs[0].series; }
  static std::vector<double> Axis(int a, bool predicted) {
    std::vector<double> v;
    for (const auto& e : predicted ? Series().predicted_e : Series().achieved_e) v.push_back(e[a]);
    return v;
  }

  static fs::path* dir_;
  static ValidateResult* result_;
  static std::string* html_;
  static json* probe_;
  static std::string* chromium_err_;
};

fs::path* ValidateExplorer::dir_ = nullptr;
ValidateResult* ValidateExplorer::result_ = nullptr;
std::string* ValidateExplorer::html_ = nullptr;
json* ValidateExplorer::probe_ = nullptr;
std::string* ValidateExplorer::chromium_err_ = nullptr;

// A click at a known time reads each series at that time.
void ValidateExplorer::CheckClick(const json& P) {
  // The time read is the click's, to a pixel.
  const double t = P["click"]["t"];
  EXPECT_NEAR(t, 15.5, P["pixel"].get<double>()) << P["click"]["time"];
  EXPECT_NE(P["click"]["time"].get<std::string>().find("t = 15."), std::string::npos) << P["click"]["time"];
  const std::vector<double>& ts = Series().t;
  ASSERT_GT(ts.size(), 2u * kSeriesColumns + 2) << "the fixture is no longer thinned: the bound below is not tested";
  const auto& cells = P["click"]["cells"];
  for (int a = 0; a < 3; ++a) {
    const std::string axis = std::string("e_") + "xyz"[a];
    for (bool predicted : {false, true}) {
      const std::string key = axis + (predicted ? " predicted" : " achieved");
      ASSERT_TRUE(cells.contains(key)) << key << " in " << cells;
      const double read = cells[key]["value"];
      const std::array<double, 2> b = ReadBound(ts, Axis(a, predicted), t);
      EXPECT_GE(read, b[0]) << key << " at " << t << ": data " << Interpolate(ts, Axis(a, predicted), t);
      EXPECT_LE(read, b[1]) << key << " at " << t << ": data " << Interpolate(ts, Axis(a, predicted), t);
      // In its unit, to 4 significant digits.
      EXPECT_NE(cells[key]["text"].get<std::string>().find(" m"), std::string::npos) << cells[key]["text"];
    }
    // The band: its two edges.
    std::vector<double> lo, hi;
    for (std::size_t k = 0; k < ts.size(); ++k) {
      lo.push_back(Series().band_lo[k][a]);
      hi.push_back(Series().band_hi[k][a]);
    }
    const json& band = cells[axis + " band"];
    const std::array<double, 2> bl = ReadBound(ts, lo, t), bh = ReadBound(ts, hi, t);
    EXPECT_GE(band["lo"].get<double>(), bl[0]) << axis;
    EXPECT_LE(band["lo"].get<double>(), bl[1]) << axis;
    EXPECT_GE(band["hi"].get<double>(), bh[0]) << axis;
    EXPECT_LE(band["hi"].get<double>(), bh[1]) << axis;
  }
  // Each command in its unit.
  std::vector<double> u;
  for (const Input& in : Series().achieved_U) u.push_back(in[0]);
  const std::array<double, 2> bu = ReadBound(ts, u, t);
  EXPECT_GE(cells["u achieved"]["value"].get<double>(), bu[0]);
  EXPECT_LE(cells["u achieved"]["value"].get<double>(), bu[1]);
  EXPECT_NE(cells["u achieved"]["text"].get<std::string>().find(" m/s"), std::string::npos);
  EXPECT_NE(cells["dth2 predicted"]["text"].get<std::string>().find(" rad/s"), std::string::npos);
  EXPECT_FALSE(cells.contains("u limits")) << "the fixture's study has no limits";

  // The known figure: the sine read to the bound, which for a smooth curve
  // is close to exact; the limits read as +-1.5.
  const double tk = P["known_click"]["t"];
  EXPECT_NEAR(tk, 2.25, P["known_pixel"].get<double>());
  const SeriesFigure known = KnownFigure();
  const double sine = P["known_click"]["cells"]["a sine"]["value"];
  const std::array<double, 2> bs = ReadBound(known.t, known.panels[0].traces[1].y, tk);
  EXPECT_GE(sine, bs[0]);
  EXPECT_LE(sine, bs[1]);
  EXPECT_NEAR(sine, Sine(tk), 0.02);
  EXPECT_NEAR(P["known_click"]["cells"]["a band"]["lo"].get<double>(), Sine(tk) - 0.1, 0.02);
  EXPECT_NEAR(P["known_click"]["cells"]["a band"]["hi"].get<double>(), Sine(tk) + 0.1, 0.02);
  EXPECT_EQ(P["known_click"]["cells"]["a limits"]["limit"].get<double>(), 1.5);
  EXPECT_NE(P["known_click"]["cells"]["a sine"]["text"].get<std::string>().find(" V"), std::string::npos);
  const double fast = P["known_click"]["cells"]["b fast"]["value"];
  const std::array<double, 2> bf = ReadBound(known.t, known.panels[1].traces[0].y, tk);
  EXPECT_GE(fast, bf[0]);
  EXPECT_LE(fast, bf[1]);
}

// A legend click hides that series in every panel of its figure, and only there.
void ValidateExplorer::CheckLegend(const json& P) {
  // The band: in the three error panels, each hidden; the lines stay.
  EXPECT_EQ(P["band"], json::array({"1:display:none:e_x", "1:display:none:e_y", "1:display:none:e_z"}));
  ASSERT_EQ(P["achieved"].size(), 8u);
  for (const auto& g : P["achieved"]) EXPECT_EQ(g.get<std::string>().substr(0, 3), "0::") << g;
  EXPECT_EQ(P["legend_class"], "off");
  // The readout no longer shows it.
  EXPECT_TRUE(P["click"]["cells"].contains("e_x band"));
  EXPECT_FALSE(P["after_hide"]["cells"].contains("e_x band"));
  EXPECT_TRUE(P["after_hide"]["cells"].contains("e_x achieved"));
  // The other figure of the page keeps its band.
  EXPECT_EQ(P["known_band"], json::array({"0::a"}));
  // Limits hidden: the y axis is refitted to what stays (the sine and its
  // band, |v| <= 1.1, not the limits at 1.5).
  EXPECT_EQ(P["known_limits"], json::array({"1:display:none:a"}));
  EXPECT_GT(P["known_home"][0]["y"][1].get<double>(), 1.5);
  EXPECT_LT(P["known_hidden_limits"][0]["y"][1].get<double>(), 1.3);
  EXPECT_FALSE(P["known_after_limits"]["cells"].contains("a limits"));
  // The fast oscillation keeps its peaks through the thinning: its panel's
  // axis spans +-0.2 (and 5 % of padding).
  EXPECT_NEAR(P["known_home"][1]["y"][0].get<double>(), -0.22, 1e-3);
  EXPECT_NEAR(P["known_home"][1]["y"][1].get<double>(), 0.22, 1e-3);
}

// A zoom on one panel moves every panel's time view; "reset" restores it.
void ValidateExplorer::CheckZoom(const json& P) {
  const double t0 = Series().t.front(), t1 = Series().t.back();
  ASSERT_EQ(P["home"].size(), 8u);  // e_x, e_y, e_z, u, omega, dth1..dth3
  for (const auto& p : P["home"]) {
    EXPECT_DOUBLE_EQ(p["view"][0].get<double>(), t0) << p["key"];
    EXPECT_DOUBLE_EQ(p["view"][1].get<double>(), t1) << p["key"];
  }
  // The wheel over u at t = 30.5: every panel now shows the same, narrower
  // range (by 1.25) about 30.5.
  const json& z = P["zoomed"];
  const double a = z[0]["view"][0], b = z[0]["view"][1];
  EXPECT_NEAR(b - a, (t1 - t0) / 1.25, 1e-9);
  EXPECT_LT(a, 30.5);
  EXPECT_GT(b, 30.5);
  EXPECT_NEAR((30.5 - a) / (b - a), (30.5 - t0) / (t1 - t0), 0.01);  // the pointer's time stays under it
  for (const auto& p : z) {
    EXPECT_EQ(p["view"], z[0]["view"]) << p["key"];
  }
  // Each y axis fitted to what is visible (the band is hidden by now): the
  // extremes of the achieved and predicted series over the visible time,
  // and 5 % of padding (to the thinning's 0.3 px of 400 and a level).
  for (const json* view : {&z, &P["zoomed2"]}) {
    for (std::size_t i = 0; i < 8; ++i) {
      const json& p = (*view)[i];
      const double v0 = p["view"][0], v1 = p["view"][1];
      double lo = INFINITY, hi = -INFINITY, full_lo = INFINITY, full_hi = -INFINITY;
      for (std::size_t k = 0; k < Series().t.size(); ++k) {
        for (bool predicted : {false, true}) {
          const double y = i < 3 ? (predicted ? Series().predicted_e : Series().achieved_e)[k][static_cast<int>(i)]
                                 : (predicted ? Series().predicted_U : Series().achieved_U)[k][static_cast<int>(i) - 3];
          full_lo = std::min(full_lo, y);
          full_hi = std::max(full_hi, y);
          if (Series().t[k] < v0 || Series().t[k] > v1) continue;
          lo = std::min(lo, y);
          hi = std::max(hi, y);
        }
      }
      const double pad = 0.05 * (hi - lo), tol = 2e-3 * (full_hi - full_lo);
      EXPECT_NEAR(p["y"][0].get<double>(), lo - pad, tol) << p["key"] << " over " << v0 << ".." << v1;
      EXPECT_NEAR(p["y"][1].get<double>(), hi + pad, tol) << p["key"] << " over " << v0 << ".." << v1;
    }
  }
  // The other figure of the page keeps its own view.
  EXPECT_EQ(P["known_after_zoom"][0]["view"], P["known_home"][0]["view"]);
  // "+" zooms again by 1.5 about the middle; "reset" restores the whole run.
  EXPECT_NEAR(P["zoomed2"][7]["view"][1].get<double>() - P["zoomed2"][7]["view"][0].get<double>(), (b - a) / 1.5, 1e-9);
  for (const auto& p : P["reset"]) EXPECT_EQ(p["view"], P["home"][0]["view"]) << p["key"];
}

// The page itself, without a browser: the verdict first, the data embedded
// thinned (at most 2002 points a curve, 4004 a band), nothing loaded from
// elsewhere, report.md unchanged (the static figures, no explorer).
void ValidateExplorer::CheckPage() {
  const std::string& html = *html_;
  const std::size_t verdict = html.find("<strong>Verdict: inside the band</strong>");
  const std::size_t figure = html.find("<div class=\"cg-series\" id=\"recording0\"");
  ASSERT_NE(verdict, std::string::npos);
  ASSERT_NE(figure, std::string::npos);
  EXPECT_LT(verdict, figure);
  EXPECT_LT(html.find("<table>"), figure);  // the metrics' verdict table above the figure
  const std::string open = "<script type=\"application/json\" id=\"recording0-data\">";
  const std::size_t a = html.find(open) + open.size();
  const json data = json::parse(html.substr(a, html.find("</script>", a) - a));
  EXPECT_EQ(data["time"]["n"], Series().t.size());
  ASSERT_EQ(data["panels"].size(), 8u);
  std::size_t thinned = 0;
  for (const auto& p : data["panels"]) {
    for (const auto& tr : p["traces"]) {
      const std::size_t n = tr["y"]["v"].get<std::string>().size() / 3;
      EXPECT_LE(n, tr.contains("hi") ? 4u * kSeriesColumns + 4 : 2u * kSeriesColumns + 2) << p["key"] << " " << tr["key"];
      if (tr["y"].contains("i")) ++thinned;
    }
  }
  EXPECT_EQ(thinned, 3u * 3 + 5u * 2);  // 4000 samples: every curve thinned
  // No src/href but data: URIs and anchors; where scripts do not run, the
  // <noscript> links the static figures beside the page.
  const std::regex ref("(src|href)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[2].str();
    EXPECT_TRUE(v.rfind("data:", 0) == 0 || v.rfind("#", 0) == 0 || v == "figures/log0_error.png" ||
                v == "figures/log0_commands.png")
        << (*it)[0];
  }
  std::string rest = html;
  for (std::size_t p; (p = rest.find("http://www.w3.org/2000/svg")) != std::string::npos;) rest.erase(p, 26);
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
  EXPECT_LT(html.size(), 200u * 1000u);
  const std::string md = ReadText(*dir_ / "out/report.md");
  EXPECT_EQ(md, ValidateReportMarkdown(*result_, GnuplotAvailable() ? "" : "(figures skipped: gnuplot was not found on PATH)"));
  EXPECT_EQ(md.find("cg-series"), std::string::npos);
}

// One test, so that ctest (a process per test) starts one validate run and
// one Chromium for the whole file.
TEST_F(ValidateExplorer, ReportHtmlEmbedsItsDataAndAnswersAClickALegendClickAndAZoom) {
  {
    SCOPED_TRACE("the page");
    CheckPage();
  }
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed (" << kChromium << "): scripts/setup installs it";
  const json* probe = Probe();
  ASSERT_TRUE(probe);
  EXPECT_EQ((*probe)["ready"], json::array({"1", "1"}));
  {
    SCOPED_TRACE("a click at a known time");
    CheckClick(*probe);
  }
  {
    SCOPED_TRACE("a legend click");
    CheckLegend(*probe);
  }
  {
    SCOPED_TRACE("a zoom");
    CheckZoom(*probe);
  }
}

}  // namespace
}  // namespace cleggtune
