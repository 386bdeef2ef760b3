// Random numbers that are the same on every platform.
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but
// std::uniform_real_distribution and std::normal_distribution are not (libstdc++
// and libc++ give different numbers). So the variates are made here from the
// engine's raw 64-bit output: a uniform from its top 53 bits, a normal by
// Box-Muller from two uniforms. Same seed, same numbers, on any compiler.
#ifndef SWIMFIT_CORE_RANDOM_HPP_
#define SWIMFIT_CORE_RANDOM_HPP_

#include <cmath>
#include <cstdint>
#include <random>

namespace swimfit {

// Uniform on [0, 1).
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform on [lo, hi).
inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

// Standard normal by Box-Muller; draws exactly two engine outputs, so the
// number of draws per sample is fixed and sample k's variates do not depend
// on what happened in earlier samples.
inline double StandardNormal(std::mt19937_64& rng) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]: log is finite
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// SplitMix64: turns (seed, index) into a well-mixed engine seed, so that
// stream `index` is independent of the others and of how many there are.
inline std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace swimfit

#endif  // SWIMFIT_CORE_RANDOM_HPP_
