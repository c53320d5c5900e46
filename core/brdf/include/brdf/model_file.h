#pragma once
// The model file: a versioned little-endian binary with a fixed 512-byte header, then 64-byte aligned
// sections, memory-mapped read-only on load (milliseconds, whatever its size):
//   header   magic "GNTRYPCA", version, grid dims, observations m, components k, cells p, eps, cos clip,
//            section table, payload hash (XXH3-64 over every section in order), header hash (XXH3-64)
//   meta     JSON: role, source, training materials, explained variance, held-out projection errors,
//            soft/specular rule and each material's peak ratio
//   cells    p x uint32  MERL linear index of each model row, ascending
//   rows     1,458,000 x int32  model row of each MERL cell, -1 if the model has none
//   ref      p x float32 rho_ref (per-cell median, 1/sr)
//   cw       p x float32 cosine weight (eq. 2)
//   mean     p x float32 mu (mapped)
//   sigma    k x float64 singular values
//   q        p x k float32, row-major: Q = V S, row = cell
//   u        m x k float64, column-major: U, the training observations' coordinates (X_j - mu = Q U_j^T)
// Opening checks, every time: a regular file (before it is opened), magic, version, header hash, file
// size, section bounds, the payload hash (at memory speed), and that the metadata and the tables agree
// (materials for observations, one peak ratio per material, one explained variance per component,
// cells and rows, and every table value within the bounds its making implies: check_tables). Any failure is an
// InputError naming the file and the problem. Version 1 files (Checksum64) are refused with the fix.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "brdf/mapping.h"
#include "brdf/material_split.h"
#include "brdf/pca.h"
#include "brdf/training.h"

namespace brdf {

inline constexpr std::uint32_t kModelFormatVersion = 2;
// Bounds of a model's values, checked on opening (model_file.cpp, check_tables): mapped values
// (eq. 1 with rho <= kMaxBrdf and eps >= kMinMappingEps) stay within ln(1e16) < kMaxMapped, and
// training keeps no component whose singular value is below kMinSigmaRatio of the first.
inline constexpr double kMaxMapped = 64;
inline constexpr double kMinSigmaRatio = 1e-5;
// The least RMS deviation of the training's mapped values from their mean that a model may describe:
// below it, float32 storage resolves no difference between the materials.
inline constexpr double kMinMappedRms = 1e-6;

struct ModelInfo {
  std::string role;    // "all", "soft", "specular"
  std::string source;  // how the training set was made
  std::vector<std::string> materials;
  std::vector<double> peak_ratio;
  SoftSpecularRule split_rule;
  std::vector<double> explained_variance;  // sigma_i^2 / sum sigma^2
  std::vector<HoldoutProjection> holdout;
};

class VerifiedFiles;

class Model {
 public:
  // Checks the header, the sections' bounds, the payload checksum and the tables; with `trusted`, the
  // checksum and the tables only when the file changed since they last passed (base/verified_files.h:
  // 0.6 s of a 1.75 GB model's opening).
  static Model open(const std::filesystem::path& path, const VerifiedFiles* trusted = nullptr);
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  const std::filesystem::path& path() const { return path_; }
  const ModelInfo& info() const { return info_; }
  const MappingParams& mapping() const { return mapping_; }
  std::uint64_t checksum() const { return checksum_; }
  std::string checksum_hex() const;
  std::size_t file_bytes() const { return bytes_; }

  std::size_t cell_count() const { return cells_.size(); }
  int components() const { return static_cast<int>(sigma_.size()); }
  int observations() const { return observations_; }

  std::span<const std::uint32_t> cells() const { return cells_; }
  std::int32_t row_of_cell(std::size_t linear) const { return rows_[linear]; }
  std::span<const float> reference() const { return ref_; }
  std::span<const float> cos_weight() const { return cw_; }
  std::span<const float> mean() const { return mean_; }
  std::span<const double> sigma() const { return sigma_; }
  // Q, p x k row-major, a view into the mapped file.
  Eigen::Map<const RowMatrixXf> q() const;
  const float* q_row(std::size_t row) const { return q_ + row * sigma_.size(); }
  // U (m x k): training observation j is mu + Q U(j, :)^T, so training data can be replayed from the
  // model alone (cross-validation of reconstruction parameters).
  Eigen::Map<const Eigen::MatrixXd> u() const;

 private:
  Model() = default;
  void unmap();
  static void check_tables(const Model& model);        // the values' bounds (model_file.cpp); throws InputError
  static void check_index_tables(const Model& model);  // cells and rows map onto each other; likewise

  std::filesystem::path path_;
  void* base_ = nullptr;
  std::size_t bytes_ = 0;
  ModelInfo info_;
  MappingParams mapping_;
  std::uint64_t checksum_ = 0;
  int observations_ = 0;
  std::span<const std::uint32_t> cells_;
  std::span<const std::int32_t> rows_;
  std::span<const float> ref_, cw_, mean_;
  std::span<const double> sigma_;
  const float* q_ = nullptr;
  const double* u_ = nullptr;
};

// For the fuzz target (tests/fuzz/): the bytes with the payload and header hashes made to match what
// the header describes, so that a mutated file reaches the structural checks instead of stopping at
// the hash. Bytes too short for a header are returned as they are.
std::string reseal_model_bytes(std::string bytes);

// Writes through the output layer (base/output_file.h). Returns the payload hash. The file holds no
// timestamps or timings: the same training gives the same bytes.
std::uint64_t write_model(const std::filesystem::path& path, const TrainedModel& model);

}  // namespace brdf
