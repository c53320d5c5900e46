#include "brdf/analytic/lobes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "brdf/analytic/fresnel.h"

namespace brdf::analytic {
namespace {

constexpr double kInvPi = 1.0 / std::numbers::pi;

Rgb scale(const Rgb& c, double s) { return {c[0] * s, c[1] * s, c[2] * s}; }

}  // namespace

struct LobeEvaluator::Visitor {
  explicit Visitor(LobeEvaluator& ev) : e(ev), wi(ev.wi_), wo(ev.wo_) {}
  LobeEvaluator& e;
  const Eigen::Vector3d& wi;
  const Eigen::Vector3d& wo;

  Rgb operator()(const Lambertian& l) const { return scale(l.albedo, kInvPi); }

  Rgb operator()(const EdgeDarkDiffuse& l) const {
    const double ti = 1.0 - l.edge * std::pow(1.0 - std::clamp(wi.z(), 0.0, 1.0), 5.0);
    const double to = 1.0 - l.edge * std::pow(1.0 - std::clamp(wo.z(), 0.0, 1.0), 5.0);
    return scale(l.albedo, kInvPi * ti * to);
  }
  Rgb operator()(const OrenNayar& l) const {
    const double s2 = l.sigma_rad * l.sigma_rad;
    const double A = 1.0 - 0.5 * s2 / (s2 + 0.33);
    const double B = 0.45 * s2 / (s2 + 0.09);
    const double ti = std::acos(std::clamp(wi.z(), -1.0, 1.0)), to = std::acos(std::clamp(wo.z(), -1.0, 1.0));
    const double ri = std::hypot(wi.x(), wi.y()), ro = std::hypot(wo.x(), wo.y());
    const double cos_dphi = (ri > 1e-12 && ro > 1e-12) ? (wi.x() * wo.x() + wi.y() * wo.y()) / (ri * ro) : 0.0;
    const double a = std::max(ti, to), b = std::min(ti, to);
    return scale(l.albedo, kInvPi * (A + B * std::max(0.0, cos_dphi) * std::sin(a) * std::tan(b)));
  }

  Rgb operator()(const MicrofacetLobe& l) const {
    const Eigen::Vector3d& h = e.half();
    const double ci = wi.z(), co = wo.z();
    const double common = ndf(l.distribution, h.z(), l.alpha) * smith_g1(l.distribution, ci, l.alpha) *
                          smith_g1(l.distribution, co, l.alpha) / (4.0 * ci * co);
    const Rgb F = eval_fresnel(l.fresnel, std::clamp(wi.dot(h), 0.0, 1.0));
    return {l.tint[0] * F[0] * common, l.tint[1] * F[1] * common, l.tint[2] * F[2] * common};
  }

  Rgb operator()(const GtrLobe& l) const {
    const Eigen::Vector3d& h = e.half();
    const double ci = wi.z(), co = wo.z();
    const double cos_d = std::clamp(wi.dot(h), 0.0, 1.0);
    double factor = 1.0, alpha_scale = 1.0;
    if (l.shape) factor = e.shape_factor_of(*l.shape), alpha_scale = shape_alpha_scale(*l.shape, e.shape_angles());
    double alpha = l.alpha, ln_norm;
    if (alpha_scale != 1.0) {
      alpha = std::min(alpha * alpha_scale, std::max(alpha, kWidthAlphaMax));
      ln_norm = gtr_ln_norm(alpha, l.gamma);
    } else {
      ln_norm = std::isnan(l.ln_norm) ? gtr_ln_norm(l.alpha, l.gamma) : l.ln_norm;
    }
    const double common = gtr_ndf(h.z(), alpha, l.gamma, ln_norm) *
                          smith_g1(Distribution::ggx, ci, l.alpha) * smith_g1(Distribution::ggx, co, l.alpha) /
                          (4.0 * (l.cos_power == 1.0 ? ci * co : std::pow(ci * co, l.cos_power)));
    const Rgb F = eval_fresnel(l.fresnel, cos_d);
    const double shaped = common * factor;
    return {l.tint[0] * F[0] * shaped, l.tint[1] * F[1] * shaped, l.tint[2] * F[2] * shaped};
  }
  Rgb operator()(const Retroreflective& l) const {
    const double g = std::acos(std::clamp(wi.dot(wo), -1.0, 1.0));
    return scale(l.albedo, std::exp(-g * g / (2.0 * l.width_rad * l.width_rad)));
  }

  Rgb operator()(const Sheen& l) const {
    const Eigen::Vector3d& h = e.half();
    const double sin_h = std::sqrt(std::max(0.0, 1.0 - h.z() * h.z()));
    const double inv_r = 1.0 / l.roughness;
    const double D = (2.0 + inv_r) * std::pow(sin_h, inv_r) / (2.0 * std::numbers::pi);
    const double ci = wi.z(), co = wo.z();
    return scale(l.color, D / (4.0 * (ci + co - ci * co)));
  }
};

namespace {

struct FresnelEval {
  double cos_i;
  Rgb operator()(const SchlickFresnel& f) const {
    return {fresnel_schlick(f.f0[0], cos_i), fresnel_schlick(f.f0[1], cos_i), fresnel_schlick(f.f0[2], cos_i)};
  }
  Rgb operator()(const DielectricFresnel& f) const {
    const double v = fresnel_dielectric(cos_i, f.eta);
    return {v, v, v};
  }
  Rgb operator()(const ConductorFresnel& f) const {
    return {fresnel_conductor(cos_i, f.eta[0]), fresnel_conductor(cos_i, f.eta[1]), fresnel_conductor(cos_i, f.eta[2])};
  }
};

}  // namespace

double gtr_ln_norm(double alpha, double gamma) {
  const double a2 = alpha * alpha;
  const double g1 = gamma - 1.0;
  const double ln_a = std::log(alpha);
  // ln c, c = (gamma - 1)(alpha^2 - 1) / (pi (1 - alpha^(-2 (gamma - 1)))), in logs so that a sharp,
  // high-gamma lobe neither overflows nor divides 0 by 0: with x = -2 (gamma - 1) ln alpha,
  // ln |1 - e^x| = x + log1p(-e^-x) for x > 0 and log1p(-e^x) for x < 0.
  if (std::abs(g1) < 1e-9) return std::log1p(-a2) - std::log(2.0 * std::numbers::pi) - std::log(-ln_a);
  const double x = -2.0 * g1 * ln_a;
  const double ln_den = x > 0 ? x + std::log1p(-std::exp(-x)) : std::log1p(-std::exp(x));
  return std::log(std::abs(g1)) + std::log1p(-a2) - std::log(std::numbers::pi) - ln_den;
}

double gtr_ndf(double cos_theta_h, double alpha, double gamma, double ln_norm) {
  if (cos_theta_h <= 0.0) return 0.0;
  return std::exp(ln_norm - gamma * std::log(1.0 + (alpha * alpha - 1.0) * cos_theta_h * cos_theta_h));
}

double gtr_ndf(double cos_theta_h, double alpha, double gamma) {
  return gtr_ndf(cos_theta_h, alpha, gamma, gtr_ln_norm(alpha, gamma));
}

Rgb eval_fresnel(const Fresnel& f, double cos_i) { return std::visit(FresnelEval{cos_i}, f); }

const Eigen::Vector3d& LobeEvaluator::half() {
  if (!half_) half_ = (wi_ + wo_).normalized();
  return *half_;
}

const LobeShapeAngles& LobeEvaluator::shape_angles() {
  if (!angles_) angles_ = lobe_shape_angles(half().z(), std::clamp(wi_.dot(half()), 0.0, 1.0));
  return *angles_;
}

double LobeEvaluator::shape_factor_of(const LobeShape& shape) {
  if (!factor_knots_ || factor_knots_->ln_half != shape.ln_half || factor_knots_->ln_diff != shape.ln_diff) {
    factor_ = shape_factor(shape, shape_angles());
    factor_knots_ = shape;
  }
  return factor_;
}

Rgb LobeEvaluator::operator()(const Lobe& lobe) { return std::visit(Visitor{*this}, lobe); }
Rgb LobeEvaluator::operator()(const GtrLobe& lobe) { return Visitor{*this}(lobe); }
Rgb LobeEvaluator::operator()(const EdgeDarkDiffuse& lobe) { return Visitor{*this}(lobe); }

Rgb eval_lobe(const Lobe& lobe, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) {
  return LobeEvaluator(wi, wo)(lobe);
}

}  // namespace brdf::analytic
