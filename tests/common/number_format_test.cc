// The number formats: hand-checked strings, and the same text as the
// iostream / printf code each one replaced (reports must not change a byte).
#include "cleggtune/common/number_format.h"

#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::nan("");

std::string StreamSignificant(double v, int digits) {
  std::ostringstream os;
  os << std::setprecision(digits) << v;
  return os.str();
}

std::string StreamFixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

// Values of every magnitude and sign, halfway cases, and the ends of double.
std::vector<double> Values() {
  std::vector<double> v = {0.0,    -0.0,   1.0,     -1.0,    0.5,    1.5,    2.5,     0.125,
                           28.0,   0.1,    1e-5,    1e-4,    9.9999e-5, 123456.0, 1e15, 1e16,
                           1e300,  -1e300, 5e-324,  2.2250738585072014e-308,
                           std::numeric_limits<double>::max(), 27.999999999999996};
  for (int e = -12; e <= 12; ++e) {
    v.push_back(std::pow(10.0, e) * 1.23456789);
    v.push_back(-std::pow(10.0, e) * 9.87654321);
    v.push_back(std::pow(10.0, e) * 0.99999995);
  }
  return v;
}

TEST(Significant, WritesPrintfPercentG) {
  EXPECT_EQ(Significant(0.123456789, 5), "0.12346");
  EXPECT_EQ(Significant(123456.0, 5), "1.2346e+05");
  EXPECT_EQ(Significant(28.0, 5), "28");
  EXPECT_EQ(Significant(1e-5, 3), "1e-05");
  EXPECT_EQ(Significant(0.0001, 3), "0.0001");
  EXPECT_EQ(Significant(-2.5, 7), "-2.5");
  EXPECT_EQ(Significant(kInf, 5), "inf");
  EXPECT_EQ(Significant(-kInf, 5), "-inf");
  EXPECT_EQ(Significant(kNaN, 5), "nan");
}

TEST(Significant, NonFiniteTextReplacesOnlyNanAndInfinity) {
  EXPECT_EQ(Significant(kNaN, 5, "n/a"), "n/a");
  EXPECT_EQ(Significant(kInf, 7, "NaN"), "NaN");
  EXPECT_EQ(Significant(-kInf, 7, "NaN"), "NaN");
  EXPECT_EQ(Significant(0.25, 7, "NaN"), "0.25");
}

TEST(Significant, SameTextAsAnOstreamWithThatPrecision) {
  for (double v : Values())
    for (int digits : {1, 3, 4, 5, 6, 7, 10, 12, 17}) {
      EXPECT_EQ(Significant(v, digits), StreamSignificant(v, digits)) << v << " " << digits;
    }
  for (double v : {kInf, -kInf, kNaN}) EXPECT_EQ(Significant(v, 5), StreamSignificant(v, 5));
}

TEST(AppendSignificant, AppendsToWhatIsThere) {
  std::string s = "t,";
  AppendSignificant(s, 0.01, 10);
  s += ',';
  AppendSignificant(s, -1.0 / 3.0, 10);
  EXPECT_EQ(s, "t,0.01,-0.3333333333");
}

TEST(Fixed, WritesPrintfPercentF) {
  EXPECT_EQ(Fixed(43.549, 2), "43.55");
  EXPECT_EQ(Fixed(0.0, 2), "0.00");
  EXPECT_EQ(Fixed(1.5, 0), "2");
  EXPECT_EQ(Fixed(0.5, 0), "0");  // binary 0.5 exactly: round half to even
  EXPECT_EQ(Fixed(-0.04, 1), "-0.0");
  EXPECT_EQ(Fixed(12.3456, 1), "12.3");
  // Longer than any stack buffer: 301 digits before the point.
  const std::string big = Fixed(1e300, 2);
  EXPECT_EQ(big.size(), 301u + 3u);
  EXPECT_EQ(big.substr(0, 4), "1000");
  EXPECT_EQ(big.substr(big.size() - 3), ".00");
  EXPECT_EQ(Fixed(kNaN, 2, "n/a"), "n/a");
  EXPECT_EQ(Fixed(-kInf, 2, "n/a"), "n/a");
  EXPECT_EQ(Fixed(99.999, 2, "n/a"), "100.00");
}

TEST(Fixed, SameTextAsAFixedOstream) {
  for (double v : Values())
    for (int digits : {0, 1, 2, 4, 5, 7}) EXPECT_EQ(Fixed(v, digits), StreamFixed(v, digits)) << v << " " << digits;
  for (double v : {kInf, -kInf, kNaN}) EXPECT_EQ(Fixed(v, 2), StreamFixed(v, 2));
}

TEST(ShortestRoundTrip, ReadsBackToTheSameBits) {
  EXPECT_EQ(ShortestRoundTrip(0.1), "0.1");
  EXPECT_EQ(ShortestRoundTrip(28.0), "28");
  EXPECT_EQ(ShortestRoundTrip(27.999999999999996), "27.999999999999996");
  EXPECT_EQ(ShortestRoundTrip(1e-7), "1e-07");
  EXPECT_EQ(ShortestRoundTrip(kNaN), "nan");
  EXPECT_EQ(ShortestRoundTrip(kInf), "inf");
  EXPECT_EQ(ShortestRoundTrip(-kInf), "-inf");
  for (double v : Values()) {
    const std::string s = ShortestRoundTrip(v);
    double back = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), back);
    ASSERT_EQ(r.ec, std::errc()) << s;
    EXPECT_EQ(r.ptr, s.data() + s.size()) << s;
    EXPECT_EQ(std::signbit(back), std::signbit(v)) << s;
    EXPECT_EQ(back, v) << s;
    // Shortest: one digit fewer (17 significant at most) would not read back.
    EXPECT_LE(s.size(), StreamSignificant(v, 17).size()) << s;
  }
}

}  // namespace
}  // namespace cleggtune
