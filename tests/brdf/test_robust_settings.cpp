// Cross-validated (k, eta), the outlier check and the rendered-image error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "brdf/evaluation.h"
#include "brdf/image_difference.h"
#include "brdf/settings_cv.h"
#include "small_model.h"

using test::samples_of;
using test::small;

namespace {

std::vector<brdf::RowBlend> rows_of(const std::vector<brdf::Sample>& s) {
  std::vector<brdf::RowBlend> r;
  for (const auto& x : s) r.push_back(*brdf::blend_rows(small().model, x.direction));
  return r;
}

}  // namespace

TEST_CASE("Cross-validation errors equal the explicit held-out reconstruction in the cell volume", "[settings]") {
  const auto& model = small().model;
  const auto folds = brdf::cv_folds(model);
  REQUIRE(folds->folds.size() == 10);  // 10 materials, one held out per fold
  REQUIRE(brdf::cv_folds(model).get() == folds.get());  // cached
  // 8 samples for k = 6 are solved through A_k^T A_k, 5 through A_k A_k^T (settings_cv.cpp).
  const auto [n, k] = GENERATE(std::pair<std::size_t, int>{8, 6}, std::pair<std::size_t, int>{5, 6});
  const auto rows = rows_of(samples_of(small().mats[0], n, 5));
  const double eta = 0.5;
  // Fold 3 by hand: V = Q S^-1 over every cell, the fold basis V W L', the held-out volumes V d_h.
  const brdf::CvFold& f = folds->folds[3];
  const Eigen::Index K = model.components(), p = static_cast<Eigen::Index>(model.cell_count());
  Eigen::MatrixXd v = model.q().cast<double>();
  for (Eigen::Index j = 0; j < K; ++j) v.col(j) /= model.sigma()[static_cast<std::size_t>(j)];
  const Eigen::MatrixXd basis = v * f.basis.leftCols(k);  // p x k, Q_f
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), k);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const brdf::ModelPoint pt = brdf::model_point(model, rows[i], static_cast<int>(K));
    Eigen::VectorXd vr(K);
    for (Eigen::Index j = 0; j < K; ++j) vr(j) = pt.q(j) / model.sigma()[static_cast<std::size_t>(j)];
    a.row(static_cast<Eigen::Index>(i)) = (vr.transpose() * f.basis.leftCols(k));
  }
  double sum = 0;
  for (Eigen::Index h = 0; h < f.held.cols(); ++h) {
    const Eigen::VectorXd truth = v * f.held.col(h);
    Eigen::VectorXd y(a.rows());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const brdf::ModelPoint pt = brdf::model_point(model, rows[i], static_cast<int>(K));
      Eigen::VectorXd vr(K);
      for (Eigen::Index j = 0; j < K; ++j) vr(j) = pt.q(j) / model.sigma()[static_cast<std::size_t>(j)];
      y(static_cast<Eigen::Index>(i)) = vr.dot(f.held.col(h));
    }
    const Eigen::VectorXd c = (a.transpose() * a + eta * Eigen::MatrixXd::Identity(k, k)).ldlt().solve(a.transpose() * y);
    sum += std::sqrt((basis * c - truth).squaredNorm() / static_cast<double>(p));
  }
  const double explicit_mean = sum / static_cast<double>(f.held.cols());
  brdf::CvFolds one;
  one.folds = {f};
  one.cells = folds->cells;
  const int ks[] = {k};
  const double etas[] = {eta};
  const double fast = brdf::cv_errors(model, one, rows, ks, etas, 0.0)[0][0];
  CHECK(fast == Approx(explicit_mean).epsilon(1e-4));
  // The noise term only adds.
  CHECK(brdf::cv_errors(model, one, rows, ks, etas, 0.1)[0][0] > fast);
}

TEST_CASE("best uses a held-out choice only when it beats the paper's settings by the margin", "[settings]") {
  const auto& model = small().model;
  const auto rows = rows_of(samples_of(small().mats[4], 10, 9));
  brdf::ReconstructionOptions o;
  const brdf::SettingsChoice c = brdf::choose_settings_cv(model, rows, o);
  REQUIRE(std::isfinite(c.cv_rmse));
  REQUIRE(std::isfinite(c.paper_cv_rmse));
  CHECK(c.cv_rmse <= c.paper_cv_rmse);
  if (!c.fallback) CHECK(c.cv_rmse <= (1 - o.cv_margin) * c.paper_cv_rmse);
  o.cv_margin = 1.0;  // nothing can be that much better: the paper's settings
  const brdf::SettingsChoice paper = brdf::choose_settings_cv(model, rows, o);
  CHECK(paper.fallback);
  CHECK(paper.settings.eta == 40.0);  // the kernel prior on all components, with the paper's eta
  CHECK(paper.settings.kernel_width == 1.0);
  CHECK(paper.settings.components == model.components());
  o.kernel_width = 0;  // `ridge`: eq. 12 with the paper's k
  const brdf::SettingsChoice ridge = brdf::choose_settings_cv(model, rows, o);
  CHECK(ridge.settings.components == 10);
  CHECK(ridge.settings.kernel_width == 0);
  o.pipeline = brdf::Pipeline::paper;
  CHECK(brdf::choose_settings(model, rows, o).components == 10);
}

TEST_CASE("A sample far off the rest is left out and named, clean samples are kept", "[outliers]") {
  const auto& model = small().model;
  const auto& mat = small().mats[3];
  auto s = samples_of(mat, 20, 11);
  const brdf::Reconstruction clean = brdf::reconstruct(model, s, {});
  CHECK(clean.rejected().empty());
  REQUIRE(clean.outlier_scores().size() == 20);
  const brdf::Material* p = &mat;
  const auto t = brdf::prepare_test_materials(model, std::span<const brdf::Material* const>(&p, 1));
  // The sample made bad is the one that reflects most (largest f cw): a zero where the material is
  // darker than the mapping's floor (f cw below eps, eq. 1) is not off the rest, in any mapping.
  std::size_t bright = 0;
  const auto fcw = [&](const brdf::Sample& x) {
    const auto c = brdf::normal_cosines(x.direction);
    return x.rgb[1] * c.cos_light * c.cos_view;
  };
  for (std::size_t i = 1; i < s.size(); ++i)
    if (fcw(s[i]) > fcw(s[bright])) bright = i;
  auto without = s;
  without.erase(without.begin() + static_cast<std::ptrdiff_t>(bright));
  const brdf::Reconstruction nineteen = brdf::reconstruct(model, without, {});
  REQUIRE(nineteen.rejected().empty());
  for (const double factor : {1e6, 0.0}) {
    auto bad = s;
    for (double& v : bad[bright].rgb) v *= factor;
    const brdf::Reconstruction r = brdf::reconstruct(model, bad, {});
    REQUIRE(r.rejected().size() == 1);
    CHECK(r.rejected()[0].index == static_cast<int>(bright));
    CHECK(r.rejected()[0].score > 5.0);
    CHECK(r.rows().size() == 19);
    // Left out means the reconstruction of the other 19 samples.
    CHECK(r.settings().components == nineteen.settings().components);
    CHECK(r.settings().eta == nineteen.settings().eta);
    CHECK((r.coefficients() - nineteen.coefficients()).norm() < 1e-9 * nineteen.coefficients().norm());
    brdf::ReconstructionOptions keep;
    keep.reject_outliers = false;
    const brdf::Reconstruction kept = brdf::reconstruct(model, bad, keep);
    CHECK(kept.rejected().empty());
    CHECK(brdf::mapped_rmse(model, t[0], kept.coefficients()).mean() > brdf::mapped_rmse(model, t[0], r.coefficients()).mean());
  }
  // Too few samples to tell which one is wrong: nothing is left out.
  auto few = samples_of(mat, 5, 11);
  for (double& v : few[2].rgb) v *= 1e6;
  CHECK(brdf::reconstruct(model, few, {}).rejected().empty());
  // At most floor((n - 1) / 4) samples are left out, however many disagree.
  auto many = s;
  for (int i = 0; i < 10; ++i)
    for (double& v : many[static_cast<std::size_t>(i)].rgb) v *= 1e6;
  CHECK(brdf::reconstruct(model, many, {}).rejected().size() <= 4);
}

TEST_CASE("With more samples than components the outlier check still finds the bad ones, and only those", "[outliers]") {
  const auto& model = small().model;
  const std::size_t n = static_cast<std::size_t>(3 * model.components());
  auto s = samples_of(small().mats[3], n, 13);
  REQUIRE(s.size() > static_cast<std::size_t>(model.components()));  // the Woodbury form of outliers.cpp
  const brdf::Reconstruction clean = brdf::reconstruct(model, s, {});
  CHECK(clean.rejected().empty());
  // Three samples made bad: the three brightest (see above), one a zero and two far too bright.
  std::vector<std::size_t> order(s.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto fcw = [&](std::size_t i) {
    const auto c = brdf::normal_cosines(s[i].direction);
    return s[i].rgb[1] * c.cos_light * c.cos_view;
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fcw(a) > fcw(b); });
  auto bad = s;
  const double factors[] = {0.0, 1e6, 50.0};
  for (std::size_t b = 0; b < 3; ++b)
    for (double& v : bad[order[b]].rgb) v *= factors[b];
  const brdf::Reconstruction r = brdf::reconstruct(model, bad, {});
  std::vector<int> out;
  for (const auto& x : r.rejected()) out.push_back(x.index);
  std::sort(out.begin(), out.end());
  std::vector<int> want = {static_cast<int>(order[0]), static_cast<int>(order[1]), static_cast<int>(order[2])};
  std::sort(want.begin(), want.end());
  CHECK(out == want);
  CHECK(r.rows().size() == n - 3);
  // However many disagree, at most floor((n - 1) / 4) are left out.
  auto many = s;
  for (std::size_t i = 0; i < n / 2; ++i)
    for (double& v : many[i].rgb) v *= 1e6;
  CHECK(brdf::reconstruct(model, many, {}).rejected().size() <= (n - 1) / 4);
}

TEST_CASE("Image difference: identical renderings are 0, a changed pixel counts on the disc only", "[render]") {
  const auto& mat = small().mats[1];
  const brdf::RenderOptions o{64, 2.0};
  const brdf::Image a = brdf::render_sphere(mat, o);
  brdf::ImageDifference d = brdf::image_difference(a, a);
  CHECK(d.mean_levels == 0);
  CHECK(d.max_levels == 0);
  CHECK(d.fraction_over_4 == 0);
  CHECK(d.pixels > 3000);  // pi 32^2 = 3217
  CHECK(d.pixels < 3300);
  brdf::Image b = a;
  b.rgb[3 * (32 * 64 + 32) + 1] = static_cast<std::uint8_t>(b.rgb[3 * (32 * 64 + 32) + 1] > 127 ? 0 : 255);  // the centre
  b.rgb[0] = static_cast<std::uint8_t>(b.rgb[0] ^ 0xff);                                                       // a corner
  d = brdf::image_difference(b, a);
  CHECK(d.max_levels >= 128);
  CHECK(d.fraction_over_4 == Approx(1.0 / d.pixels));
  CHECK(d.mean_levels == Approx(static_cast<double>(d.max_levels) / d.pixels));
  // A reconstruction from many samples renders close to its material.
  const brdf::Reconstruction r = brdf::reconstruct(small().model, samples_of(mat, 60, 4), {});
  const brdf::ReconstructedMaterial rm("r", r);
  const brdf::ImageDifference close = brdf::sphere_image_difference(rm, mat, o);
  CHECK(close.mean_levels < 3.0);
}
