#pragma once
// The built-in training database: a varied, deterministic set of analytic RGB materials drawn from a
// seed. Classes cycle through matte, plastic, metal, fabric, retro-reflective, metallic paint and satin;
// within a class, colours, roughness, indices and lobe weights are drawn at random. The same (n, seed)
// always gives the same materials, and material i does not depend on n.
#include <cstdint>
#include <vector>

#include "brdf/analytic/material.h"

namespace brdf::analytic {

std::vector<AnalyticMaterial> generate_materials(int n, std::uint64_t seed);

// One material of the database, by its index.
AnalyticMaterial generate_material(int index, std::uint64_t seed);

}  // namespace brdf::analytic
