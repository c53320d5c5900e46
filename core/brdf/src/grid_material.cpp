#include "brdf/grid_material.h"

#include "brdf/merl_grid.h"
#include "brdf/model_lookup.h"

namespace brdf {

Rgb GridBlendedMaterial::eval(const HalfDiff& hd) const {
  const auto blend = blend_rows(model_, hd);
  if (!blend) return {0, 0, 0};
  Rgb f{0, 0, 0};
  for (int i = 0; i < blend->count; ++i) {
    const std::size_t cell = model_.cells()[static_cast<std::size_t>(blend->rows[i])];
    const Rgb v = material_.eval(merl::cell_angles(merl::cell_of(cell)));
    for (int c = 0; c < 3; ++c) f[c] += blend->weights[i] * v[c];
  }
  return f;
}

}  // namespace brdf
