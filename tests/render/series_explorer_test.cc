// The explorable time series' data (render/series_explorer.h), without a
// browser: a long curve is thinned to at most 2 kSeriesColumns + 2 points
// and keeps its peaks, a short one is embedded whole, evenly spaced times
// are written as t0/dt/n, text cannot end the script element, and a trace
// of the wrong length or without a legend entry is refused.
#include "cleggtune/render/series_explorer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace cleggtune {
namespace {

using nlohmann::json;

// The figure's JSON, parsed back from the fragment.
json Data(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "-data\">";
  const std::size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const std::size_t b = a + open.size();
  return json::parse(html.substr(b, html.find("</script>", b) - b));
}

SeriesFigure Figure(int n, double dt) {
  SeriesFigure f;
  f.legend = {{"y", "y </script>", "#000", SeriesLegendEntry::Style::kLine, false}};
  SeriesPanel p;
  p.key = "p";
  p.traces = {{"y", {}, {}}};
  for (int k = 0; k < n; ++k) {
    f.t.push_back(k * dt);
    // A slow sine with one spike a sample wide.
    p.traces[0].y.push_back(k == n / 3 ? 5.0 : std::sin(0.001 * k));
  }
  f.panels = {p};
  return f;
}

TEST(SeriesExplorer, ALongCurveIsThinnedAndKeepsItsPeak) {
  const SeriesFigure f = Figure(100000, 0.001);
  const std::vector<std::size_t> keep = ThinTrace(f.t, f.panels[0].traces[0].y);
  EXPECT_LE(keep.size(), 2u * kSeriesColumns + 2);
  EXPECT_GT(keep.size(), 10u);
  EXPECT_NE(std::find(keep.begin(), keep.end(), 100000u / 3), keep.end()) << "the spike was thinned away";
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 99999u);
  const json d = Data(SeriesExplorerHtml(f, {}), "series");
  EXPECT_EQ(d["time"]["n"], 100000);
  EXPECT_DOUBLE_EQ(d["time"]["dt"].get<double>(), 0.001);
  const json& y = d["panels"][0]["traces"][0]["y"];
  EXPECT_EQ(y["v"].get<std::string>().size(), 3 * keep.size());
  EXPECT_DOUBLE_EQ(y["s"].get<double>(), 5.0);  // the scale: the spike
  EXPECT_TRUE(y.contains("i"));
}

TEST(SeriesExplorer, AShortCurveIsEmbeddedWholeAndUnevenTimesAsTheyAre) {
  SeriesFigure f = Figure(2 * kSeriesColumns + 2, 0.01);
  f.t[5] += 0.003;  // no longer evenly spaced
  const std::vector<std::size_t> keep = ThinTrace(f.t, f.panels[0].traces[0].y);
  EXPECT_EQ(keep.size(), f.t.size());
  const std::string html = SeriesExplorerHtml(f, {});
  const json d = Data(html, "series");
  EXPECT_EQ(d["time"]["ts"].size(), f.t.size());
  EXPECT_DOUBLE_EQ(d["time"]["ts"][5].get<double>(), 0.053);
  EXPECT_FALSE(d["panels"][0]["traces"][0]["y"].contains("i"));
  // A name with "</script>" stays inside the data element.
  EXPECT_EQ(html.find("y </script>"), std::string::npos);
  EXPECT_EQ(d["legend"][0]["name"], "y </script>");
}

TEST(SeriesExplorer, ATraceOfTheWrongLengthOrWithoutALegendEntryIsRefused) {
  SeriesFigure f = Figure(10, 0.1);
  f.panels[0].traces[0].y.pop_back();
  EXPECT_THROW(SeriesExplorerHtml(f, {}), std::invalid_argument);
  f = Figure(10, 0.1);
  f.panels[0].traces[0].key = "z";
  EXPECT_THROW(SeriesExplorerHtml(f, {}), std::invalid_argument);
  f = Figure(10, 0.1);
  f.panels[0].limit = 1.0;  // its legend entry "limits" is missing
  EXPECT_THROW(SeriesExplorerHtml(f, {}), std::invalid_argument);
}

}  // namespace
}  // namespace cleggtune
