#pragma once
// Small helpers shared by the simulated devices.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "base/rng.h"

namespace gantry::sim {

// printf-style formatting of up to three numbers into a device message.
inline std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Standard normal variates by the Box-Muller transform, both of each pair used.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  // The same sequence from its `pairs`-th pair on (each pair takes two uniforms).
  Gaussian(std::uint64_t seed, std::uint64_t pairs) : rng_(seed, 2 * pairs) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - rng_.uniform(), u2 = rng_.uniform();
    const double r = std::sqrt(-2 * std::log(u1));
    spare_ = r * std::sin(2 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  brdf::Rng rng_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace gantry::sim
