// ByteCodec: what one Code function writes it reads back bit for bit
// (doubles as their bit patterns: -0.0, infinities, NaN payloads), sizes
// travel with containers, and a short or long message is an error.
#include "cleggtune/common/byte_codec.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

enum class Colour : std::uint8_t { kRed = 3, kBlue = 200 };

struct Sample {
  double value = 0.0;
  std::string name;
  std::vector<double> series;
  std::vector<bool> flags;
  std::optional<std::vector<std::string>> words;
  std::map<std::string, long> counts;
  Colour colour = Colour::kRed;
  Eigen::Matrix<double, 3, 1> fixed = Eigen::Matrix<double, 3, 1>::Zero();
  Eigen::MatrixXd dynamic;
  std::complex<double> z{0.0, 0.0};
};

void Code(ByteCodec& c, Sample& s) {
  CodeAll(c, s.value, s.name, s.series, s.flags, s.words, s.counts, s.colour, s.fixed, s.dynamic, s.z);
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

TEST(ByteCodec, ReadsBackEveryFieldBitForBit) {
  Sample a;
  // A NaN with a payload: equal bits, though NaN != NaN.
  a.value = std::bit_cast<double>(std::uint64_t{0x7ff8000000012345});
  a.name = std::string("with\0nul, and \"quotes\"", 22);
  a.series = {-0.0, std::numeric_limits<double>::infinity(), 1e-310, 0.1 + 0.2};
  a.flags = {true, false, true};
  a.words = std::vector<std::string>{"", "x"};
  a.counts = {{"LN_COBYLA XTOL_REACHED", 12}, {"GN_DIRECT_L MAXEVAL_REACHED", -3}};
  a.colour = Colour::kBlue;
  a.fixed << 1.0, -2.5, 3e300;
  a.dynamic = Eigen::MatrixXd(2, 3);
  a.dynamic << 1, 2, 3, 4, 5, 6;
  a.z = {0.72, -1e-17};

  const std::string bytes = Encode(a);
  Sample b;
  Decode(bytes, &b);
  EXPECT_EQ(Bits(b.value), Bits(a.value));
  EXPECT_EQ(b.name, a.name);
  ASSERT_EQ(b.series.size(), a.series.size());
  for (std::size_t i = 0; i < a.series.size(); ++i) EXPECT_EQ(Bits(b.series[i]), Bits(a.series[i])) << i;
  EXPECT_TRUE(std::signbit(b.series[0]));
  EXPECT_EQ(b.flags, a.flags);
  EXPECT_EQ(b.words, a.words);
  EXPECT_EQ(b.counts, a.counts);
  EXPECT_EQ(b.colour, Colour::kBlue);
  EXPECT_EQ(b.fixed, a.fixed);
  EXPECT_EQ(b.dynamic.rows(), 2);
  EXPECT_EQ(b.dynamic.cols(), 3);
  EXPECT_EQ(b.dynamic, a.dynamic);
  EXPECT_EQ(Bits(b.z.imag()), Bits(a.z.imag()));

  // Writing the copy gives the same bytes.
  EXPECT_EQ(Encode(b), bytes);
}

TEST(ByteCodec, AnEmptyOptionalAndEmptyContainersReadBackEmpty) {
  Sample a;
  a.series = {1.0};
  const std::string bytes = Encode(a);
  Sample b;
  b.words = std::vector<std::string>{"stale"};
  b.counts = {{"stale", 1}};
  Decode(bytes, &b);
  EXPECT_FALSE(b.words.has_value());
  EXPECT_TRUE(b.counts.empty());
  EXPECT_EQ(b.series, std::vector<double>{1.0});
  EXPECT_EQ(b.dynamic.size(), 0);
}

TEST(ByteCodec, ATruncatedOrOverlongMessageIsAnError) {
  Sample a;
  a.name = "abc";
  a.series = {1, 2, 3};
  const std::string bytes = Encode(a);
  Sample b;
  EXPECT_THROW(Decode(bytes.substr(0, bytes.size() - 1), &b), ByteCodecError);
  EXPECT_THROW(Decode(bytes + "x", &b), ByteCodecError);
  // A size field that claims more than the message holds.
  std::string lying;
  ByteCodec w(&lying);
  std::uint64_t n = 1000;
  Code(w, n);
  std::vector<double> v;
  EXPECT_THROW(Decode(lying, &v), ByteCodecError);
}

}  // namespace
}  // namespace cleggtune
