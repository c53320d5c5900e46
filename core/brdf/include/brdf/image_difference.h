#pragma once
// The rendered-image error of a reconstruction: both materials rendered as the paper's Fig. 2 spheres
// (render.h: two directional lights, 8-bit sRGB), compared pixel by pixel over the sphere's disc. A
// pixel's difference is the largest of its three channel differences, in 8-bit levels (0..255).
#include "brdf/material.h"
#include "brdf/render.h"

namespace brdf {

struct ImageDifference {
  double mean_levels = 0;        // mean pixel difference over the disc
  int max_levels = 0;            // largest pixel difference
  double fraction_over_4 = 0;    // fraction of disc pixels off by more than 4 levels
  int pixels = 0;                // disc pixels compared
};

// Two renderings of the same size from render_sphere(). Aborts on mismatched sizes (a programmer error).
ImageDifference image_difference(const Image& estimate, const Image& reference);

// Renders both at `o` and compares them.
ImageDifference sphere_image_difference(const Material& estimate, const Material& reference, const RenderOptions& o);

}  // namespace brdf
