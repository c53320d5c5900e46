#pragma once
// 32-bit values in an emulated drive's holding registers, the upper word at the lower address (Oriental
// Motor FAQ 0331 for the AZ series; the CiA 402 gateway map, config/drives/, the same; docs/drivers.md).
// The peers' own packing, not the drivers' (drivers/registers.h), so a word-order mistake on either side
// shows in the loopback tests.
#include <cstdint>

namespace gantry::sim::peers {

inline std::uint32_t get32(const std::uint16_t* r, int a) {
  return (static_cast<std::uint32_t>(r[a]) << 16) | static_cast<std::uint32_t>(r[a + 1]);
}
inline void put32(std::uint16_t* r, int a, std::uint32_t v) {
  r[a] = static_cast<std::uint16_t>(v >> 16);
  r[a + 1] = static_cast<std::uint16_t>(v & 0xffffu);
}
inline std::int32_t signed32(std::uint32_t v) { return static_cast<std::int32_t>(v); }

}  // namespace gantry::sim::peers
