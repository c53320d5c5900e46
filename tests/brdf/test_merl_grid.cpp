#include <catch2/catch.hpp>

#include <cmath>

#include "base/units.h"
#include "brdf/direction_sets.h"
#include "brdf/merl_grid.h"
#include "brdf/named_sets.h"
#include "shared_data.h"

namespace merl = brdf::merl;

TEST_CASE("Linear order is phi_d fastest, theta_h slowest", "[grid]") {
  CHECK(merl::linear_index({0, 0, 1}) == 1);
  CHECK(merl::linear_index({0, 1, 0}) == 180);
  CHECK(merl::linear_index({1, 0, 0}) == 180 * 90);
  CHECK(merl::linear_index({89, 89, 179}) == merl::kCells - 1);
  for (std::size_t l = 0; l < merl::kCells; l += 997) REQUIRE(merl::linear_index(merl::cell_of(l)) == l);
}

TEST_CASE("Every cell's bin start looks up to the cell itself (robust floor)", "[grid]") {
  for (std::size_t l = 0; l < merl::kCells; ++l) {
    const merl::Cell c = merl::cell_of(l);
    const merl::Cell back = merl::lookup(merl::cell_angles(c));
    if (!(back == c)) FAIL("cell " << c.theta_h << "," << c.theta_d << "," << c.phi_d << " looked up as " << back.theta_h
                                   << "," << back.theta_d << "," << back.phi_d);
  }
  // The cases reference-facts.md names: 13/90 squared-bin boundary and 60 deg through radians.
  CHECK(merl::lookup({merl::theta_h_bin_start_rad(13), 0, 0}).theta_h == 13);
  CHECK(merl::lookup({0, 60.0 * brdf::kRadPerDeg, 0}).theta_d == 60);
}

TEST_CASE("Bin layout: squared theta_h bins, 1 deg theta_d and phi_d bins", "[grid]") {
  CHECK(merl::theta_h_bin_start_rad(45) == Approx(22.5 * brdf::kRadPerDeg));
  CHECK(merl::lookup({1.0 * brdf::kRadPerDeg, 0, 0}).theta_h == static_cast<int>(std::floor(std::sqrt(1.0 / 90) * 90)));
  CHECK(merl::lookup({89.999 * brdf::kRadPerDeg, 89.999 * brdf::kRadPerDeg, 179.999 * brdf::kRadPerDeg}) == merl::Cell{89, 89, 179});
  CHECK(merl::lookup({0, 0, 180.0 * brdf::kRadPerDeg}).phi_d == 0);   // folded, documented choice
  CHECK(merl::lookup({0, 0, 190.5 * brdf::kRadPerDeg}).phi_d == 10);  // reciprocity
  CHECK(merl::lookup({0, 0, -10.5 * brdf::kRadPerDeg}).phi_d == 169);
  CHECK(merl::lookup({-0.1, 2.0, 0}) == merl::Cell{0, 89, 0});  // clamped into the grid
}

// The one table of named sets agrees with the sets themselves: each count it names has its
// directions, and no other count does.
TEST_CASE("named direction sets: the table's counts are the sets' own", "[grid]") {
  for (int n = 1; n <= 40; ++n) {
    CAPTURE(n);
    CHECK(brdf::set_has(*brdf::named_set("table1"), n) == !brdf::table1_directions(n).empty());
    CHECK(brdf::set_has(*brdf::named_set("table2"), n) == !brdf::table2_theta_d_rad(n).empty());
    CHECK(brdf::set_has(*brdf::named_set("industry"), n) == (n == static_cast<int>(brdf::industry_directions().size())));
    CHECK(brdf::set_has(*brdf::named_set("optimized"), n));
    CHECK(brdf::set_has(*brdf::named_set("random"), n));
  }
  CHECK(brdf::named_set("Table1") == nullptr);  // a file name, not a set
  CHECK(brdf::named_set("dirs.json") == nullptr);
  CHECK(brdf::counts_text(*brdf::named_set("table1")) == "n = 1, 2, 5, 10 or 20");
  CHECK(brdf::counts_text(*brdf::named_set("industry")) == "n = 5");
  CHECK(brdf::point_set_names() == "optimized, table1, industry or random");
  for (const auto& s : brdf::named_sets()) CHECK(std::string(brdf::set_name(s.set)) == s.name);
}

TEST_CASE("Table 1 directions map to the check cells", "[grid]") {
  const auto doc = test::read_json(test::shared_data() / "check-geometry.json");
  const std::map<std::string, std::vector<std::array<double, 3>>> table1 = {
      {"1", {{0, 66, 0}}},
      {"2", {{2, 40, 24}, {29, 21, 52}}},
      {"5", {{1, 4, 36}, {77, 13, 86}, {8, 79, 85}, {3, 74, 145}, {13, 52, 80}}},
      {"10", {{3, 12, 28}, {63, 19, 89}, {5, 77, 77}, {2, 60, 180}, {15, 4, 130}, {1, 6, 37}, {2, 79, 110},
              {39, 76, 89}, {0, 71, 104}, {5, 75, 180}}},
      {"20", {{9, 12, 69}, {66, 35, 103}, {4, 76, 150}, {3, 79, 107}, {33, 63, 105}, {1, 7, 174}, {21, 8, 180},
              {7, 64, 180}, {6, 73, 180}, {2, 63, 95}, {11, 11, 124}, {6, 74, 123}, {1, 62, 129}, {33, 49, 24},
              {14, 71, 55}, {8, 35, 180}, {31, 77, 91}, {2, 72, 130}, {2, 47, 113}, {10, 43, 68}}}};
  int n = 0;
  for (const auto& [key, dirs] : table1) {
    const auto& cells = doc.at("table1_cells").at(key);
    REQUIRE(cells.size() == dirs.size());
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const auto c = merl::lookup({dirs[i][0] * brdf::kRadPerDeg, dirs[i][1] * brdf::kRadPerDeg, dirs[i][2] * brdf::kRadPerDeg});
      CAPTURE(key, i);
      CHECK(c == merl::Cell{cells[i][0].get<int>(), cells[i][1].get<int>(), cells[i][2].get<int>()});
      ++n;
    }
  }
  CHECK(n == 38);
}

TEST_CASE("Horizon mask and cosine weights at the bin start", "[grid]") {
  const auto& valid = merl::horizon_valid_cells();
  CHECK(valid.size() == merl::kHorizonValidCells);
  CHECK(valid.size() == 1111432);
  CHECK(std::is_sorted(valid.begin(), valid.end()));
  CHECK(merl::horizon_valid({0, 0, 0}));
  CHECK(!merl::horizon_valid({89, 89, 0}));   // theta_h ~ 88 deg, theta_d 89 deg: light below the horizon
  CHECK(merl::horizon_valid({89, 89, 90}));   // phi_d = 90 deg keeps both at cos td cos th > 0
  // cw = max(cos i cos o, c_min)
  const merl::Cell c{30, 20, 45};
  const auto cp = brdf::normal_cosines(merl::cell_angles(c));
  CHECK(merl::cos_weight(c, 0.01) == Approx(cp.cos_light * cp.cos_view));
  CHECK(merl::cos_weight({89, 89, 90}, 0.01) == 0.01);
  for (std::size_t l = 0; l < merl::kCells; l += 101)
    REQUIRE(merl::cos_weight(merl::cell_of(l), 0.01) >= 0.01);
}
