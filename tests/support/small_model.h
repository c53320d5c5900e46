#pragma once
// A small model trained on 10 built-in analytic materials, shared by the reconstruction tests. Under
// ctest it is trained once per run (the fixture fixture_small_model, tests/support/make_small_model.cpp)
// and opened from $GANTRY_SMALL_MODEL; a test binary run by hand trains its own.
#include <cstdlib>
#include <numbers>

#include "base/rng.h"
#include "brdf/analytic/generator.h"
#include "brdf/model_file.h"
#include "brdf/reconstruction.h"
#include "brdf/training.h"
#include "scratch.h"
#include "shared_data.h"

namespace test {

inline std::vector<brdf::analytic::AnalyticMaterial> small_materials() { return brdf::analytic::generate_materials(10, 21); }

// Trains the small model on `mats` (small_materials()) into `path`.
inline void write_small_model(const std::filesystem::path& path, const std::vector<brdf::analytic::AnalyticMaterial>& mats) {
  std::vector<const brdf::Material*> t;
  for (const auto& m : mats) t.push_back(&m);
  brdf::write_model(path, brdf::train_model(t, {}, {}));
}

struct SmallModel {
  std::vector<brdf::analytic::AnalyticMaterial> mats = small_materials();
  std::filesystem::path dir = test::scratch_folder("gantry-test", "recon");
  brdf::Model model = [this] {
    if (const char* trained = std::getenv("GANTRY_SMALL_MODEL"); trained && std::filesystem::is_regular_file(trained))
      return brdf::Model::open(trained);
    write_small_model(dir / "small.model", mats);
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
