#pragma once
// Neural-BRDF materials (Sztrajman et al. 2021), file format `nbrdf-mlp-1` (see
// shared/data/nbrdf/README.md): an MLP a(l+1) = act(a(l) K(l) + b(l)), K in x out, relu hidden layers,
// output max(exp(v) - 1, 0) = f_r [1/sr] for RGB, evaluated in single precision as trained.
// Input: x = (sin th, 0, cos th, sin td cos pd, sin td sin pd, cos td) (half vector at phi_h = 0).
// The output uses expm1(v) rather than exp(v) - 1: for dark cells (f_r ~ 1e-4) float32 exp(v) - 1 is
// quantised to 1.2e-7 (one ulp at 1.0); expm1 keeps full relative precision there.
#include <array>
#include <cstddef>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "brdf/material.h"

namespace brdf {

// Size limits of a network, refused on reading: the MERL networks have 3 layers and 630 weights
// (6-21-21-3); 65536 weights decode the 1.46 M MERL cells in a few seconds.
inline constexpr std::size_t kMaxNbrdfLayers = 16;
inline constexpr std::size_t kMaxNbrdfWeights = 65536;

class NbrdfMaterial final : public Material {
 public:
  struct Layer {
    Eigen::MatrixXf kernel_t;  // out x in (the file's kernel transposed)
    Eigen::VectorXf bias;      // out
    bool relu = true;          // false: the output activation max(exp(v) - 1, 0)
  };

  // Throws InputError naming the file and the JSON pointer of a malformed field.
  static NbrdfMaterial load(const std::filesystem::path& path);
  // The same from the file's text (`where` names it in messages).
  static NbrdfMaterial parse(const std::string& text, const std::filesystem::path& where);

  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override;
  void decode(std::span<const std::uint32_t> cells, float* out) const override;

  // The network input for a direction (README formula), in float as trained.
  static std::array<float, 6> features(const HalfDiff& hd);

 private:
  static constexpr int kLanes = 64;
  // Forward pass over Lanes inputs at once. x: 6 x Lanes, y: 3 x Lanes (unit-major);
  // scratch: 2 * max_units_ * Lanes floats.
  template <int Lanes>
  void forward(const float* x, float* y, float* scratch) const;

  std::string name_;
  std::vector<Layer> layers_;
  Eigen::Index max_units_ = 6;
};

}  // namespace brdf
