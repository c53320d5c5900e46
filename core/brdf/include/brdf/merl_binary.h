#pragma once
// MERL `.binary` BRDF files (Matusik et al. 2003): three int32 (90, 90, 180), then 3 x 1,458,000
// float64 in MERL cell order, red block, green block, blue block, little-endian. Stored values are
// in "MERL units": f_r [1/sr] = raw * kMerlScale[channel]. Negative values mark unmeasured cells.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "brdf/merl_grid.h"

namespace brdf {

inline constexpr std::array<double, 3> kMerlScale = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

struct MerlTable {
  std::vector<double> raw;  // 3 * merl::kCells values, channel-major, file units

  MerlTable() : raw(3 * merl::kCells, -1.0) {}
  double raw_at(int channel, std::size_t cell) const { return raw[channel * merl::kCells + cell]; }
  // f_r in 1/sr; negative (unmeasured) cells stay negative.
  double fr(int channel, std::size_t cell) const { return raw_at(channel, cell) * kMerlScale[channel]; }
  bool measured(int channel, std::size_t cell) const { return raw_at(channel, cell) >= 0.0; }
  void set_fr(int channel, std::size_t cell, double fr_per_sr) {
    raw[channel * merl::kCells + cell] = fr_per_sr / kMerlScale[channel];
  }
};

// Throws InputError naming the file and the problem: unreadable, wrong dimensions, truncated,
// oversized, or a non-finite value (with its channel and cell).
MerlTable read_merl_binary(const std::filesystem::path& path);
// The same checks without the payload's values: a regular file, the right size, the right header.
void check_merl_binary(const std::filesystem::path& path);
// The same parse of bytes in memory (`where` names them).
MerlTable parse_merl_binary(const std::string& bytes, const std::string& where);

// Writes exactly the bytes read_merl_binary() accepts; write-then-read is bit-exact.
// Throws InputError for a non-finite value, std::runtime_error if the file cannot be written.
void write_merl_binary(const std::filesystem::path& path, const MerlTable& table);

}  // namespace brdf
