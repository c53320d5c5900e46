#pragma once
// The one conversion between a drive's counts (or a controller's machine units) and an axis's degrees or
// millimetres, used by the drivers and by the emulated devices alike:
//   axis units = home_position + sign (counts - home_counts) / counts_per_unit
#include <cstdint>
#include <optional>

namespace gantry::hw {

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

}  // namespace gantry::hw
