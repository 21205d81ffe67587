// The hand-written front figure of tune's report.html: one <circle> with a
// <title> (the hover text) per point, axes fitted to the data.
#include "cleggtune/report/front_svg.h"

#include <cmath>
#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(FrontSvg, EveryPointHasItsHoverTitleAndLiesInThePlotArea) {
  FrontSvgSeries a;
  a.name = "SMC";
  a.colour = "#1f77b4";
  a.points = {{0.0055, 40, "SMC #1: lambda1 30, kD 0.5"},
              {0.007, 25, "SMC #2: lambda1 20, kD 0.3"},
              {0.0105, 12, "SMC #3: lambda1 <10> & \"kD\" 0.1"}};
  a.highlight = 1;
  a.extra = {{0.009, 30, "SMC configured"}};
  FrontSvgOptions o;
  o.title = "fronts";
  o.x_label = "IAE (m·s)";
  o.y_label = "TVu (m/s + rad/s)";
  const std::string svg = FrontSvg({a}, o);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"900\" height=\"560\"", 0), 0u);
  EXPECT_EQ(Count(svg, "</title></circle>"), 3u);
  EXPECT_EQ(Count(svg, "</title></rect>"), 1u);
  EXPECT_NE(svg.find("<title>SMC #2: lambda1 20, kD 0.3</title>"), std::string::npos);
  // Text is escaped: nothing in a title can break the markup.
  EXPECT_NE(svg.find("<title>SMC #3: lambda1 &lt;10&gt; &amp; &quot;kD&quot; 0.1</title>"), std::string::npos);
  EXPECT_NE(svg.find("IAE (m·s) (log scale)"), std::string::npos);
  // The knee is the large one.
  EXPECT_EQ(Count(svg, "r=\"7\""), 1u);
  // The axes fit the data: the extreme points sit inside the plot area
  // [95, 665] x [45, 500] but near its edges (the range is the data +-10 %).
  const std::regex circle("<circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\" r=\"(3.5|7)\"");
  std::vector<double> cx, cy;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), circle); it != std::sregex_iterator(); ++it) {
    cx.push_back(std::stod((*it)[1]));
    cy.push_back(std::stod((*it)[2]));
  }
  ASSERT_EQ(cx.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(cx[k], 95);
    EXPECT_LT(cx[k], 665);
    EXPECT_GT(cy[k], 45);
    EXPECT_LT(cy[k], 500);
  }
  // The x range is the data's widened by 3 % of its log span and a factor 1.1
  // each side: the first point sits log10(1.1 pad) / log10(hi / lo) of the
  // width from the left edge, the last as far from the right.
  const double pad = std::pow(0.0105 / 0.0055, 0.03);
  const double lo = 0.0055 / pad / 1.1, hi = 0.0105 * pad * 1.1;
  EXPECT_NEAR(cx[0], 95 + 570 * std::log10(1.1 * pad) / std::log10(hi / lo), 0.1);
  EXPECT_NEAR(cx[2], 665 - 570 * std::log10(1.1 * pad) / std::log10(hi / lo), 0.1);
  EXPECT_LT(cy[0], cy[2]);  // the larger TVu is higher up
}

TEST(FrontSvg, NonPositiveValuesGetALinearAxis) {
  FrontSvgSeries a;
  a.name = "x";
  a.colour = "black";
  a.points = {{-1, 0, "a"}, {1, 2, "b"}};
  const std::string svg = FrontSvg({a}, FrontSvgOptions{});
  EXPECT_EQ(svg.find("(log scale)"), std::string::npos);
  EXPECT_EQ(Count(svg, "</title></circle>"), 2u);
}

}  // namespace
}  // namespace cleggtune
