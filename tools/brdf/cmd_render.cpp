#include <cstdio>
#include <memory>

#include "brdf/material_source.h"
#include "brdf/render.h"
#include "commands.h"

namespace brdf::cli {
namespace {

struct RenderArgs {
  std::string brdf, reference, out;
  int size = 256;
  double exposure = 2.0;
};

int run_render(const RenderArgs& a) {
  std::vector<std::unique_ptr<Material>> mats = open_materials({a.brdf});  // one at a time: the same
  if (!a.reference.empty()) {                                              // file may be given twice
    auto ref = open_materials({a.reference});
    mats.push_back(std::move(ref.front()));
  }
  const RenderOptions o{a.size, a.exposure};
  std::vector<Image> images;
  for (const auto& m : mats) images.push_back(render_sphere(*m, o));
  write_png(a.out, images.size() == 1 ? images[0] : side_by_side(images));
  std::printf("rendered %s%s%s to %s (%d px, front light [1,1,1], back light [-1,-1,-3])\n", mats[0]->name().c_str(),
              mats.size() > 1 ? " beside " : "", mats.size() > 1 ? mats[1]->name().c_str() : "", a.out.c_str(), a.size);
  return 0;
}

}  // namespace

Action add_render(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  app.add_option("--brdf", a->brdf, "MERL .binary or NBRDF .json to render")->required();
  app.add_option("--reference", a->reference, "A second material rendered to its right");
  app.add_option("--out", a->out, "PNG to write")->required();
  app.add_option("--size", a->size, "Sphere size in pixels")->capture_default_str()->check(CLI::Range(8, 4096));
  app.add_option("--exposure", a->exposure, "Radiance scale before the sRGB curve")->capture_default_str()->check(finite_positive());
  return [a] { return run_render(*a); };
}

}  // namespace brdf::cli
