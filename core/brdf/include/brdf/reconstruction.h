#pragma once
// Reconstruction of a full BRDF from a few samples (Nielsen et al. 2015, Sec. 5, eq. 12), per colour
// channel:  c = (Q~^T W Q~ + eta I)^-1 Q~^T W (x~ - mu~),  x = Q c + mu,  then the inverse mapping.
// Q~ are the (interpolated) rows of Q at the sample directions, first k columns; W the per-sample
// weights: 1 without uncertainties; with 1-sigma values, 1 / (sigma_x^2 + tau^2) normalised to mean 1,
// sigma_x the mapped-space sigma from the delta method  sigma_x = sigma_rho cw / (rho cw + eps), and tau
// the mapped sigma of what the model cannot explain of a material it was not trained on. A sample's
// error against the model is its noise plus that misfit: weighting by the noise alone (tau = 0) lets
// the few quietest samples decide the fit (on the main job: mapped RMSE 0.44 against 0.18 unweighted).
//
// Pipelines:
//   paper: k = n (the first n components for n samples), eta = 40, as the reference code.
//   best:  k and eta chosen by cross-validation over the model's training materials (settings_cv.h):
//          10 folds of held-out materials, each reconstructed from its values at the same rows with a
//          PCA of the other folds, its full-volume mapped error computed exactly in coefficient space.
//          The (k, eta) with the least mean held-out RMSE is used only if it beats the paper's settings
//          under the same criterion by the safety margin; otherwise the paper's settings are used.
//          The estimate is then the posterior mean under a kernel-density prior over the training
//          materials (kernel_prior.h) with that eta as its noise, on all components: eq. 12 assumes one
//          Gaussian over every material and averages away what near neighbours share.
//
// Samples that disagree with the rest beyond their uncertainty (outliers.h) are left out before either
// pipeline, and named in Reconstruction::rejected().
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "brdf/material.h"
#include "brdf/merl_binary.h"
#include "brdf/model_file.h"
#include "brdf/model_lookup.h"
#include "brdf/outliers.h"

namespace brdf {

struct Sample {
  HalfDiff direction;          // the direction actually measured
  Rgb rgb{};                   // f_r [1/sr]
  std::optional<Rgb> sigma;    // absolute 1-sigma [1/sr]
};

enum class Pipeline { paper, best };

struct RidgeSettings {
  int components = 0;  // k, columns of Q used
  double eta = 40.0;
  double kernel_width = 0;  // h > 0: the kernel prior (kernel_prior.h) on all components instead of eq. 12
  int kernel_exclude_material = -1;  // >= 0: training material t (observations 3t..3t+2) left out of the prior
};

struct ReconstructionOptions {
  Pipeline pipeline = Pipeline::best;
  std::optional<int> components;  // override k
  std::optional<double> eta;      // override eta
  bool reject_outliers = true;    // leave out samples that disagree with the rest (reconstruct() only)
  OutlierOptions outliers{};
  double cv_margin = 0.03;        // best: required relative gain over the paper's settings, held out
  double misfit_sigma = 0.1;      // tau, mapped sigma of what a new material's model cannot explain: in the
                                  // weights (above) and in best's held-out criterion (settings_cv.h)
  double kernel_width = 1.0;      // best: h of the kernel prior, with the chosen eta; 0 keeps eq. 12 with the
                                  // chosen k (`ridge`). Not used with a --components override.
  int exclude_material = -1;      // replays of training material t (brdf stress): its own observations are
                                  // left out of the kernel prior, so the replay is held out
  bool covariance = true;         // the coefficients' posterior covariance, for mapped_sigma() only (the
                                  // kernel prior's costs K x K per channel: off where nobody asks for it)
};

// The replay error: mean full-volume mapped MSE of the training observations themselves reconstructed
// from their values at `rows` with settings s (in-sample; the direction optimiser's criterion).
double replay_mse(const Model& model, std::span<const RowBlend> rows, const RidgeSettings& s);

// How `best` chose: the cross-validated RMSE of its choice and of the paper's settings.
struct SettingsChoice {
  RidgeSettings settings;
  double cv_rmse = 0, paper_cv_rmse = 0;
  bool fallback = false;  // no candidate beat the paper's settings by the margin
};
SettingsChoice choose_settings_cv(const Model& model, std::span<const RowBlend> rows, const ReconstructionOptions& o);

// The (k, eta) the pipeline uses for samples at `rows`.
RidgeSettings choose_settings(const Model& model, std::span<const RowBlend> rows, const ReconstructionOptions& o);

class Reconstruction {
 public:
  const Model& model() const { return *model_; }
  const RidgeSettings& settings() const { return settings_; }
  // k x 3 coefficients.
  const Eigen::MatrixXd& coefficients() const { return coef_; }

  // Mapped value (eq. 1 space) and f_r at a direction; builds nothing (< 1 us).
  Rgb mapped(const HalfDiff& hd) const;
  Rgb eval(const HalfDiff& hd) const;
  // Mapped value at a model row.
  double mapped_at_row(std::size_t row, int channel) const;
  // 1-sigma of the mapped value at a direction, from the regularised normal equations.
  Rgb mapped_sigma(const HalfDiff& hd) const;

  // The full volume (only when asked): every model cell, others written as -1 (below the horizon).
  MerlTable to_merl_table() const;
  // Mapped values at every model row for one channel (p floats).
  void mapped_volume(int channel, float* out) const;
  // f_r at every model row, channel-major (3 x p floats): one pass over Q, in parallel.
  void volume(float* out) const;

  // Albedo at incidence theta_i: integral of f_r cos theta_o over the outgoing hemisphere.
  Rgb albedo(double theta_i_rad) const;

  // Per-sample mapped residuals (fit - measured), n x 3.
  const Eigen::MatrixXd& residuals() const { return residuals_; }
  // Noise variance per channel assumed for the uncertainty (mapped units^2).
  const Eigen::Vector3d& noise_variance() const { return noise_var_; }
  // The model rows the samples were measured at, their mapped, mean-subtracted values (n x 3), and
  // their mapped-space noise variances sigma_x^2 (n x 3, the misfit tau not included) when the samples
  // had uncertainties: what a posterior over the model's coefficients needs (qc/prediction.h).
  const std::vector<RowBlend>& rows() const { return rows_; }
  const Eigen::MatrixXd& targets() const { return targets_; }
  const std::optional<Eigen::MatrixXd>& sample_variance() const { return sample_variance_; }
  // Input samples left out as outliers (indices into reconstruct()'s samples), and every sample's
  // robust |z| (empty when the check did not run). rows(), targets() and residuals() hold the kept ones.
  const std::vector<OutlierScore>& rejected() const { return rejected_; }
  const std::vector<double>& outlier_scores() const { return outlier_scores_; }

 private:
  friend Reconstruction reconstruct_rows(const Model&, std::span<const RowBlend>, const Eigen::MatrixXd&,
                                         const Eigen::MatrixXd*, const RidgeSettings&, bool);
  friend Reconstruction reconstruction_from_coefficients(const Model&, const RidgeSettings&, const Eigen::MatrixXd&);
  friend Reconstruction reconstruct(const Model&, std::span<const Sample>, const ReconstructionOptions&);
  const Model* model_ = nullptr;
  RidgeSettings settings_;
  Eigen::MatrixXd coef_;                    // k x 3
  std::vector<float> coef_interleaved_;     // k x 3 row-major, for the per-direction path
  std::array<Eigen::MatrixXd, 3> cov_;      // k x k per channel, posterior covariance of c
  Eigen::MatrixXd residuals_;
  Eigen::Vector3d noise_var_ = Eigen::Vector3d::Zero();
  std::vector<RowBlend> rows_;
  Eigen::MatrixXd targets_;
  std::optional<Eigen::MatrixXd> sample_variance_;
  std::vector<OutlierScore> rejected_;
  std::vector<double> outlier_scores_;
};

// Core solver: mapped, mean-subtracted targets y (n x 3) at `rows`, optional weights (n x 3). Eq. 12, or
// the kernel prior when s.kernel_width > 0. Without `covariance` mapped_sigma() is not available
// (evaluations skip the kernel prior's K x K covariance).
Reconstruction reconstruct_rows(const Model& model, std::span<const RowBlend> rows, const Eigen::MatrixXd& y,
                                const Eigen::MatrixXd* weights, const RidgeSettings& s, bool covariance = true);

// A reconstruction with given coefficients (k x 3), e.g. from whole sphere-mode slices; no residuals
// and no uncertainty.
Reconstruction reconstruction_from_coefficients(const Model& model, const RidgeSettings& s, const Eigen::MatrixXd& coef);

// The most samples one reconstruction takes (samples files too). Beyond the model's component count
// the solves go through K x K systems (Woodbury's identity in the outlier check and the kernel prior,
// A^T A in the cross-validation), so the time grows with the count: 2,000 samples in about 2 s, the
// limit in about 20 s (bench_reconstruct, docs/benchmarks.md); the memory is n x K doubles a few times.
inline constexpr std::size_t kMaxReconstructionSamples = 20000;

// From measured samples at any directions. Throws InputError naming the sample for a direction below
// the horizon or outside the model, a non-finite or negative value, or a non-positive sigma, and for
// more than kMaxReconstructionSamples samples.
Reconstruction reconstruct(const Model& model, std::span<const Sample> samples, const ReconstructionOptions& o);

// Mapped targets of f_r values at blended rows: x - mu (eq. 1).
Eigen::MatrixXd mapped_targets(const Model& model, std::span<const RowBlend> rows, std::span<const Rgb> rgb);

}  // namespace brdf

namespace brdf {

// Paper Sec. 8: reconstruct with the joint model, apply its soft/specular rule to the reconstruction
// (the ratio of f_r at the rule's in-peak and out-of-peak directions), and reconstruct again with the
// soft or the specular model. The three models must come from one `brdf train --split soft-specular`.
struct SplitReconstruction {
  Reconstruction reconstruction;  // with the chosen model
  std::string role;               // "soft" or "specular"
  double peak_ratio = 0;          // the rule's ratio on the joint reconstruction
};

// The three are one training: roles all, soft and specular; the same mapping, source and rule; and
// the joint's materials, each in its order with its peak ratio, are exactly the soft model's (ratio at
// most the threshold) and the specular model's (above). Otherwise an InputError naming the files.
void check_soft_specular_set(const Model& joint, const Model& soft, const Model& specular);

SplitReconstruction reconstruct_soft_specular(const Model& joint, const Model& soft, const Model& specular,
                                              std::span<const Sample> samples, const ReconstructionOptions& o);

}  // namespace brdf

namespace brdf {

// A reconstruction seen as a material (lazy: evaluated per direction), for rendering and reports.
class ReconstructedMaterial final : public Material {
 public:
  ReconstructedMaterial(std::string name, const Reconstruction& r) : name_(std::move(name)), r_(r) {}
  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override { return r_.eval(hd); }

 private:
  std::string name_;
  const Reconstruction& r_;
};

}  // namespace brdf
