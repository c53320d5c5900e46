#pragma once
// A small deterministic random generator (SplitMix64, Steele et al. 2014) with distributions of our own,
// so that a seed gives the same numbers with every compiler and standard library.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace brdf {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  // The generator `outputs` draws later: SplitMix64's state advances by one constant per draw.
  Rng(std::uint64_t seed, std::uint64_t outputs) : state_(seed + outputs * kGamma) {}

  std::uint64_t next_u64() {
    std::uint64_t z = (state_ += kGamma);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-64 * n).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(next_u64()) * n) >> 64);
  }

 private:
  static constexpr std::uint64_t kGamma = 0x9E3779B97F4A7C15ull;
  std::uint64_t state_;
};

// Standard normal (Box and Muller 1958), the cosine branch of one pair of uniforms.
inline double standard_normal(Rng& rng) {
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace brdf
