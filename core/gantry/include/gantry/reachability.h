#pragma once
// The MERL cells a gantry can measure (MASK.bin for the direction optimiser) and the nearest
// reachable substitute of a direction it cannot.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "gantry/pose_planner.h"

namespace gantry {

// 1,458,000 bytes in MERL order: 1 = a cell whose bin-start direction is above the horizon, has a
// reachable pose and is not finer than the angular resolution (PosePlanner::measurable). Parallel.
// `cancelled` is asked every few thousand cells; true ends the computation with brdf::Cancelled.
std::vector<std::uint8_t> reachable_mask(const PosePlanner& planner, const std::function<bool()>& cancelled = {});

// The reachable cell nearest to d, in (theta_h, theta_d, phi_d sin theta_d) degrees; nullopt if the
// mask is empty.
std::optional<std::uint32_t> nearest_reachable_cell(const std::vector<std::uint8_t>& mask, const brdf::HalfDiff& d);

}  // namespace gantry
