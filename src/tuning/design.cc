#include "cleggtune/tuning/design.h"

#include <algorithm>
#include <array>
#include <utility>

#include "cleggtune/common/rng.h"

namespace cleggtune::tuning {
namespace {

// Joe & Kuo (2008), new-joe-kuo-6.21201, dimensions 2..10: degree s of the
// primitive polynomial, its inner coefficients a, initial direction numbers m.
struct DirectionEntry {
  int s;
  unsigned a;
  std::array<unsigned, 5> m;
};
constexpr std::array<DirectionEntry, kSobolMaxDimension - 1> kJoeKuo = {{
    {1, 0, {1, 0, 0, 0, 0}},
    {2, 1, {1, 3, 0, 0, 0}},
    {3, 1, {1, 3, 1, 0, 0}},
    {3, 2, {1, 1, 1, 0, 0}},
    {4, 1, {1, 1, 3, 3, 0}},
    {4, 4, {1, 3, 5, 13, 0}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
}};

constexpr int kBits = 32;

std::array<std::uint32_t, kBits + 1> DirectionNumbers(int dim) {
  std::array<std::uint32_t, kBits + 1> v{};  // v[1..32]
  if (dim == 0) {
    for (int i = 1; i <= kBits; ++i) v[i] = 1u << (kBits - i);
    return v;
  }
  const DirectionEntry& e = kJoeKuo[dim - 1];
  const int s = e.s;
  for (int i = 1; i <= s; ++i) v[i] = e.m[i - 1] << (kBits - i);
  for (int i = s + 1; i <= kBits; ++i) {
    v[i] = v[i - s] ^ (v[i - s] >> s);
    for (int k = 1; k < s; ++k) {
      if ((e.a >> (s - 1 - k)) & 1u) v[i] ^= v[i - k];
    }
  }
  return v;
}

}  // namespace

std::vector<std::vector<double>> SobolDesign(int n, int d, std::uint64_t seed) {
  if (d > kSobolMaxDimension) return LatinHypercube(n, d, seed);
  std::vector<std::vector<double>> points(static_cast<std::size_t>(std::max(n, 0)),
                                          std::vector<double>(static_cast<std::size_t>(d)));
  std::uint64_t state = seed ^ 0x5B0B5EEDull;
  for (int j = 0; j < d; ++j) {
    const auto v = DirectionNumbers(j);
    const auto shift = static_cast<std::uint32_t>(SplitMix64(&state) >> 32);
    std::uint32_t x = 0;
    for (int i = 0; i < n; ++i) {
      if (i > 0) {
        // Gray code: flip the direction number of the lowest zero bit of i-1.
        int c = 1;
        for (unsigned value = static_cast<unsigned>(i - 1); value & 1u; value >>= 1) ++c;
        x ^= v[c];
      }
      // The centre of the finest cell, so no coordinate is exactly 0 or 1.
      points[i][j] = (static_cast<double>(x ^ shift) + 0.5) * 0x1.0p-32;
    }
  }
  return points;
}

std::vector<std::vector<double>> LatinHypercube(int n, int d, std::uint64_t seed) {
  std::vector<std::vector<double>> points(static_cast<std::size_t>(std::max(n, 0)),
                                          std::vector<double>(static_cast<std::size_t>(d)));
  std::uint64_t state = seed ^ 0x1A71Eull;
  std::vector<int> perm(static_cast<std::size_t>(std::max(n, 0)));
  for (int j = 0; j < d; ++j) {
    for (int i = 0; i < n; ++i) perm[i] = i;
    for (int i = n - 1; i > 0; --i) {  // Fisher-Yates
      const int k = static_cast<int>(SplitMix64(&state) % static_cast<std::uint64_t>(i + 1));
      std::swap(perm[i], perm[k]);
    }
    for (int i = 0; i < n; ++i) {
      points[i][j] = (perm[i] + UniformFromBits(SplitMix64(&state))) / n;
    }
  }
  return points;
}

}  // namespace cleggtune::tuning
