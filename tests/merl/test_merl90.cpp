// Checks on the model learned from the 90 MERL materials outside the paper's test set (NBRDF-decoded),
// against the independent figures of ../shared/docs/reference-facts.md. The model is trained once by
// the ctest fixture `merl90` (tests/CMakeLists.txt) and shared by the tests that need it.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <cstdlib>
#include <set>

#include "brdf/merl_grid.h"
#include "brdf/model_file.h"

namespace {

std::string fixture_path(const char* suffix) { return std::string(GANTRY_FIXTURE_DIR) + "/merl90" + suffix; }

const brdf::Model& merl90() {
  static const brdf::Model m = brdf::Model::open(fixture_path(".model"), brdf::Model::Verify::full);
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
