#include "brdf/model_lookup.h"

#include <algorithm>
#include <cmath>

namespace brdf {

std::optional<RowBlend> blend_rows(const Model& model, const HalfDiff& hd) {
  const auto u = merl::grid_coordinates(hd);
  const int last[3] = {merl::kThetaHBins - 1, merl::kThetaDBins - 1, merl::kPhiDBins};
  int lo[3];
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const double v = std::clamp(u[a], 0.0, static_cast<double>(last[a]));
    lo[a] = std::min(static_cast<int>(std::floor(v + 1e-9)), last[a]);
    frac[a] = std::clamp(v - lo[a], 0.0, 1.0);
  }
  RowBlend b;
  double total = 0;
  for (int corner = 0; corner < 8; ++corner) {
    int idx[3];
    double w = 1;
    for (int a = 0; a < 3; ++a) {
      const int up = (corner >> a) & 1;
      idx[a] = lo[a] + up;
      w *= up ? frac[a] : 1.0 - frac[a];
    }
    if (w <= 1e-12) continue;
    idx[0] = std::min(idx[0], merl::kThetaHBins - 1);
    idx[1] = std::min(idx[1], merl::kThetaDBins - 1);
    idx[2] %= merl::kPhiDBins;  // phi_d = 180 deg is cell 0 (reciprocity)
    const std::int32_t row = model.row_of_cell(merl::linear_index({idx[0], idx[1], idx[2]}));
    if (row < 0) continue;
    b.rows[b.count] = row;
    b.weights[b.count] = w;
    ++b.count;
    total += w;
  }
  if (b.count == 0) return std::nullopt;
  for (int i = 0; i < b.count; ++i) b.weights[i] /= total;
  return b;
}

std::optional<RowBlend> cell_row(const Model& model, const merl::Cell& cell) {
  const std::int32_t row = model.row_of_cell(merl::linear_index(cell));
  if (row < 0) return std::nullopt;
  RowBlend b;
  b.rows[0] = row;
  b.weights[0] = 1.0;
  b.count = 1;
  return b;
}

ModelPoint model_point(const Model& model, const RowBlend& blend, int components) {
  ModelPoint p;
  p.q = Eigen::VectorXd::Zero(components);
  for (int i = 0; i < blend.count; ++i) {
    const std::size_t r = static_cast<std::size_t>(blend.rows[i]);
    const double w = blend.weights[i];
    p.q += w * Eigen::Map<const Eigen::VectorXf>(model.q_row(r), components).cast<double>();
    p.mean += w * model.mean()[r];
    p.reference += w * model.reference()[r];
    p.cos_weight += w * model.cos_weight()[r];
  }
  return p;
}

}  // namespace brdf
