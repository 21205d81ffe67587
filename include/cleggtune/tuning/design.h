// Seeded space-filling designs in the unit box, the starting points of a
// front search.
#pragma once

#include <cstdint>
#include <vector>

namespace cleggtune::tuning {

// The first n points of the d-dimensional Sobol sequence (Joe-Kuo direction
// numbers, Gray-code order) with a random digital shift drawn from `seed`
// (each coordinate's 32 bits XOR-ed with a seeded word), so that different
// seeds give different designs with the same stratification: for n = 2^m,
// every coordinate takes exactly one value in each of the n intervals
// [k/n, (k+1)/n). Supports d <= kSobolMaxDimension; beyond, a Latin
// hypercube is returned.
inline constexpr int kSobolMaxDimension = 10;
std::vector<std::vector<double>> SobolDesign(int n, int d, std::uint64_t seed);

// A Latin hypercube: each coordinate takes one value in each of the n
// intervals [k/n, (k+1)/n), randomly placed and permuted from `seed`.
std::vector<std::vector<double>> LatinHypercube(int n, int d, std::uint64_t seed);

// The designs draw their randomness from common/rng.h (SplitMix64,
// UniformFromBits).

}  // namespace cleggtune::tuning
