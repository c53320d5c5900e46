#pragma once
// Model quantities (rows of Q, mu, rho_ref, cw) at a measured direction. A gantry never lands exactly on
// a cell's bin start, so rows are interpolated trilinearly in grid coordinates (u_h, u_d, u_p) of
// merl::grid_coordinates(), between the bin starts around the direction; phi_d wraps (180 deg = cell 0),
// theta_h and theta_d clamp at 89. Corners outside the model (below the horizon, unmeasured) are
// dropped and the remaining weights renormalised.
#include <array>
#include <optional>

#include "brdf/merl_grid.h"
#include "brdf/model_file.h"

namespace brdf {

struct RowBlend {
  std::array<std::int32_t, 8> rows{};
  std::array<double, 8> weights{};
  int count = 0;
};

// nullopt if no corner of the direction's grid cell is in the model.
std::optional<RowBlend> blend_rows(const Model& model, const HalfDiff& hd);

// The blend of a single cell (weight 1), for directions snapped to cells. nullopt if not in the model.
std::optional<RowBlend> cell_row(const Model& model, const merl::Cell& cell);

// Interpolated quantities.
struct ModelPoint {
  Eigen::VectorXd q;  // first `components` entries of the Q row
  double mean = 0, reference = 0, cos_weight = 0;
};
ModelPoint model_point(const Model& model, const RowBlend& blend, int components);

}  // namespace brdf
