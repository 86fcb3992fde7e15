// dgsim: deterministic random numbers, byte-identical across compilers and standard libraries.
//
// std::mt19937_64 is fully specified by the C++ standard (its 10000th output is fixed), but the
// std:: distributions are not, so the uniform and normal samplers are written here:
//   Uniform01: the top 53 bits of one 64-bit draw, in [0, 1).
//   Normal:    Marsaglia's polar method (needs only log and sqrt; sqrt is exactly rounded).
// Every noise source draws from its own stream, seeded by SplitMix64(seed, stream name), so adding
// a source or changing one source's sample count never shifts the noise of another.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

#include <Eigen/Core>

namespace dgsim {

// SplitMix64 finalizer (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// FNV-1a of a stream name, to make per-source seeds.
constexpr uint64_t HashName(std::string_view name) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (char ch : name) {
    h ^= static_cast<uint8_t>(ch);
    h *= 0x100000001B3ull;
  }
  return h;
}

class Rng {
 public:
  Rng(uint64_t seed, std::string_view stream) : engine_(SplitMix64(seed ^ HashName(stream))) {}

  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform01() - 1.0;
      v = 2.0 * Uniform01() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  double Normal(double sigma) { return sigma * Normal(); }
  // A vector of independent normals, drawn z first, then y, then x (2-D: y, then x). C++ leaves
  // the order of function arguments unspecified: `Vector3d(Normal(), Normal(), Normal())` drew
  // z first under gcc and x first under clang, so dgsim's outputs depended on the compiler. The
  // order fixed here is gcc's, the one every published figure came from.
  Eigen::Vector3d Normal3(double sigma) {
    const double z = Normal(sigma), y = Normal(sigma), x = Normal(sigma);
    return {x, y, z};
  }
  Eigen::Vector2d Normal2(double sigma) {
    const double y = Normal(sigma), x = Normal(sigma);
    return {x, y};
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace dgsim
