#include "brdf/image_difference.h"

#include <cstdio>
#include <cstdlib>

namespace brdf {

ImageDifference image_difference(const Image& estimate, const Image& reference) {
  if (estimate.width != reference.width || estimate.height != reference.height ||
      estimate.rgb.size() != reference.rgb.size() || estimate.width != estimate.height) {
    std::fprintf(stderr, "image_difference: images of %dx%d and %dx%d\n", estimate.width, estimate.height,
                 reference.width, reference.height);
    std::abort();
  }
  const int s = estimate.width;
  ImageDifference d;
  long long sum = 0, over = 0;
  for (int py = 0; py < s; ++py)
    for (int px = 0; px < s; ++px) {
      // The disc test of render_sphere().
      const double x = (px + 0.5) / s * 2 - 1, y = 1 - (py + 0.5) / s * 2;
      if (x * x + y * y >= 1.0) continue;
      int diff = 0;
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = static_cast<std::size_t>(3 * (py * s + px) + c);
        diff = std::max(diff, std::abs(int{estimate.rgb[i]} - int{reference.rgb[i]}));
      }
      sum += diff;
      over += diff > 4;
      d.max_levels = std::max(d.max_levels, diff);
      ++d.pixels;
    }
  if (d.pixels > 0) {
    d.mean_levels = static_cast<double>(sum) / d.pixels;
    d.fraction_over_4 = static_cast<double>(over) / d.pixels;
  }
  return d;
}

ImageDifference sphere_image_difference(const Material& estimate, const Material& reference, const RenderOptions& o) {
  return image_difference(render_sphere(estimate, o), render_sphere(reference, o));
}

}  // namespace brdf
