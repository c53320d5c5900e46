#include "qc/difference_scale.h"

#include <algorithm>
#include <cassert>
#include <string>

#include <Eigen/Core>

#include "base/error.h"
#include "brdf/mapping.h"
#include "brdf/model_lookup.h"

namespace brdf::qc {

namespace {

// Mean square over the columns of x (one signal each, rows the directions) after each column's mean.
double centred_mean_square(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd c = x.rowwise() - x.colwise().mean();
  return c.squaredNorm() / static_cast<double>(c.size());
}

}  // namespace

double difference_scale(const Model& model, std::span<const Sample> part, std::span<const Sample> reference) {
  assert(part.size() == reference.size());
  const Eigen::Index n = static_cast<Eigen::Index>(part.size()), K = model.components();
  if (n < 2) return 0;
  const double eps = model.mapping().eps;
  Eigen::MatrixXd d(n, 3), a(n, K);
  double noise = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Sample& p = part[static_cast<std::size_t>(i)];
    const Sample& r = reference[static_cast<std::size_t>(i)];
    const auto blend = blend_rows(model, p.direction);
    if (!blend) throw InputError("sample " + std::to_string(i) + ": no model cell near this direction");
    const ModelPoint m = model_point(model, *blend, static_cast<int>(K));
    a.row(i) = m.q.transpose();
    for (int c = 0; c < 3; ++c) {
      // The reference's value is mapped at the part's direction: within kSameDirectionRad of its own.
      d(i, c) = map_log_relative(p.rgb[c], m.reference, m.cos_weight, eps) -
                map_log_relative(r.rgb[c], m.reference, m.cos_weight, eps);
      // Delta method (reconstruction.h): sigma_x = sigma cw / (rho cw + eps).
      for (const Sample* s : {&p, &r})
        if (s->sigma) {
          const double sx = (*s->sigma)[c] * m.cos_weight / (s->rgb[c] * m.cos_weight + eps);
          noise += sx * sx;
        }
    }
  }
  // Training observation o deviates from the mean by Q U_o^T (prediction.h): at these directions A U^T.
  const Eigen::MatrixXd training = a * model.u().transpose();
  const double spread = centred_mean_square(training);
  if (!(spread > 0)) return 0;
  // Centring n values leaves (n - 1) / n of their noise variance.
  const double excess = centred_mean_square(d) - noise / static_cast<double>(d.size()) * static_cast<double>(n - 1) / static_cast<double>(n);
  return std::sqrt(std::max(excess, 0.0) / spread);
}

}  // namespace brdf::qc
