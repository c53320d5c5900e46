#pragma once
// 32-bit values in an emulated drive's holding registers, upper word at the lower address (both
// families emulated here), through the drivers' one packing (drivers/registers.h).
#include <cstdint>

#include "drivers/registers.h"

namespace gantry::sim::peers {

inline std::uint32_t get32(const std::uint16_t* r, int a) { return drivers::unpack32(r + a, drivers::WordOrder::high_first); }
inline void put32(std::uint16_t* r, int a, std::uint32_t v) {
  const auto w = drivers::pack32(v, drivers::WordOrder::high_first);
  r[a] = w[0];
  r[a + 1] = w[1];
}

}  // namespace gantry::sim::peers
