#pragma once
// An analytic material: a base of summed lobes, optionally under a smooth-to-rough dielectric coating
// (a clear coat): f = f_coat + T(theta_i) T(theta_o) * sum(base lobes), T = 1 - F_dielectric (energy
// that enters and leaves the coat, ignoring inter-reflection), f_coat a microfacet lobe with the
// coat's exact dielectric Fresnel.
#include <optional>
#include <string>
#include <vector>

#include "brdf/analytic/lobes.h"
#include "brdf/material.h"

namespace brdf::analytic {

struct Coating {
  double eta = 1.5;
  Distribution distribution = Distribution::ggx;
  double alpha = 0.05;
};

class AnalyticMaterial final : public Material {
 public:
  AnalyticMaterial(std::string name, std::vector<Lobe> base, std::optional<Coating> coating = std::nullopt);

  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override;
  Rgb eval_vectors(const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) const;
  // The same values as eval() at each cell's bin start, from merl::cell_light_views().
  void decode(std::span<const std::uint32_t> cells, float* out) const override;
  std::string describe() const;  // one line, for logs and reports

  const std::vector<Lobe>& base() const { return base_; }
  const std::optional<Coating>& coating() const { return coating_; }

 private:
  std::string name_;
  std::vector<Lobe> base_;
  std::optional<Coating> coating_;
};

}  // namespace brdf::analytic
