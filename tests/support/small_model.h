#pragma once
// A small model trained once on 10 built-in analytic materials, shared by the reconstruction tests.
#include <numbers>

#include "base/rng.h"
#include "brdf/analytic/generator.h"
#include "brdf/model_file.h"
#include "brdf/reconstruction.h"
#include "brdf/training.h"
#include "scratch.h"
#include "shared_data.h"

namespace test {

struct SmallModel {
  std::vector<brdf::analytic::AnalyticMaterial> mats = brdf::analytic::generate_materials(10, 21);
  std::filesystem::path dir = test::scratch_folder("gantry-test", "recon");
  brdf::Model model = [this] {
    std::vector<const brdf::Material*> t;
    for (const auto& m : mats) t.push_back(&m);
    brdf::write_model(dir / "small.model", brdf::train_model(t, {}, {}));
    return brdf::Model::open(dir / "small.model");
  }();
  ~SmallModel() { std::filesystem::remove_all(dir); }
};

inline SmallModel& small() {
  static SmallModel s;
  return s;
}


// n samples of a material at random directions well above the horizon.
inline std::vector<brdf::Sample> samples_of(const brdf::Material& m, int n, std::uint64_t seed) {
  brdf::Rng rng(seed);
  std::vector<brdf::Sample> s;
  while (static_cast<int>(s.size()) < n) {
    const brdf::HalfDiff hd{rng.uniform(0, 1.5), rng.uniform(0, 1.5), rng.uniform(0, std::numbers::pi)};
    const auto c = brdf::normal_cosines(hd);
    if (c.cos_light < 0.05 || c.cos_view < 0.05) continue;
    s.push_back({hd, m.eval(hd), std::nullopt});
  }
  return s;
}


}  // namespace test
