#pragma once
// Factories of the geometries, one per file in this folder; only geometry_registry.cpp calls them.
#include <memory>

#include "gantry/geometry.h"

namespace gantry {
std::unique_ptr<Geometry> make_two_arm_spherical();
std::unique_ptr<Geometry> make_goniometer();
std::unique_ptr<Geometry> make_in_plane();
}  // namespace gantry
