#include "gantryd/truth_material.h"

#include <filesystem>

#include "brdf/analytic/generator.h"
#include "brdf/error.h"
#include "brdf/material_source.h"

namespace gantry::daemon {

std::shared_ptr<const brdf::Material> open_truth_material(const std::string& spec) {
  if (spec.rfind("analytic:", 0) == 0) {
    const std::string rest = spec.substr(9);
    const auto colon = rest.find(':');
    try {
      std::size_t used = 0;
      const int index = std::stoi(rest.substr(0, colon), &used);
      if (used != rest.substr(0, colon).size() || index < 0) throw std::invalid_argument("index");
      std::uint64_t seed = 1;
      if (colon != std::string::npos) {
        seed = std::stoull(rest.substr(colon + 1), &used);
        if (used != rest.size() - colon - 1) throw std::invalid_argument("seed");
      }
      return std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(index, seed));
    } catch (const std::logic_error&) {
      throw brdf::InputError("material \"" + spec + "\": expected analytic:INDEX[:SEED] with whole numbers >= 0");
    }
  }
  if (!std::filesystem::exists(spec))
    throw brdf::InputError("material \"" + spec + "\": no such file (a .binary or .json material, or analytic:INDEX)");
  auto mats = brdf::open_materials({spec});
  mats.front()->prepare();
  return std::shared_ptr<const brdf::Material>(std::move(mats.front()));
}

}  // namespace gantry::daemon
