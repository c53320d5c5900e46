#include "gantryd/engine/truth_material.h"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <type_traits>
#include <variant>

#include "base/error.h"
#include "brdf/analytic/generator.h"
#include "brdf/analytic/samples.h"
#include "brdf/analytic/two_lobe.h"
#include "brdf/material_source.h"

namespace gantry::daemon {

namespace {

double positive(const std::string& spec, const std::string& what, const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::logic_error&) {
    used = 0;
  }
  if (used != v.size() || !(x >= 0.05 && x <= 20))
    throw brdf::InputError("material \"" + spec + "\": " + what + " \"" + v + "\" is not a number in [0.05, 20]");
  return x;
}

// The variations a simulated production part shows (docs/qc.md): "tint=R/G/B" scales the colour of the
// base lobes (the pigment) per channel, "roughness=S" scales every microfacet roughness (the finish).
brdf::analytic::AnalyticMaterial vary(const brdf::analytic::AnalyticMaterial& m, const std::string& spec,
                                      const std::string& modifiers) {
  namespace a = brdf::analytic;
  std::vector<a::Lobe> base = m.base();
  std::optional<a::Coating> coat = m.coating();
  std::size_t at = 0;
  while (at <= modifiers.size()) {
    const std::size_t end = std::min(modifiers.find(',', at), modifiers.size());
    const std::string item = modifiers.substr(at, end - at);
    at = end + 1;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "tint") {
      brdf::Rgb t{};
      std::size_t from = 0;
      for (int c = 0; c < 3; ++c) {
        const std::size_t slash = c < 2 ? value.find('/', from) : value.size();
        if (slash == std::string::npos)
          throw brdf::InputError("material \"" + spec + "\": tint \"" + value + "\" is not R/G/B");
        t[c] = positive(spec, "tint", value.substr(from, slash - from));
        from = slash + 1;
      }
      auto scale = [&](brdf::Rgb& rgb) {
        for (int c = 0; c < 3; ++c) rgb[c] *= t[c];
      };
      for (a::Lobe& l : base)
        std::visit([&](auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, a::Lambertian> || std::is_same_v<T, a::OrenNayar> || std::is_same_v<T, a::Retroreflective> ||
                        std::is_same_v<T, a::EdgeDarkDiffuse>)
            scale(x.albedo);
          else if constexpr (std::is_same_v<T, a::Sheen>) scale(x.color);
          else scale(x.tint);
        }, l);
    } else if (key == "roughness") {
      const double r = positive(spec, "roughness", value);
      for (a::Lobe& l : base)
        if (auto* mf = std::get_if<a::MicrofacetLobe>(&l)) mf->alpha = std::min(mf->alpha * r, 1.0);
        else if (auto* g = std::get_if<a::GtrLobe>(&l)) g->alpha = std::min(g->alpha * r, brdf::analytic::kAlphaMax);
      if (coat) coat->alpha = std::min(coat->alpha * r, 1.0);
    } else {
      throw brdf::InputError("material \"" + spec + "\": unknown variation \"" + item + "\" (tint=R/G/B, roughness=S)");
    }
  }
  return a::AnalyticMaterial(m.name() + "," + modifiers, std::move(base), coat);
}

std::shared_ptr<const brdf::Material> with_variations(brdf::analytic::AnalyticMaterial m, const std::string& spec,
                                                      std::size_t comma) {
  if (comma == std::string::npos) return std::make_shared<brdf::analytic::AnalyticMaterial>(std::move(m));
  return std::make_shared<brdf::analytic::AnalyticMaterial>(vary(m, spec, spec.substr(comma + 1)));
}

}  // namespace

std::shared_ptr<const brdf::Material> open_truth_material(const std::string& spec) {
  if (spec.rfind("analytic:", 0) == 0) {
    const auto comma = spec.find(',');
    const std::string rest = spec.substr(9, comma == std::string::npos ? std::string::npos : comma - 9);
    const auto colon = rest.find(':');
    std::optional<brdf::analytic::AnalyticMaterial> m;
    try {
      std::size_t used = 0;
      const int index = std::stoi(rest.substr(0, colon), &used);
      if (used != rest.substr(0, colon).size() || index < 0) throw std::invalid_argument("index");
      std::uint64_t seed = 1;
      if (colon != std::string::npos) {
        seed = std::stoull(rest.substr(colon + 1), &used);
        if (used != rest.size() - colon - 1) throw std::invalid_argument("seed");
      }
      m = brdf::analytic::generate_material(index, seed);
    } catch (const std::logic_error&) {
      throw brdf::InputError("material \"" + spec + "\": expected analytic:INDEX[:SEED][,tint=R/G/B][,roughness=S] with whole numbers >= 0");
    }
    return with_variations(std::move(*m), spec, comma);
  }
  if (spec.rfind("sample:", 0) == 0) {
    const auto comma = spec.find(',');
    const std::string name = spec.substr(7, comma == std::string::npos ? std::string::npos : comma - 7);
    auto m = brdf::analytic::reference_sample(name);
    if (!m) {
      std::string known;
      for (const auto& n : brdf::analytic::reference_sample_names()) known += (known.empty() ? "" : ", ") + n;
      throw brdf::InputError("material \"" + spec + "\": no reference sample \"" + name + "\" (known: " + known + ")");
    }
    return with_variations(std::move(*m), spec, comma);
  }
  if (!std::filesystem::exists(spec))
    throw brdf::InputError("material \"" + spec + "\": no such file (a .binary or .json material, analytic:INDEX or sample:NAME)");
  auto mats = brdf::open_materials({spec});
  mats.front()->prepare();
  return std::shared_ptr<const brdf::Material>(std::move(mats.front()));
}

std::vector<std::filesystem::path> material_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const auto& p = e.path();
    if ((p.extension() == ".binary" || p.extension() == ".json") && e.is_regular_file(ec) && !e.is_symlink(ec)) files.push_back(p);
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<NamedMaterial> open_material_sample(const std::filesystem::path& dir, int count) {
  const auto files = material_files(dir);
  if (files.empty()) throw brdf::InputError(dir.string() + ": no material files (.binary, .json) in this folder");
  const std::size_t n = std::min(files.size(), static_cast<std::size_t>(std::max(count, 1)));
  std::vector<NamedMaterial> out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& f = files[i * files.size() / n];
    out.push_back({f.stem().string(), f, open_truth_material(f.string())});
  }
  return out;
}

}  // namespace gantry::daemon
