#pragma once
// The MERL isotropic BRDF grid (Matusik et al. 2003): 90 x 90 x 180 cells over (theta_h, theta_d, phi_d).
//   theta_h bin i covers [(i/90)^2 * 90 deg, ((i+1)/90)^2 * 90 deg)   (dense near the specular peak)
//   theta_d bin j covers [j deg, (j+1) deg)
//   phi_d   bin k covers [k deg, (k+1) deg), phi_d folded into [0, 180 deg) by reciprocity;
//           phi_d = 180 deg folds to cell 0 (MERL's own reader clamps it to 179 instead).
// Linear order: k + 180 * (j + 90 * i). Every floor lookup adds 1e-9 before flooring so an angle on
// a bin boundary belongs to the bin it starts (13/90*90 = 12.999999999999998 in double).
//
// Cell positions: a cell is represented by the angles at its bin start. Validity (the horizon test),
// cosine weights and decoding of analytic or neural materials all use the bin start.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "brdf/rusinkiewicz.h"

namespace brdf::merl {

inline constexpr int kThetaHBins = 90;
inline constexpr int kThetaDBins = 90;
inline constexpr int kPhiDBins = 180;
inline constexpr std::size_t kCells = std::size_t{kThetaHBins} * kThetaDBins * kPhiDBins;  // 1,458,000
inline constexpr std::size_t kHorizonValidCells = 1111432;  // valid by the bin-start horizon test

struct Cell {
  int theta_h = 0;  // i
  int theta_d = 0;  // j
  int phi_d = 0;    // k
  bool operator==(const Cell&) const = default;
};

std::size_t linear_index(const Cell& c);
Cell cell_of(std::size_t linear);

double theta_h_bin_start_rad(int i);
double theta_d_bin_start_rad(int j);
double phi_d_bin_start_rad(int k);

// Angles at the bin start of a cell.
HalfDiff cell_angles(const Cell& c);

// The cell containing a direction (robust floor; angles clamped into the grid; phi_d folded).
Cell lookup(const HalfDiff& hd);

// Continuous grid coordinates (fractional bin index) of a direction, for interpolation:
// u_h = sqrt(theta_h / 90deg) * 90, u_d = theta_d / 1deg, u_p = folded phi_d / 1deg.
std::array<double, 3> grid_coordinates(const HalfDiff& hd);

// Both light and view strictly above the horizon at the bin start.
bool horizon_valid(const Cell& c);

// Paper eq. 2: cw = max(cos theta_i cos theta_o, c_min), at the bin start.
double cos_weight(const Cell& c, double c_min);

// Light and view vectors (to_light_view of cell_angles) of every cell, by linear index: computed once
// on first use (thread-safe, 70 MB), so that analytic materials decode without trigonometry per cell.
const std::vector<LightView>& cell_light_views();

// The linear indices of all horizon-valid cells, ascending (computed once, thread-safe).
const std::vector<std::uint32_t>& horizon_valid_cells();

}  // namespace brdf::merl
