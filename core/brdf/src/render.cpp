#include "brdf/render.h"

#include <png.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/output_file.h"

namespace brdf {
namespace {

double srgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

}  // namespace

Image render_sphere(const Material& m, const RenderOptions& o) {
  m.prepare();  // errors here, not in the parallel loop
  Image img;
  img.width = img.height = o.size_px;
  img.rgb.assign(static_cast<std::size_t>(3 * o.size_px * o.size_px), 0);
  const Eigen::Vector3d lights[2] = {Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(-1, -1, -3).normalized()};
  const Eigen::Vector3d view(0, 0, 1);
#pragma omp parallel for schedule(dynamic, 4)
  for (int py = 0; py < o.size_px; ++py)
    for (int px = 0; px < o.size_px; ++px) {
      const double x = (px + 0.5) / o.size_px * 2 - 1, y = 1 - (py + 0.5) / o.size_px * 2;
      const double r2 = x * x + y * y;
      if (r2 >= 1.0) continue;
      const Eigen::Vector3d n(x, y, std::sqrt(1 - r2));
      // A tangent frame at n (any: the BRDF is isotropic).
      const Eigen::Vector3d t = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
      const Eigen::Vector3d b = n.cross(t);
      auto local = [&](const Eigen::Vector3d& w) { return Eigen::Vector3d(w.dot(t), w.dot(b), w.dot(n)); };
      const Eigen::Vector3d wo = local(view);
      Rgb radiance{0, 0, 0};
      for (const auto& l : lights) {
        const Eigen::Vector3d wi = local(l);
        if (wi.z() <= 0 || wo.z() <= 0) continue;
        const Rgb f = m.eval(from_light_view(wi, wo).hd);
        for (int c = 0; c < 3; ++c) radiance[c] += std::max(f[c], 0.0) * wi.z();
      }
      for (int c = 0; c < 3; ++c)
        img.rgb[static_cast<std::size_t>(3 * (py * o.size_px + px) + c)] =
            static_cast<std::uint8_t>(std::lround(255.0 * srgb(radiance[c] * o.exposure)));
    }
  return img;
}

Image side_by_side(const std::vector<Image>& images, int gap_px) {
  Image out;
  for (const auto& i : images) {
    out.width += i.width + (out.width ? gap_px : 0);
    out.height = std::max(out.height, i.height);
  }
  out.rgb.assign(static_cast<std::size_t>(3 * out.width * out.height), 255);
  int x0 = 0;
  for (const auto& i : images) {
    for (int y = 0; y < i.height; ++y)
      std::copy_n(&i.rgb[static_cast<std::size_t>(3 * y * i.width)], 3 * i.width,
                  &out.rgb[static_cast<std::size_t>(3 * (y * out.width + x0))]);
    x0 += i.width + gap_px;
  }
  return out;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  p.width = static_cast<png_uint_32>(image.width);
  p.height = static_cast<png_uint_32>(image.height);
  p.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&p, nullptr, &size, 0, image.rgb.data(), 3 * image.width, nullptr))
    throw std::runtime_error(path.string() + ": cannot encode PNG: " + p.message);
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&p, bytes.data(), &size, 0, image.rgb.data(), 3 * image.width, nullptr))
    throw std::runtime_error(path.string() + ": cannot encode PNG: " + p.message);
  bytes.resize(size);
  write_output_file(path, bytes, "PNG image");
}

}  // namespace brdf
