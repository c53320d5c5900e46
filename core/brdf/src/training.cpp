#include "brdf/training.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "base/error.h"
#include "base/input_file.h"
#include "brdf/median.h"
#include "brdf/merl_grid.h"
#include "brdf/model_file.h"

namespace brdf {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void report(const TrainProgress& progress, const std::string& stage) {
  if (progress) progress(stage);
}

// Decodes every material at `cells` into `a` (p x 3n row-major, column 3 t + c), f_r [1/sr].
void decode_all(std::span<const Material* const> materials, std::span<const std::uint32_t> cells, float* a) {
  const std::size_t p = cells.size(), m = 3 * materials.size();
  const long n = static_cast<long>(materials.size());
  std::string error;
#pragma omp parallel
  {
    std::vector<float> buf(3 * p);
#pragma omp for schedule(dynamic, 1)
    for (long t = 0; t < n; ++t) {
      try {
        materials[t]->decode(cells, buf.data());
        materials[t]->release();
        for (std::size_t v = 0; v < 3 * p; ++v)
          if (!std::isfinite(buf[v]))
            throw InputError("material \"" + materials[t]->name() + "\": non-finite value at cell " +
                             std::to_string(cells[v % p]));
        for (int c = 0; c < 3; ++c) {
          const float* src = buf.data() + c * p;
          float* dst = a + 3 * t + c;
          for (std::size_t r = 0; r < p; ++r) dst[r * m] = src[r];
        }
      } catch (const std::exception& e) {
#pragma omp critical
        if (error.empty()) error = e.what();
      }
    }
  }
  if (!error.empty()) throw InputError(error);
}

// Removes the rows (cells) that some observation did not measure (negative value). Returns the new p.
std::size_t keep_measured_cells(float* a, std::size_t m, std::vector<std::uint32_t>& cells) {
  const std::size_t p = cells.size();
  std::size_t w = 0;
  for (std::size_t r = 0; r < p; ++r) {
    const float* row = a + r * m;
    if (std::any_of(row, row + m, [](float v) { return v < 0.0f; })) continue;
    if (w != r) std::copy(row, row + m, a + w * m);  // in place: rows only move towards the front
    cells[w++] = cells[r];
  }
  cells.resize(w);
  return w;
}

}  // namespace

Eigen::MatrixXf map_material(const Material& m, std::span<const std::uint32_t> cells,
                             std::span<const float> reference, std::span<const float> cos_weight,
                             const MappingParams& mapping) {
  const std::size_t p = cells.size();
  Eigen::MatrixXf x(static_cast<Eigen::Index>(p), 3);
  m.decode(cells, x.data());
  m.release();
  for (int c = 0; c < 3; ++c)
#pragma omp parallel for schedule(static)
    for (long r = 0; r < static_cast<long>(p); ++r) {
      float& v = x(r, c);
      v = v < 0.0f ? std::numeric_limits<float>::quiet_NaN()
                   : static_cast<float>(map_log_relative(v, reference[static_cast<std::size_t>(r)],
                                                         cos_weight[static_cast<std::size_t>(r)], mapping.eps));
    }
  return x;
}

namespace {

void check_inputs(std::span<const Material* const> training, const TrainOptions& options) {
  if (training.size() < 2)
    throw InputError("training needs at least 2 materials, got " + std::to_string(training.size()));
  if (!(options.mapping.eps >= kMinMappingEps && options.mapping.eps <= kMaxMappingEps) ||
      !(options.mapping.cos_clip >= kMinCosClip && options.mapping.cos_clip <= 1.0))
    throw InputError("mapping parameters out of range: eps " + json_excerpt(options.mapping.eps) + " must lie in [1e-9, 1000], cos clip " +
                     json_excerpt(options.mapping.cos_clip) + " in [1e-9, 1]");
}

// Per cell (row of `a`, m observations): reference = median (eq. 3), cosine weight (eq. 2), log-relative
// mapping (eq. 1, 4), mean mu, and its subtraction. Rows are independent.
void map_and_centre(float* a, std::size_t p, std::size_t m, const MappingParams& mapping, TrainedModel& tm) {
  tm.reference.resize(p);
  tm.cos_weight.resize(p);
  tm.mean.resize(p);
  const double eps = mapping.eps;
#pragma omp parallel
  {
    std::vector<float> buf(m);
#pragma omp for schedule(static)
    for (long rl = 0; rl < static_cast<long>(p); ++rl) {
      const std::size_t r = static_cast<std::size_t>(rl);
      float* row = a + r * m;
      std::copy(row, row + m, buf.data());
      const double ref = median_inplace(buf.data(), m);
      const double cw = merl::cos_weight(merl::cell_of(tm.cells[r]), mapping.cos_clip);
      double sum = 0;
      for (std::size_t j = 0; j < m; ++j) {
        row[j] = static_cast<float>(map_log_relative(row[j], ref, cw, eps));
        sum += row[j];
      }
      const float mu = static_cast<float>(sum / static_cast<double>(m));
      for (std::size_t j = 0; j < m; ++j) row[j] -= mu;
      tm.reference[r] = static_cast<float>(ref);
      tm.cos_weight[r] = static_cast<float>(cw);
      tm.mean[r] = mu;
    }
  }
}

// The components must exist and resolve above float32 noise.
void check_components(const TrainedModel& tm, std::size_t p, std::size_t m, const MappingParams& mapping) {
  if (tm.pca.sigma.size() == 0)
    throw InputError("the mapped materials do not vary (no principal component): eps = " + json_excerpt(mapping.eps) +
                     " swamps every value of eq. 1 (the paper's is 0.001)");
  if (tm.pca.sigma(0) < kMinMappedRms * std::sqrt(static_cast<double>(p) * static_cast<double>(m)))
    throw InputError("the mapped materials differ by less than float32 resolves (first singular value " +
                     json_excerpt(tm.pca.sigma(0)) + "): the materials are copies of one another, or eps = " +
                     json_excerpt(mapping.eps) + " swamps eq. 1");
}

// A held-out material's RMSE of the projection onto the first k components, k = 0..K (V = Q S^-1).
HoldoutProjection project_holdout(const Material& mat, const TrainedModel& tm, const Eigen::Map<const RowMatrixXf>& q) {
  const Eigen::Index k = tm.pca.sigma.size();
  const Eigen::Index p = static_cast<Eigen::Index>(tm.cells.size());
  Eigen::MatrixXf x = map_material(mat, tm.cells, tm.reference, tm.cos_weight, tm.mapping);
  HoldoutProjection hp;
  hp.material = mat.name();
  hp.rmse_by_k.assign(static_cast<std::size_t>(k) + 1, {0, 0, 0});
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXf xc = x.col(c) - Eigen::Map<const Eigen::VectorXf>(tm.mean.data(), p);
    if (!xc.allFinite()) throw InputError("held-out material \"" + mat.name() + "\" lacks cells the model uses");
    Eigen::VectorXd coef = Eigen::VectorXd::Zero(k);
    double norm2 = 0;
    constexpr Eigen::Index kBlock = 8192;
    for (Eigen::Index r0 = 0; r0 < p; r0 += kBlock) {
      const Eigen::Index rows = std::min<Eigen::Index>(kBlock, p - r0);
      coef += (q.middleRows(r0, rows).transpose() * xc.segment(r0, rows)).cast<double>();
      norm2 += xc.segment(r0, rows).cast<double>().squaredNorm();
    }
    double res2 = norm2;
    hp.rmse_by_k[0][c] = std::sqrt(res2 / static_cast<double>(p));
    for (Eigen::Index i = 0; i < k; ++i) {
      const double proj = coef(i) / tm.pca.sigma(i);  // V_i^T x
      res2 -= proj * proj;
      hp.rmse_by_k[i + 1][c] = std::sqrt(std::max(res2, 0.0) / static_cast<double>(p));
    }
  }
  return hp;
}

}  // namespace

TrainedModel train_model(std::span<const Material* const> training, std::span<const Material* const> holdout,
                         const TrainOptions& options, const TrainProgress& progress) {
  const auto t0 = Clock::now();
  check_inputs(training, options);
  TrainedModel tm;
  tm.mapping = options.mapping;
  tm.role = options.role;
  tm.source = options.source;
  tm.split_rule = options.split_rule;
  for (const Material* mat : training) {
    tm.materials.push_back(mat->name());
    tm.peak_ratio.push_back(tm.split_rule.ratio(*mat));
  }

  // 1. Decode every observation onto the horizon-valid cells.
  tm.cells = merl::horizon_valid_cells();
  const std::size_t m = 3 * training.size();
  LargeBuffer a(tm.cells.size() * m);
  report(progress, "decoding " + std::to_string(training.size()) + " materials");
  decode_all(training, tm.cells, a.data());
  const std::size_t p = keep_measured_cells(a.data(), m, tm.cells);
  if (p == 0) throw InputError("no cell is measured by every training material");
  tm.seconds_decode = seconds_since(t0);

  // 2. The mapping (eq. 1-4) and the mean.
  report(progress, "median, mapping and mean over " + std::to_string(m) + " observations x " + std::to_string(p) +
                       " cells");
  map_and_centre(a.data(), p, m, options.mapping, tm);

  // 3. Principal components (Q is computed into the memory of the centred matrix).
  report(progress, "principal components");
  tm.pca = pca_in_place(std::move(a), static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(m), options.max_components);
  check_components(tm, p, m, options.mapping);

  // 4. Held-out materials: the projection's RMSE for every number of components.
  const auto q = tm.pca.q();
  if (!holdout.empty()) report(progress, "projecting " + std::to_string(holdout.size()) + " held-out materials");
  tm.holdout.resize(holdout.size());
  std::string error;
#pragma omp parallel for schedule(dynamic, 1)
  for (long h = 0; h < static_cast<long>(holdout.size()); ++h) try {
    tm.holdout[h] = project_holdout(*holdout[h], tm, q);
  } catch (const std::exception& e) {
#pragma omp critical
    if (error.empty()) error = e.what();
  }
  if (!error.empty()) throw InputError(error);
  tm.seconds_total = seconds_since(t0);
  return tm;
}

}  // namespace brdf
