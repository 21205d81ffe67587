// splitmix64 against the reference implementation's output (Vigna,
// splitmix64.c, seeded with 0), and the bits-to-[0, 1) map.
#include "cleggtune/common/rng.h"

#include <cstdint>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

TEST(SplitMix64, MatchesTheReferenceSequenceFromSeedZero) {
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64(&state), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(state, 0x9E3779B97F4A7C15ull);
  EXPECT_EQ(SplitMix64(&state), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(SplitMix64(&state), 0x06C45D188009454Full);
  EXPECT_EQ(state, 3 * 0x9E3779B97F4A7C15ull);  // mod 2^64
}

TEST(SplitMix64, HashIsTheFirstOutputAndLeavesItsArgument) {
  const std::uint64_t x = 12345;
  std::uint64_t state = x;
  EXPECT_EQ(SplitMix64Hash(x), SplitMix64(&state));
  EXPECT_EQ(SplitMix64Hash(0), 0xE220A8397B1DCDAFull);
  EXPECT_NE(SplitMix64Hash(1), SplitMix64Hash(2));
  static_assert(SplitMix64Hash(0) == 0xE220A8397B1DCDAFull);  // usable at compile time
}

TEST(UniformFromBits, UsesTheTop53BitsAndStaysBelowOne) {
  EXPECT_EQ(UniformFromBits(0), 0.0);
  EXPECT_EQ(UniformFromBits(0x7FF), 0.0);  // the low 11 bits are dropped
  EXPECT_EQ(UniformFromBits(1ull << 63), 0.5);
  EXPECT_EQ(UniformFromBits(1ull << 11), 0x1.0p-53);
  EXPECT_EQ(UniformFromBits(~0ull), 1.0 - 0x1.0p-53);
}

}  // namespace
}  // namespace cleggtune
