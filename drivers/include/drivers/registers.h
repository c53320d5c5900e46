#pragma once
// Register words and units: 32-bit values over two 16-bit Modbus registers in either word order
// (packed here, not with libmodbus 3.1.6's float setters, which are wrong).
#include <array>
#include <cstdint>
#include <optional>

#include "gantry/hw/count_scale.h"

namespace gantry::drivers {

enum class WordOrder {
  high_first,  // the high word at the lower address (Oriental Motor, most CiA 402 gateways)
  low_first,   // the low word first
};

std::array<std::uint16_t, 2> pack32(std::uint32_t v, WordOrder order);
std::uint32_t unpack32(const std::uint16_t* words, WordOrder order);
inline std::int32_t as_signed(std::uint32_t v) { return static_cast<std::int32_t>(v); }

// The one conversion between counts and axis units (hw/count_scale.h), by its drivers' name.
using CountScale = hw::CountScale;

}  // namespace gantry::drivers
