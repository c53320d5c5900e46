#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>

#include "base/checksum.h"
#include "base/error.h"
#include "base/verified_files.h"
#include "brdf/analytic/generator.h"
#include "brdf/material_source.h"
#include "brdf/median.h"
#include "brdf/merl_grid.h"
#include "brdf/model_file.h"
#include "brdf/training.h"
#include "scratch.h"
#include "shared_data.h"

namespace fs = std::filesystem;
namespace merl = brdf::merl;

namespace {

struct Fixture {
  std::vector<brdf::analytic::AnalyticMaterial> mats = brdf::analytic::generate_materials(8, 3);
  std::vector<const brdf::Material*> training, holdout;
  brdf::TrainedModel tm;
  Fixture() {
    for (std::size_t i = 0; i < mats.size(); ++i) (i < 7 ? training : holdout).push_back(&mats[i]);
    tm = brdf::train_model(training, holdout, {});
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// Writes `bytes` as DIR/bad.model and requires opening it to fail with an InputError that names the
// file and contains `what`.
void expect_refused(const fs::path& dir, std::string_view bytes, const std::string& what) {
  const fs::path bad = dir / "bad.model";
  std::ofstream(bad, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  try {
    brdf::Model::open(bad);
    FAIL("accepted: " << what);
  } catch (const brdf::InputError& e) {
    CAPTURE(e.what());
    CHECK(std::string(e.what()).find("bad.model") != std::string::npos);
    CHECK(std::string(e.what()).find(what) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("The model's reference is the per-cell median of the raw values", "[training]") {
  auto& f = fixture();
  REQUIRE(f.tm.cells.size() == merl::kHorizonValidCells);  // analytic materials measure every cell
  for (std::size_t r = 0; r < f.tm.cells.size(); r += 7919) {
    const auto hd = merl::cell_angles(merl::cell_of(f.tm.cells[r]));
    std::vector<float> v;
    for (const auto* m : f.training)
      for (double x : m->eval(hd)) v.push_back(static_cast<float>(x));
    REQUIRE(f.tm.reference[r] == Approx(brdf::median_inplace(v.data(), v.size())).epsilon(1e-6));
  }
}

TEST_CASE("Projecting a training observation onto all components recovers it", "[training]") {
  auto& f = fixture();
  const auto& tm = f.tm;
  const std::size_t p = tm.cells.size();
  const Eigen::Index k = tm.pca.sigma.size();
  CHECK(k == 3 * 7 - 1);
  const auto q = tm.pca.q();
  for (int t : {0, 3, 6}) {
    const Eigen::MatrixXf x = brdf::map_material(*f.training[t], tm.cells, tm.reference, tm.cos_weight, tm.mapping);
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd xc(p);
      for (std::size_t r = 0; r < p; ++r) xc(r) = double(x(r, c)) - tm.mean[r];
      const Eigen::VectorXd coef = q.cast<double>().transpose() * xc;           // Q^T x = S V^T x
      const Eigen::VectorXd c_v = coef.array() / tm.pca.sigma.array();           // V^T x
      const Eigen::VectorXd recon = q.cast<double>() * (c_v.array() / tm.pca.sigma.array()).matrix();  // V V^T x
      const double rmse = std::sqrt((recon - xc).squaredNorm() / p);
      const double scale = std::sqrt(xc.squaredNorm() / p);
      CAPTURE(t, c, rmse, scale);
      CHECK(rmse < 1e-3 * scale + 1e-5);
      // And the coefficients equal the observation's row of U times S.
      const Eigen::VectorXd us = tm.pca.u.row(3 * t + c).transpose().cwiseProduct(tm.pca.sigma);
      CHECK((c_v - us).norm() < 1e-3 * us.norm() + 1e-6);
    }
  }
}

TEST_CASE("Mapping, mean and scaling follow eq. 1-6", "[training]") {
  auto& f = fixture();
  const auto& tm = f.tm;
  const auto q = tm.pca.q();
  const Eigen::Index m = 21;
  for (std::size_t r = 11; r < tm.cells.size(); r += 15013) {
    const auto cell = merl::cell_of(tm.cells[r]);
    const auto hd = merl::cell_angles(cell);
    REQUIRE(tm.cos_weight[r] == Approx(merl::cos_weight(cell, 0.01)));
    // x_j - mu = (Q U^T)_j: rebuild every observation at this cell from the components.
    const Eigen::VectorXd rebuilt = tm.pca.u * q.row(r).cast<double>().transpose();  // A = Q U^T
    double mean = 0;
    for (Eigen::Index j = 0; j < m; ++j) {
      const double rho = f.training[j / 3]->eval(hd)[j % 3];
      const double x = std::log((rho * tm.cos_weight[r] + 1e-3) / (tm.reference[r] * tm.cos_weight[r] + 1e-3));
      mean += x / m;
      REQUIRE(rebuilt(j) + tm.mean[r] == Approx(x).margin(2e-3));
    }
    REQUIRE(tm.mean[r] == Approx(mean).margin(1e-5));
  }
  // Q = V S: column norms are the singular values.
  for (Eigen::Index i = 0; i < tm.pca.sigma.size(); ++i)
    CHECK(q.col(i).cast<double>().norm() == Approx(tm.pca.sigma(i)).epsilon(1e-4));
  // Held-out projection error decreases with k and starts at the mean-only error.
  REQUIRE(tm.holdout.size() == 1);
  const auto& e = tm.holdout[0].rmse_by_k;
  for (std::size_t k = 1; k < e.size(); ++k)
    for (int c = 0; c < 3; ++c) REQUIRE(e[k][c] <= e[k - 1][c] + 1e-9);
  CHECK(e.back()[0] < e.front()[0]);
}

TEST_CASE("Cells a MERL material did not measure are left out of the model", "[training]") {
  auto& f = fixture();
  brdf::MerlTable t;
  for (int c = 0; c < 3; ++c)
    for (std::size_t l = 0; l < merl::kCells; ++l) t.set_fr(c, l, f.mats[0].eval(merl::cell_angles(merl::cell_of(l)))[c]);
  const auto& valid = merl::horizon_valid_cells();
  const std::uint32_t hole = valid[1000];
  t.raw[merl::kCells + hole] = -1.0;  // green unmeasured at one valid cell
  const brdf::MerlFileMaterial merl_mat("holey", std::move(t));
  std::vector<const brdf::Material*> training = {&merl_mat, &f.mats[1], &f.mats[2]};
  const auto tm = brdf::train_model(training, {}, {});
  CHECK(tm.cells.size() == valid.size() - 1);
  CHECK(!std::binary_search(tm.cells.begin(), tm.cells.end(), hole));
  CHECK_THROWS_AS(brdf::train_model(std::vector<const brdf::Material*>{&f.mats[0]}, {}, {}), brdf::InputError);
}

TEST_CASE("Model file: a checked file is trusted until it changes, and a changed one is checked again", "[model]") {
  auto& f = fixture();
  const auto dir = test::scratch_folder("gantry-test", "trusted");
  const fs::path path = dir / "m.model";
  brdf::write_model(path, f.tm);
  const brdf::VerifiedFiles trusted(dir / "verified");
  auto stamps = [&] {
    long n = 0;
    if (fs::exists(trusted.folder()))
      for ([[maybe_unused]] const auto& e : fs::directory_iterator(trusted.folder())) ++n;
    return n;
  };
  CHECK(stamps() == 0);
  const std::uint64_t sum = brdf::Model::open(path, &trusted).checksum();
  CHECK(stamps() == 1);  // checked, so stamped
  CHECK(brdf::Model::open(path, &trusted).checksum() == sum);
  // The payload changed in place (the same size, the header's checksum kept): its status-change time
  // moves, so the stamp no longer holds and the damage is found.
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[bytes.size() - 5] ^= 0x40;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  {
    std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
    out.seekp(static_cast<std::streamoff>(bytes.size() - 5));
    out.put(bytes[bytes.size() - 5]);
  }
  CHECK_THROWS_WITH(brdf::Model::open(path, &trusted), Catch::Matchers::Contains("payload checksum mismatch"));
  // A stamp someone edited is not trusted either: the file is checked again (and passes).
  const fs::path fresh = dir / "fresh.model";
  brdf::write_model(fresh, f.tm);
  brdf::Model::open(fresh, &trusted);
  CHECK(stamps() == 2);
  for (const auto& e : fs::directory_iterator(trusted.folder())) std::ofstream(e.path(), std::ios::app) << "x";
  CHECK(brdf::Model::open(fresh, &trusted).checksum() == sum);
  fs::remove_all(dir);
}

TEST_CASE("Model file: round trip, mmap load, and corrupt or foreign files are errors", "[model]") {
  auto& f = fixture();
  const auto dir = test::scratch_folder("gantry-test", "model");
  const fs::path path = dir / "m.model";
  const std::uint64_t sum = brdf::write_model(path, f.tm);
  const auto model = brdf::Model::open(path);
  CHECK(model.checksum() == sum);
  CHECK(model.checksum_hex() == brdf::hex64(sum));
  CHECK(model.cell_count() == f.tm.cells.size());
  CHECK(model.components() == f.tm.pca.sigma.size());
  CHECK(model.observations() == 21);
  CHECK(model.info().materials == f.tm.materials);
  CHECK(model.info().holdout.size() == 1);
  CHECK(model.mapping().eps == 1e-3);
  CHECK(model.mapping().cos_clip == 0.01);
  CHECK(std::equal(model.cells().begin(), model.cells().end(), f.tm.cells.begin()));
  CHECK(std::equal(model.reference().begin(), model.reference().end(), f.tm.reference.begin()));
  CHECK(std::equal(model.mean().begin(), model.mean().end(), f.tm.mean.begin()));
  CHECK((model.q() - f.tm.pca.q()).cwiseAbs().maxCoeff() == 0.0f);
  CHECK((model.u() - f.tm.pca.u).cwiseAbs().maxCoeff() == 0.0);
  for (std::size_t r = 0; r < model.cell_count(); r += 999) CHECK(model.row_of_cell(model.cells()[r]) == int(r));
  CHECK(model.row_of_cell(merl::linear_index({89, 89, 0})) == -1);
  // Same training, same bytes.
  brdf::write_model(dir / "again.model", f.tm);
  CHECK(brdf::Model::open(dir / "again.model").checksum() == sum);

  auto bytes = [&] {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
  }();
  auto expect = [&](const std::vector<char>& b, const std::string& what) {
    expect_refused(dir, std::string_view(b.data(), b.size()), what);
  };
  expect({bytes.begin(), bytes.end() - 100}, "truncated");
  expect({bytes.begin(), bytes.begin() + 100}, "header alone");
  auto flipped = bytes;
  flipped[bytes.size() - 5] ^= 0x40;
  expect(flipped, "payload checksum");
  auto magic = bytes;
  magic[0] = 'X';
  expect(magic, "magic");
  auto header = bytes;
  header[60] ^= 1;
  expect(header, "header checksum");
  // Metadata that disagrees with the tables, its hashes made to match: the last element of a
  // metadata array blanked out (JSON whitespace keeps every section where it was).
  auto shortened = [&](const std::string& key) {
    std::string b(bytes.begin(), bytes.end());
    const std::size_t open = b.find("\"" + key + "\":[");
    REQUIRE(open != std::string::npos);
    const std::size_t close = b.find(']', open);
    const std::size_t comma = b.rfind(',', close);
    REQUIRE(comma > open);
    std::fill(b.begin() + static_cast<std::ptrdiff_t>(comma), b.begin() + static_cast<std::ptrdiff_t>(close), ' ');
    b = brdf::reseal_model_bytes(b);
    return std::vector<char>(b.begin(), b.end());
  };
  expect(shortened("explained_variance"), "explained variances");
  expect(shortened("peak_ratio"), "peak ratios");
  {
    // Resealing alone changes nothing: the untouched file still loads.
    const std::string same = brdf::reseal_model_bytes(std::string(bytes.begin(), bytes.end()));
    CHECK(same == std::string(bytes.begin(), bytes.end()));
  }
  std::vector<char> merl_like(12 + 3 * merl::kCells * 8, 0);
  expect(merl_like, "magic");
  CHECK_THROWS_AS(brdf::Model::open(dir / "missing.model"), brdf::InputError);
  fs::remove_all(dir);
}

// Values a training could not have written, each in a file whose hashes are made to match (the
// header layout of docs/model.md): the checksums prove a file whole, the bounds prove it sane.
TEST_CASE("Model file: resealed values outside their bounds are errors naming the file and the value", "[model]") {
  auto& f = fixture();
  const auto dir = test::scratch_folder("gantry-test", "model-bounds");
  const fs::path good = dir / "m.model";
  brdf::write_model(good, f.tm);
  const std::string bytes = [&] {
    std::ifstream in(good, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const auto u64 = [&](std::size_t at) {
    std::uint64_t v;
    std::memcpy(&v, bytes.data() + at, 8);
    return v;
  };
  enum { kMeta, kCells, kRows, kRef, kCw, kMean, kSigma, kQ, kU };
  const auto section = [&](int s) { return static_cast<std::size_t>(u64(72 + 16 * s)); };
  const std::size_t k = f.tm.pca.sigma.size();
  // Every case edits one buffer, a copy of the file refilled in place: a 120 MB allocation per case
  // cost most of this test's time in page faults.
  std::string work;
  auto fresh = [&]() -> std::string& { return work.assign(bytes); };
  auto put = [](std::string& b, std::size_t at, auto value) -> std::string& {
    std::memcpy(b.data() + at, &value, sizeof value);
    return b;
  };
  // Replace text in the metadata, padded with spaces to keep its length.
  auto edit = [&](const std::string& from, const std::string& to) -> std::string& {
    std::string& b = fresh();
    const std::size_t at = b.find(from, section(kMeta));
    REQUIRE(at != std::string::npos);
    REQUIRE(to.size() <= from.size());
    b.replace(at, from.size(), to + std::string(from.size() - to.size(), ' '));
    return b;
  };
  auto expect = [&](std::string& b, const std::string& what) {
    b = brdf::reseal_model_bytes(std::move(b));
    expect_refused(dir, b, what);
  };
  REQUIRE_NOTHROW(brdf::Model::open(good));
  REQUIRE(brdf::reseal_model_bytes(bytes) == bytes);

  // Header mapping parameters.
  expect(put(fresh(), 48, 0.0), "eps 0 outside [1e-09, 1000]");
  expect(put(fresh(), 48, std::nan("")), "eps");
  expect(put(fresh(), 56, 2.0), "cos clip 2 outside [1e-09, 1]");
  expect(put(fresh(), 56, 1.0000001), "cos clip");
  // Tables.
  expect(put(fresh(), section(kQ), std::nanf("")), "Q(0, 0)");
  expect(put(fresh(), section(kQ) + 4 * (k - 1), static_cast<float>(2 * f.tm.pca.sigma(k - 1))), "beyond its component's singular value");
  expect(put(fresh(), section(kMean), 3e38f), "mean 3e+38 at row 0");
  expect(put(fresh(), section(kRef) + 4 * 7, -1.0f), "reference -1 at row 7");
  expect(put(fresh(), section(kCw), 0.0f), "cosine weight 0 at row 0");
  expect(put(fresh(), section(kSigma), 1e308), "singular value 1e+308 beyond");
  expect(put(fresh(), section(kSigma) + 8 * (k - 1), 1e-9 * f.tm.pca.sigma(0)), "training never keeps it");
  {
    std::string& b = fresh();
    for (std::size_t i = 0; i < k; ++i) put(b, section(kSigma) + 8 * i, 5e-324);
    expect(b, "singular value 4.940656e-324 below 1e-06 sqrt(cells x observations)");
  }
  expect(put(fresh(), section(kSigma) + 8, f.tm.pca.sigma(2)), "explained variance");
  expect(put(fresh(), section(kU) + 8 * 3, 1.5), "U entry 3 = 1.5");
  // Metadata: types, members, ranges and row shapes, each named by its JSON pointer.
  const std::string role = "\"role\":\"" + f.tm.role + "\"";
  expect(edit(role, "\"role\":1"), "metadata /role: must be a string, not 1");
  expect(edit(role, "\"role\":\"odd\""), "metadata /role: \"odd\" must be one of: all, soft, specular");
  expect(edit("\"split_rule\"", "\"split_rulX\""), "metadata /split_rule: missing");
  {
    const std::size_t at = bytes.find("\"threshold\":", section(kMeta));
    REQUIRE(at != std::string::npos);
    const std::size_t end = bytes.find_first_of(",}", at);
    expect(edit(bytes.substr(at, end - at), "\"threshold\":-1"), "metadata /split_rule/threshold: -1 must lie within");
  }
  {
    // The first held-out row loses its blue error; then the last row goes.
    const std::size_t open = bytes.find("\"rmse_by_k\":[[", section(kMeta));
    REQUIRE(open != std::string::npos);
    const std::size_t row_end = bytes.find(']', open);
    const std::size_t comma = bytes.rfind(',', row_end);
    std::string& b = fresh();
    std::fill(b.begin() + comma, b.begin() + row_end, ' ');
    expect(b, "metadata /holdout/0/rmse_by_k/0: has 2 entries, expected 3");
    const std::size_t last_end = bytes.find("]]", open);
    const std::size_t last_open = bytes.rfind(",[", last_end);
    fresh();
    std::fill(b.begin() + last_open, b.begin() + last_end + 1, ' ');
    expect(b, "held-out errors of");
  }
  fs::remove_all(dir);
}
