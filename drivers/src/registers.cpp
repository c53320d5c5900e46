#include "drivers/registers.h"

#include <cmath>
#include <limits>

namespace gantry::drivers {

std::array<std::uint16_t, 2> pack32(std::uint32_t v, WordOrder order) {
  const auto hi = static_cast<std::uint16_t>(v >> 16), lo = static_cast<std::uint16_t>(v & 0xffff);
  return order == WordOrder::high_first ? std::array<std::uint16_t, 2>{hi, lo} : std::array<std::uint16_t, 2>{lo, hi};
}

std::uint32_t unpack32(const std::uint16_t* w, WordOrder order) {
  const std::uint32_t a = w[0], b = w[1];
  return order == WordOrder::high_first ? (a << 16) | b : (b << 16) | a;
}

}  // namespace gantry::drivers
