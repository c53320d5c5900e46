#pragma once
// Learning the model of Nielsen et al. 2015, Sec. 3: every colour channel of every material is one grey
// observation; rho_ref = per-cell median over the observations (eq. 3); X = log-relative mapping (eq. 1,
// 4); mu = per-cell mean; Q = V S from the PCA of X - mu (eq. 5, 6). Cells used: the horizon-valid cells
// (bin start) that every training material measured.
#include <array>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "brdf/mapping.h"
#include "brdf/material.h"
#include "brdf/material_split.h"
#include "brdf/pca.h"

namespace brdf {

struct TrainOptions {
  MappingParams mapping;
  int max_components = 0;  // <= 0: all non-null components
  std::string role = "all";  // "all", "soft" or "specular" (Sec. 8)
  std::string source;        // how the training set was made, recorded in the model
  SoftSpecularRule split_rule = SoftSpecularRule::paper_default();  // peak ratios recorded per material
};

// Mapped-space RMSE of a held-out material projected onto the first k components, k = 0..K
// (k = 0: the mean alone), per channel.
struct HoldoutProjection {
  std::string material;
  std::vector<std::array<double, 3>> rmse_by_k;
};

struct TrainedModel {
  MappingParams mapping;
  std::string role, source;
  std::vector<std::string> materials;  // observation 3 t + c = channel c of materials[t]
  std::vector<double> peak_ratio;      // SoftSpecularRule ratio of each training material
  SoftSpecularRule split_rule = SoftSpecularRule::paper_default();
  std::vector<std::uint32_t> cells;    // MERL linear indices, ascending
  std::vector<float> reference;        // rho_ref per cell [1/sr]
  std::vector<float> cos_weight;       // eq. 2 per cell
  std::vector<float> mean;             // mu per cell (mapped)
  PcaResult pca;
  std::vector<HoldoutProjection> holdout;
  double seconds_decode = 0, seconds_total = 0;
};

using TrainProgress = std::function<void(const std::string& stage)>;

// Throws InputError if fewer than 2 training materials are given or no cell is measured by all.
TrainedModel train_model(std::span<const Material* const> training, std::span<const Material* const> holdout,
                         const TrainOptions& options, const TrainProgress& progress = {});

// Maps one material onto a model's cells: out is p x 3 (column = channel), eq. 1 minus nothing.
// Unmeasured cells (negative values) come out as NaN.
Eigen::MatrixXf map_material(const Material& m, std::span<const std::uint32_t> cells,
                             std::span<const float> reference, std::span<const float> cos_weight,
                             const MappingParams& mapping);

}  // namespace brdf
