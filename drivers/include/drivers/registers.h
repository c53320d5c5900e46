#pragma once
// Register words and units: 32-bit values over two 16-bit Modbus registers in either word order
// (packed here, not with libmodbus 3.1.6's float setters, which are wrong), and the one conversion
// between a drive's counts (or a controller's machine units) and the axis's degrees or millimetres.
#include <array>
#include <cstdint>
#include <optional>

namespace gantry::drivers {

enum class WordOrder {
  high_first,  // the high word at the lower address (Oriental Motor, most CiA 402 gateways)
  low_first,   // the low word first
};

std::array<std::uint16_t, 2> pack32(std::uint32_t v, WordOrder order);
std::uint32_t unpack32(const std::uint16_t* words, WordOrder order);
inline std::int32_t as_signed(std::uint32_t v) { return static_cast<std::int32_t>(v); }

// axis units = home_position + sign (counts - home_counts) / counts_per_unit
struct CountScale {
  double counts_per_unit = 1;   // counts per degree or millimetre, > 0
  int sign = 1;                 // -1 when the drive counts the other way
  double home_counts = 0;       // the drive's position after homing
  double home_position = 0;     // the axis position after homing [deg | mm]

  double to_units(double counts) const { return home_position + sign * (counts - home_counts) / counts_per_unit; }
  double to_counts_exact(double units) const { return home_counts + sign * (units - home_position) * counts_per_unit; }
  // Rounded to whole counts; nullopt outside the signed 32-bit range.
  std::optional<std::int32_t> to_counts(double units) const;
  double units_per_count() const { return 1 / counts_per_unit; }
};

}  // namespace gantry::drivers
