#pragma once
// core: seeded random numbers, one independent stream per purpose (never the clock).
// The generator is std::mt19937_64 (fully specified by the standard); the conversions to
// uniform and normal numbers are written out here so results do not depend on the library.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace crushlab::core {

enum class RngPurpose : std::uint64_t { Cloud = 1, Packing = 2, Orientation = 3, Defects = 4, Noise = 5, Flaws = 6, NullData = 7, Design = 8, Bootstrap = 9 };

class Rng {
 public:
  Rng(std::uint64_t seed, RngPurpose purpose, std::uint64_t stream = 0)
      : gen_(mix(seed ^ mix(static_cast<std::uint64_t>(purpose) * 0x9E3779B97F4A7C15ULL + stream))) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {                                                            // Box-Muller
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  std::uint64_t next() { return gen_(); }

 private:
  static std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser (Steele, Lea & Flood 2014)
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
  }
  std::mt19937_64 gen_;
};

}  // namespace crushlab::core
