#pragma once
// Sphere renderings for a visual check, as the paper's Fig. 2: an orthographic view of a sphere of the
// material lit by two directional lights, a front light from [1, 1, 1] and a back light from
// [-1, -1, -3] (grazing reflections). Radiance L = sum_l f_r(w_l, w_o) (n . w_l) E_l with E = 1, then
// exposure and the sRGB transfer curve, clamped to 8 bits. Same settings for every image, so a
// reconstruction and its reference can be compared side by side.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "brdf/material.h"

namespace brdf {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel
};

struct RenderOptions {
  int size_px = 256;
  double exposure = 2.0;
};

Image render_sphere(const Material& m, const RenderOptions& o);
Image side_by_side(const std::vector<Image>& images, int gap_px = 4);
// PNG through libpng. Throws std::runtime_error if the file cannot be written.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace brdf
