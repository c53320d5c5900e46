#include "brdf/evaluation.h"

#include <cmath>

#include "base/error.h"
#include "brdf/analytic/ward.h"
#include "brdf/mapping.h"
#include "brdf/training.h"

namespace brdf {

std::vector<TestMaterial> prepare_test_materials(const Model& model, std::span<const Material* const> materials) {
  std::vector<TestMaterial> out(materials.size());
  const Eigen::Index p = static_cast<Eigen::Index>(model.cell_count()), K = model.components();
  const Eigen::Map<const Eigen::VectorXf> mu(model.mean().data(), p);
  const auto q = model.q();
  std::string error;
  // One material: its decoding, mapping and projection run in parallel instead.
#pragma omp parallel for schedule(dynamic, 1) if (materials.size() > 1)
  for (long i = 0; i < static_cast<long>(materials.size()); ++i) try {
    TestMaterial& t = out[static_cast<std::size_t>(i)];
    t.name = materials[i]->name();
    t.mapped = map_material(*materials[i], model.cells(), model.reference(), model.cos_weight(), model.mapping());
    if (!t.mapped.allFinite()) throw InputError("material \"" + t.name + "\" lacks cells the model uses");
    t.g = Eigen::MatrixXd::Zero(K, 3);
    t.norm2.setZero();
    constexpr Eigen::Index kBlock = 8192;
    for (Eigen::Index r0 = 0; r0 < p; r0 += kBlock) {
      const Eigen::Index rows = std::min(kBlock, p - r0);
      const Eigen::MatrixXf xc = t.mapped.middleRows(r0, rows).colwise() - mu.segment(r0, rows);
      t.g += (q.middleRows(r0, rows).transpose() * xc).cast<double>();
      t.norm2 += xc.cast<double>().colwise().squaredNorm().transpose();
    }
  } catch (const std::exception& e) {
#pragma omp critical
    if (error.empty()) error = e.what();
  }
  if (!error.empty()) throw InputError(error);
  return out;
}

Eigen::Vector3d mapped_rmse(const Model& model, const TestMaterial& t, const Eigen::MatrixXd& coef) {
  const Eigen::Index k = coef.rows();
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), k);
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const double e2 = (sigma.array() * coef.col(c).array()).square().sum() - 2.0 * coef.col(c).dot(t.g.col(c).head(k)) +
                      t.norm2(c);
    out(c) = std::sqrt(std::max(e2, 0.0) / static_cast<double>(model.cell_count()));
  }
  return out;
}

Eigen::Vector3d mapped_rmse_explicit(const Model& model, const TestMaterial& t, const Reconstruction& r) {
  const std::size_t p = model.cell_count();
  std::vector<float> x(p);
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    r.mapped_volume(c, x.data());
    double s = 0;
    for (std::size_t i = 0; i < p; ++i) s += std::pow(double(x[i]) - t.mapped(static_cast<Eigen::Index>(i), c), 2);
    out(c) = std::sqrt(s / static_cast<double>(p));
  }
  return out;
}

Eigen::Vector3d projection_rmse(const Model& model, const TestMaterial& t) {
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), model.components());
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const double e2 = t.norm2(c) - (t.g.col(c).array() / sigma.array()).square().sum();
    out(c) = std::sqrt(std::max(e2, 0.0) / static_cast<double>(model.cell_count()));
  }
  return out;
}

Reconstruction projection_reconstruction(const Model& model, const TestMaterial& t) {
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), model.components());
  const Eigen::MatrixXd coef = t.g.array().colwise() / sigma.array().square();
  RidgeSettings s;
  s.components = model.components();
  s.eta = 0;
  return reconstruction_from_coefficients(model, s, coef);
}

Eigen::MatrixXd material_targets(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < rows[i].count; ++j) {
      const Eigen::Index r = rows[i].rows[j];
      for (int c = 0; c < 3; ++c)
        y(static_cast<Eigen::Index>(i), c) += rows[i].weights[j] * (double(t.mapped(r, c)) - model.mean()[r]);
    }
  return y;
}

Eigen::Vector3d evaluate_rows(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows,
                              const RidgeSettings& s) {
  const Reconstruction r = reconstruct_rows(model, rows, material_targets(model, t, rows), nullptr, s, false);
  return mapped_rmse(model, t, r.coefficients());
}

Eigen::Vector3d material_rmse(const Model& model, const TestMaterial& t, const Material& estimate) {
  const Eigen::MatrixXf x = map_material(estimate, model.cells(), model.reference(), model.cos_weight(), model.mapping());
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c)
    out(c) = std::sqrt((x.col(c) - t.mapped.col(c)).cast<double>().squaredNorm() / static_cast<double>(model.cell_count()));
  return out;
}

Eigen::Vector3d evaluate_ward(const Model& model, const TestMaterial& t, std::span<const RowBlend> rows) {
  std::vector<HalfDiff> dirs;
  std::array<std::vector<double>, 3> values;
  const double eps = model.mapping().eps;
  for (const auto& b : rows) {
    const std::size_t r = static_cast<std::size_t>(b.rows[0]);
    dirs.push_back(merl::cell_angles(merl::cell_of(model.cells()[r])));
    for (int c = 0; c < 3; ++c)
      values[c].push_back(unmap_log_relative(t.mapped(static_cast<Eigen::Index>(r), c), model.reference()[r],
                                             model.cos_weight()[r], eps));
  }
  const analytic::WardMaterial ward(t.name + "-ward", {analytic::fit_ward(dirs, values[0], eps),
                                                       analytic::fit_ward(dirs, values[1], eps),
                                                       analytic::fit_ward(dirs, values[2], eps)});
  return material_rmse(model, t, ward);
}

}  // namespace brdf
