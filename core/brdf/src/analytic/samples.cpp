#include "brdf/analytic/samples.h"

#include "base/units.h"

namespace brdf::analytic {
namespace {

struct Sample {
  const char* name;
  AnalyticMaterial (*make)();
};

// Orange lacquer: a rough pigmented base (Oren-Nayar, sigma 20 deg) under a clear coat of index 1.49
// (PMMA) with a Beckmann roughness of 0.07.
AnalyticMaterial orange_lacquer() {
  return AnalyticMaterial("sample-orange-lacquer", {OrenNayar{{0.62, 0.24, 0.045}, 20.0 * kRadPerDeg}},
                          Coating{1.49, Distribution::beckmann, 0.07});
}

// Brushed steel, isotropic average: a Beckmann lobe of roughness 0.18 with iron's complex index and a
// faint diffuse part from the polishing residue.
AnalyticMaterial brushed_steel() {
  return AnalyticMaterial("sample-brushed-steel",
                          {Lambertian{{0.012, 0.012, 0.011}},
                           MicrofacetLobe{Distribution::beckmann, 0.18,
                                          ConductorFresnel{{{{2.87, 3.12}, {2.95, 2.93}, {2.65, 2.81}}}}, {1, 1, 1}}});
}

// Grey felt: Oren-Nayar (sigma 35 deg) with a cloth sheen.
AnalyticMaterial grey_felt() {
  return AnalyticMaterial("sample-grey-felt",
                          {OrenNayar{{0.32, 0.32, 0.34}, 35.0 * kRadPerDeg}, Sheen{{0.12, 0.12, 0.13}, 0.45}});
}

constexpr Sample kSamples[] = {
    {"orange-lacquer", orange_lacquer},
    {"brushed-steel", brushed_steel},
    {"grey-felt", grey_felt},
};

}  // namespace

std::optional<AnalyticMaterial> reference_sample(std::string_view name) {
  for (const Sample& s : kSamples)
    if (name == s.name) return s.make();
  return std::nullopt;
}

std::vector<std::string> reference_sample_names() {
  std::vector<std::string> v;
  for (const Sample& s : kSamples) v.emplace_back(s.name);
  return v;
}

}  // namespace brdf::analytic
