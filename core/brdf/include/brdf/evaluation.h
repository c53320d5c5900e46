#pragma once
// Accuracy of reconstructions against known materials (Nielsen et al. 2015, Sec. 6): the RMS error of
// the mapped values (eq. 1) over every model cell, per colour channel. Uses the identity
//   ||Q_k c - (x - mu)||^2 = sum_{i<k} sigma_i^2 c_i^2 - 2 c^T Q_k^T (x - mu) + ||x - mu||^2
// (the columns of Q are orthogonal with norms sigma_i), so one evaluation costs O(k) after a one-off
// O(p k) projection per material.
#include <span>
#include <string>
#include <vector>

#include "brdf/material.h"
#include "brdf/reconstruction.h"

namespace brdf {

struct TestMaterial {
  std::string name;
  Eigen::MatrixXf mapped;  // p x 3, eq. 1 at the model's cells
  Eigen::MatrixXd g;       // K x 3, Q^T (x - mu)
  Eigen::Vector3d norm2;   // ||x - mu||^2 per channel
};

// Decodes and maps materials onto the model's cells (in parallel). Throws InputError if a material
// lacks a cell the model uses.
std::vector<TestMaterial> prepare_test_materials(const Model& model, std::span<const Material* const> materials);

// Mapped RMSE per channel of x = Q_k c + mu against the material (c: k x 3).
Eigen::Vector3d mapped_rmse(const Model& model, const TestMaterial& t, const Eigen::MatrixXd& coef);
// The same by building the volume explicitly (for checks).
Eigen::Vector3d mapped_rmse_explicit(const Model& model, const TestMaterial& t, const Reconstruction& r);
// Projection onto all components: the lower bound of any reconstruction in the model.
Eigen::Vector3d projection_rmse(const Model& model, const TestMaterial& t);
// That projection as a reconstruction, c = S^-2 Q^T (x - mu) (Q = V S, model_file.h), on all components:
// what the best estimate the model can hold looks like, e.g. rendered (brdf info --image-size).
Reconstruction projection_reconstruction(const Model& model, const TestMaterial& t);

// The material's own mapped values at `rows`, minus mu (the samples a perfect instrument would give).
Eigen::MatrixXd material_targets(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows);

// Reconstruct the material from its values at `rows` with settings s; mapped RMSE per channel.
Eigen::Vector3d evaluate_rows(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows,
                              const RidgeSettings& s);

// Mapped RMSE per channel of any estimate (decoded at the model's cells and mapped with the model's
// reference) against the material.
Eigen::Vector3d material_rmse(const Model& model, const TestMaterial& t, const Material& estimate);

// The paper's parametric baseline: an isotropic Ward model fitted per channel to the material's values
// at `rows` (analytic/ward.h); mapped RMSE per channel.
Eigen::Vector3d evaluate_ward(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows);

}  // namespace brdf
