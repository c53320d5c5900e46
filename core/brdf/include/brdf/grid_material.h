#pragma once
// A material as the MERL grid holds it: its values at the bin starts of the model cells around a
// direction, blended with the weights of Reconstruction::eval (model_lookup.h: trilinear, corners
// outside the model dropped and the rest renormalised). Rendered beside the material itself, it shows
// what the grid alone loses, whatever the reconstruction: near the horizon the last bin starts lie
// short of it (docs/history/accuracy.md, "The rendering's floor").
#include <string>

#include "brdf/material.h"
#include "brdf/model_file.h"

namespace brdf {

class GridBlendedMaterial final : public Material {
 public:
  // Both must outlive this; `material` must be prepared (Material::prepare) if evaluated in parallel.
  GridBlendedMaterial(const Model& model, const Material& material)
      : model_(model), material_(material), name_(material.name() + " (grid)") {}
  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override;

 private:
  const Model& model_;
  const Material& material_;
  std::string name_;
};

}  // namespace brdf
