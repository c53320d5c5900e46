#pragma once
// The ground-truth material of a simulated scan: a MERL `.binary` file, an `nbrdf-mlp-1` JSON file, or
// `analytic:INDEX[:SEED]`, material INDEX of the built-in analytic database drawn with SEED (default 1,
// the seed the built-in model is trained with on indices 0..N-1, so INDEX >= N is not in its training
// set), or `sample:NAME`, one of the hand-written reference samples (brdf/analytic/samples.h), which
// are not drawn from that generator. A simulated production part varies it: `SPEC,tint=R/G/B,roughness=S` (SPEC analytic or sample) scales the
// base lobes' colour per channel and every microfacet roughness (each factor in [0.05, 20]).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "brdf/material.h"

namespace gantry::daemon {

// The default dry-run material: a reference sample, so that the number a dry run prints is honest
// about a material the built-in model was not made from.
inline constexpr const char* kDefaultMaterial = "sample:orange-lacquer";

std::shared_ptr<const brdf::Material> open_truth_material(const std::string& spec);

// The material files of a folder (`.binary` MERL tables, `.json` nbrdf-mlp-1 weights; regular files,
// not links), sorted by name: what a service's --materials folder offers by stem.
std::vector<std::filesystem::path> material_files(const std::filesystem::path& dir);

struct NamedMaterial {
  std::string name;  // the file's stem
  std::filesystem::path file;
  std::shared_ptr<const brdf::Material> material;
};
// `count` of them spread evenly over the sorted list (all when it holds fewer), opened: a sample of
// the materials a lab scans. InputError naming the folder when it holds none, or a file that fails.
std::vector<NamedMaterial> open_material_sample(const std::filesystem::path& dir, int count);

// A spec that names a material built into the program (analytic: or sample:), not a file.
inline bool built_in_material(const std::string& spec) {
  return spec.rfind("analytic:", 0) == 0 || spec.rfind("sample:", 0) == 0;
}

}  // namespace gantry::daemon
