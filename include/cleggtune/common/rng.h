// The one source of seeded randomness that is the same on every platform
// (std:: distributions are not): splitmix64 (Steele, Lea, Flood 2014,
// "Fast splittable pseudorandom number generators"). Used as a generator
// (Sobol scrambles, Latin hypercubes) and as a seed hash (a Monte-Carlo
// draw's generator is seeded from (seed, index)).
#pragma once

#include <cstdint>

namespace cleggtune {

// One step: advances *state by the golden gamma 0x9E3779B97F4A7C15 and
// returns the mixed new state.
constexpr std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// What SplitMix64 returns from state x, leaving x alone: a hash that
// decorrelates nearby seeds (seed, seed + 1, ...).
constexpr std::uint64_t SplitMix64Hash(std::uint64_t x) { return SplitMix64(&x); }

// Uniform in [0, 1) from the top 53 bits of `bits` (every double of the form
// k 2^-53), the same on every standard library.
constexpr double UniformFromBits(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

}  // namespace cleggtune
