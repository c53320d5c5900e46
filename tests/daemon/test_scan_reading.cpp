#include <catch2/catch.hpp>

#include <limits>

#include "base/error.h"
#include "gantryd/engine/scan_reading.h"
#include "gantryd/formats/budget_table.h"

namespace d = gantry::daemon;
using Catch::Matchers::Contains;

namespace {

d::ScanFigures figures(double rmse, double floor) {
  d::ScanFigures f;
  f.n = 20;
  f.mapped_rmse = rmse;
  f.floor_mapped_rmse = floor;
  f.rendering_mean_levels = 2.7;
  f.rendering_max_levels = 45;
  f.floor_mean_levels = 0.2;
  return f;
}

}  // namespace

TEST_CASE("scan reading: the error against the budget's expectation, the model's floor and the rendering in words", "[reading]") {
  const d::ExpectedError e{0.092, 0.010, "12 analytic materials (analytic:2000..)"};
  // 0.10 is within 25 % of 0.092: as the budget expects.
  auto j = d::scan_reading(figures(0.10, 0.01), e);
  CHECK_THAT(j["text"].get<std::string>(), Contains("about the budget's 0.0920 +- 0.0100 for this n over 12 analytic materials"));
  CHECK_THAT(j["text"].get<std::string>(), Contains("most of the error is the samples'"));
  CHECK(j["ratio"].get<double>() == Approx(0.10 / 0.092));
  // 0.40 is 4.3 times 0.092; the floor 0.30 is over 60 % of it: the model's.
  j = d::scan_reading(figures(0.40, 0.30), e);
  CHECK_THAT(j["text"].get<std::string>(), Contains("4.3 times the budget's 0.0920"));
  CHECK_THAT(j["text"].get<std::string>(), Contains("a material harder than those"));
  CHECK_THAT(j["text"].get<std::string>(), Contains("most of the error is the model's"));
  CHECK_THAT(j["text"].get<std::string>(), Contains("2.7 of 255 grey levels on average (45 at most; the projection's 0.2): hard to tell apart"));
  // Two standard errors count as expected even beyond 25 %: 0.13 <= 0.092 + 2 x 0.02.
  CHECK_THAT(d::scan_reading(figures(0.13, 0.01), d::ExpectedError{0.092, 0.02, "x"})["text"].get<std::string>(), Contains("about the budget's"));
  // No budget: no comparison, the rest stays.
  j = d::scan_reading(figures(0.10, 0.01), std::nullopt);
  CHECK(!j.contains("ratio"));
  CHECK_THAT(j["text"].get<std::string>(), !Contains("budget") && Contains("grey levels"));
  CHECK(std::string(d::rendering_words(0.5)) == "indistinguishable side by side");
  CHECK(std::string(d::rendering_words(5)) == "visibly different in places");
  CHECK(std::string(d::rendering_words(8)) == "plainly different");
}

TEST_CASE("budget table: a budget's JSON read back, its materials in words, and refusals naming the field", "[reading]") {
  nlohmann::json rows = nlohmann::json::array();
  for (int n = 1; n <= 3; ++n)
    rows.push_back({{"n", n}, {"planned_time_s", 10.0 * n}, {"expected_mapped_rmse", 0.5 / n}, {"expected_mapped_rmse_se", 0.01},
                    {"worst_mapped_rmse", 0.9}, {"condition_number", n == 1 ? nlohmann::json(nullptr) : nlohmann::json(2.0)}, {"unreachable", 0}});
  nlohmann::json j = {{"rows", rows}, {"restarts", 10}, {"seed", 1}, {"materials", {{"folder", "/lab/m"}, {"count", 12}}}};
  auto t = d::budget_table_from_json(j, "b.json");
  REQUIRE(t.rows.size() == 3);
  CHECK(t.rows[2].expected_mapped_rmse == Approx(0.5 / 3));
  CHECK(t.rows[0].condition_number == std::numeric_limits<double>::infinity());
  CHECK(t.settings.over == "12 materials of /lab/m");
  j["materials"] = {{"first", "analytic:2000"}, {"count", 12}};
  CHECK(d::budget_table_from_json(j, "b.json").settings.over == "12 analytic materials (analytic:2000..)");
  j["rows"][1]["n"] = 5;
  CHECK_THROWS_WITH(d::budget_table_from_json(j, "b.json"), Contains("b.json: rows/1/n: 5 outside [2, 2]"));
  j["rows"][1]["n"] = 2;
  j["rows"][2].erase("planned_time_s");
  CHECK_THROWS_WITH(d::budget_table_from_json(j, "b.json"), Contains("rows/2/planned_time_s: missing"));
  CHECK_THROWS_WITH(d::budget_table_from_json(nlohmann::json::array(), "b.json"), Contains("not a JSON object"));
}
