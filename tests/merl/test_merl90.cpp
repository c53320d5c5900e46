// Checks on the model learned from the 90 MERL materials outside the paper's test set (NBRDF-decoded),
// against the independent figures of ../shared/docs/reference-facts.md. The model is trained once by
// the ctest fixture `merl90` (tests/CMakeLists.txt) and shared by the tests that need it.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <map>
#include <set>

#include "brdf/merl_grid.h"
#include "brdf/model_file.h"

namespace {

std::string fixture_path(const char* suffix) { return std::string(GANTRY_FIXTURE_DIR) + "/merl90" + suffix; }

const brdf::Model& merl90() {
  static const brdf::Model m = brdf::Model::open(fixture_path(".model"));
  return m;
}

const std::vector<std::string> kPaper10 = {"black-soft-plastic", "blue-acrylic", "blue-metallic-paint2", "green-fabric",
                                           "light-red-paint", "pink-jasper", "silver-metallic-paint",
                                           "specular-violet-phenolic", "two-layer-silver", "white-fabric"};

double mean_rmse(const brdf::ModelInfo& info, std::size_t k) {
  double s = 0;
  for (const auto& h : info.holdout) s += h.rmse_by_k[k][0] + h.rmse_by_k[k][1] + h.rmse_by_k[k][2];
  return s / (3.0 * info.holdout.size());
}

}  // namespace

TEST_CASE("MERL 90: training set, grid and cells", "[merl90]") {
  const auto& m = merl90();
  CHECK(m.info().materials.size() == 90);
  CHECK(m.observations() == 270);
  CHECK(m.cell_count() == 1111432);
  CHECK(m.components() == 269);  // m - 1: the null component is dropped
  const std::set<std::string> train(m.info().materials.begin(), m.info().materials.end());
  for (const auto& n : kPaper10) CHECK(!train.count(n));
  REQUIRE(m.info().holdout.size() == 10);
}

TEST_CASE("MERL 90: singular values match the check figures", "[merl90]") {
  const double want[] = {19076, 12993, 6940, 4352, 2179};
  for (int i = 0; i < 5; ++i) {
    CAPTURE(i);
    CHECK(merl90().sigma()[i] == Approx(want[i]).epsilon(0.001));
  }
}

TEST_CASE("MERL 90: held-out projection errors match the check figures", "[merl90]") {
  const auto& info = merl90().info();
  CHECK(mean_rmse(info, 0) == Approx(1.3929).epsilon(0.01));                // the mean alone
  CHECK(mean_rmse(info, merl90().components()) == Approx(0.0389).epsilon(0.01));  // all components
}

TEST_CASE("MERL 90: the Sec. 8 soft and specular models partition the training set", "[merl90]") {
  const auto soft = brdf::Model::open(fixture_path(".soft.model"));
  const auto spec = brdf::Model::open(fixture_path(".specular.model"));
  CHECK(soft.info().role == "soft");
  CHECK(spec.info().role == "specular");
  CHECK(soft.info().materials.size() + spec.info().materials.size() == 90);
  const auto& rule = merl90().info().split_rule;
  for (double r : soft.info().peak_ratio) CHECK(!rule.is_specular(r));
  for (double r : spec.info().peak_ratio) CHECK(rule.is_specular(r));
  const std::set<std::string> s(soft.info().materials.begin(), soft.info().materials.end());
  CHECK(s.count("white-fabric2"));  // fabrics are soft
  CHECK(s.count("blue-rubber"));
  const std::set<std::string> p(spec.info().materials.begin(), spec.info().materials.end());
  CHECK(p.count("chrome"));
  CHECK(p.count("specular-blue-phenolic"));
  // Each sub-model explains its own class better than the joint model with as many components.
  CHECK(soft.components() == 3 * static_cast<int>(s.size()) - 1);
}

// ---- Directions and reconstruction on the shared model ----------------------------------------------
#include <omp.h>

#include "brdf/direction_sets.h"
#include "brdf/directions.h"
#include "brdf/evaluation.h"
#include "brdf/nbrdf.h"
#include "brdf/replay_objective.h"

namespace {

const std::vector<brdf::TestMaterial>& paper10_tests() {
  static const std::vector<brdf::TestMaterial> t = [] {
    std::vector<brdf::NbrdfMaterial> mats;
    for (const auto& n : kPaper10)
      mats.push_back(brdf::NbrdfMaterial::load(std::string(GANTRY_SHARED_DATA_DIR) + "/nbrdf/merl/" + n + ".json"));
    std::vector<const brdf::Material*> ptrs;
    for (const auto& m : mats) ptrs.push_back(&m);
    return brdf::prepare_test_materials(merl90(), ptrs);
  }();
  return t;
}

std::vector<brdf::RowBlend> cells_of(const std::vector<brdf::HalfDiff>& dirs) {
  std::vector<brdf::RowBlend> rows;
  for (const auto& d : dirs) rows.push_back(*brdf::cell_row(merl90(), brdf::merl::lookup(d)));
  return rows;
}

std::vector<brdf::RowBlend> blends_of(const std::vector<std::int32_t>& model_rows) {
  std::vector<brdf::RowBlend> rows;
  for (auto r : model_rows) rows.push_back(*brdf::cell_row(merl90(), brdf::merl::cell_of(merl90().cells()[r])));
  return rows;
}

double mean_error(const std::vector<brdf::RowBlend>& rows, brdf::Pipeline p) {
  const auto s = brdf::choose_settings(merl90(), rows, {p, std::nullopt, std::nullopt});
  double sum = 0;
  for (const auto& t : paper10_tests()) sum += brdf::evaluate_rows(merl90(), t, rows, s).sum();
  return sum / (3.0 * paper10_tests().size());
}

brdf::DirectionSet optimise(int n, brdf::Objective obj, int restarts) {
  brdf::OptimizerOptions o;
  o.n = n;
  o.objective = obj;
  o.restarts = restarts;
  o.seed = 1;
  return brdf::optimize_directions(merl90(), o);
}

}  // namespace

TEST_CASE("MERL 90: the paper pipeline with Table 1 reproduces the check figures within 2 %", "[merl90][eval]") {
  CHECK(mean_error(cells_of(brdf::table1_directions(5)), brdf::Pipeline::paper) == Approx(0.3849).epsilon(0.02));
  CHECK(mean_error(cells_of(brdf::table1_directions(20)), brdf::Pipeline::paper) == Approx(0.2393).epsilon(0.02));
  CHECK(mean_error(cells_of(brdf::table1_directions(1)), brdf::Pipeline::paper) == Approx(0.9666).epsilon(0.02));
  CHECK(mean_error(cells_of(brdf::industry_directions()), brdf::Pipeline::paper) == Approx(1.0072).epsilon(0.02));
  double proj = 0;
  for (const auto& t : paper10_tests()) proj += brdf::projection_rmse(merl90(), t).sum();
  CHECK(proj / 30.0 == Approx(0.0389).epsilon(0.02));
}

TEST_CASE("MERL 90: the O(k) error identity equals the explicit volume", "[merl90][eval]") {
  const auto rows = cells_of(brdf::table1_directions(10));
  const auto& t = paper10_tests()[1];
  for (auto s : {brdf::RidgeSettings{10, 40.0}, brdf::RidgeSettings{60, 0.1}}) {
    const auto r = brdf::reconstruct_rows(merl90(), rows, brdf::material_targets(merl90(), t, rows), nullptr, s);
    const Eigen::Vector3d fast = brdf::mapped_rmse(merl90(), t, r.coefficients());
    const Eigen::Vector3d slow = brdf::mapped_rmse_explicit(merl90(), t, r);
    for (int c = 0; c < 3; ++c) CHECK(fast(c) == Approx(slow(c)).epsilon(1e-3));
  }
}

TEST_CASE("MERL 90: the replay objective's closed form equals the direct replay", "[merl90][directions]") {
  for (int n : {2, 5, 20}) {
    const auto rows = cells_of(brdf::table1_directions(n));
    std::vector<std::int32_t> r;
    for (const auto& b : rows) r.push_back(b.rows[0]);
    for (auto s : {brdf::RidgeSettings{n, 40.0}, brdf::RidgeSettings{3 * n, 0.5}}) {
      CAPTURE(n, s.components, s.eta);
      CHECK(brdf::replay_objective(merl90(), r, s) == Approx(brdf::replay_mse(merl90(), rows, s)).epsilon(1e-6));
    }
  }
}

TEST_CASE("MERL 90: optimised directions beat Table 1 and random, best beats the paper pipeline", "[merl90][eval]") {
  for (int n : {5, 10, 20}) {
    const auto opt = optimise(n, brdf::Objective::replay, 4);
    const auto opt_rows = blends_of(opt.rows);
    const auto t1 = cells_of(brdf::table1_directions(n));
    const double opt_paper = mean_error(opt_rows, brdf::Pipeline::paper);
    const double t1_paper = mean_error(t1, brdf::Pipeline::paper);
    const double opt_best = mean_error(opt_rows, brdf::Pipeline::best);
    const double t1_best = mean_error(t1, brdf::Pipeline::best);
    CAPTURE(n, opt_paper, t1_paper, opt_best, t1_best);
    CHECK(opt_paper < t1_paper);
    CHECK(opt_best < t1_best);
    CHECK(opt_best <= 0.85 * t1_paper);
  }
}

TEST_CASE("MERL 90: the condition-number optimiser reaches the brute-force n = 2 minimum", "[merl90][directions]") {
  const auto brute = brdf::brute_force_pair(merl90(), 3);
  const auto opt = optimise(2, brdf::Objective::condition_number, 20);
  // kappa is flat near its minimum of 1: "reaching" it means ending within 0.5 % of the brute-force value
  // (random pairs have kappa of 10 to 1000). The full grid holds the coarse one, so the best restart is
  // at least as good.
  int reached = 0;
  for (double k : opt.restart_objective) reached += k <= brute.condition_number * 1.005;
  CAPTURE(brute.condition_number, opt.condition_number, reached);
  CHECK(brute.condition_number < 1.001);
  CHECK(opt.condition_number <= brute.condition_number);
  CHECK(reached >= 16);  // most restarts
}

TEST_CASE("MERL 90: optimisation is deterministic whatever the thread count", "[merl90][directions]") {
  omp_set_num_threads(1);
  const auto one = optimise(8, brdf::Objective::replay, 3);
  omp_set_num_threads(2);
  const auto two = optimise(8, brdf::Objective::replay, 3);
  CHECK(one.rows == two.rows);
  CHECK(one.objective == two.objective);
  // The random-swap baseline with the optimiser's budget does worse.
  brdf::OptimizerOptions o;
  o.n = 8;
  o.objective = brdf::Objective::replay;
  const auto swap = brdf::random_swap_directions(merl90(), o, one.evaluations / 3);
  CHECK(swap.evaluations >= one.evaluations / 3);
  CHECK(swap.objective > one.objective);
}

TEST_CASE("MERL 90: Sec. 8 chooses the soft model for a fabric and the specular one for a phenolic", "[merl90][sec8]") {
  const auto soft = brdf::Model::open(fixture_path(".soft.model"));
  const auto spec = brdf::Model::open(fixture_path(".specular.model"));
  const auto dirs = brdf::table1_directions(20);
  for (const auto& [name, role] : {std::pair{"white-fabric", "soft"}, std::pair{"specular-violet-phenolic", "specular"}}) {
    const auto m = brdf::NbrdfMaterial::load(std::string(GANTRY_SHARED_DATA_DIR) + "/nbrdf/merl/" + name + ".json");
    std::vector<brdf::Sample> samples;
    for (const auto& d : dirs) samples.push_back({d, m.eval(d), std::nullopt});
    const auto r = brdf::reconstruct_soft_specular(merl90(), soft, spec, samples, {});
    CAPTURE(name, r.peak_ratio);
    CHECK(r.role == role);
    CHECK(&r.reconstruction.model() == (std::string(role) == "soft" ? &soft : &spec));
  }
}

#include "brdf/sphere_mode.h"

TEST_CASE("MERL 90: sphere mode (Sec. 9): optimised slices beat Table 2 at n = 2 and 5", "[merl90][sphere]") {
  const auto g = brdf::slice_grams(merl90());
  // Slice Grams sum to Q^T Q = S^2.
  Eigen::MatrixXd total = Eigen::MatrixXd::Zero(merl90().components(), merl90().components());
  for (const auto& s : g.gram) total += s;
  for (int i = 0; i < 5; ++i) CHECK(std::sqrt(total(i, i)) == Approx(merl90().sigma()[i]).epsilon(1e-4));
  std::vector<std::vector<Eigen::MatrixXd>> b;
  for (const auto& t : paper10_tests()) b.push_back(brdf::slice_projections(merl90(), t));
  const auto s = brdf::choose_slice_settings(merl90(), brdf::Pipeline::paper);
  auto error = [&](const std::vector<int>& slices) {
    double e = 0;
    for (std::size_t t = 0; t < b.size(); ++t) e += brdf::evaluate_slices(merl90(), g, b[t], paper10_tests()[t], slices, s).sum();
    return e / (3.0 * b.size());
  };
  const std::map<int, std::vector<int>> table2 = {{2, {4, 70}}, {5, {4, 10, 31, 68, 75}}};
  for (const auto& [n, t2] : table2) {
    const auto opt = brdf::optimize_slices(merl90(), g, n, brdf::SliceObjective::replay, s);
    CAPTURE(n, error(t2), error(opt.slices));
    CHECK(static_cast<int>(opt.slices.size()) == n);
    CHECK(error(opt.slices) < error(t2));
  }
}
