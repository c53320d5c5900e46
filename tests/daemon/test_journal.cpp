#include <catch2/catch.hpp>

#include <filesystem>

#include "base/error.h"
#include "gantry/config.h"
#include "gantryd/formats/journal.h"
#include "gantryd/formats/scan_request.h"
#include "sim_config.h"

using Catch::Matchers::Contains;
namespace d = gantry::daemon;

namespace {

const gantry::GantryConfig& config() {
  static const auto g = gantry::load_gantry_config(test::sim_config_path().string());
  return g;
}

d::ScanSample sample(int index) {
  d::ScanSample s;
  s.index = index;
  s.planned = {0.1, 0.2, 0.3};
  s.measured = {0.11, 0.21, 0.31};
  s.planned_axes = s.read_back = gantry::AxisValues(config().axes.size(), 1.5);
  s.value.f = {0.1, 0.2, 0.3};
  s.value.sigma = {0.01, 0.01, 0.02};
  s.signal.pixels = {100, 200, 100};
  s.signal.exposures_us = {1000, 4000};
  s.signal.exposure_time_s = 0.005;
  s.move_time_s = 1.25;
  return s;
}

std::string line(const nlohmann::json& j) { return j.dump() + "\n"; }

}  // namespace

TEST_CASE("journal: a sample survives its line", "[journal]") {
  const auto s = sample(3);
  const auto back = d::sample_from_json(config(), d::sample_json(config(), s), 10, "j");
  CHECK(back.index == 3);
  CHECK(back.measured.theta_h_rad == Approx(0.11));
  CHECK(back.value.f[2] == 0.3);
  CHECK(back.value.sigma[2] == 0.02);
  CHECK(back.signal.exposures_us.size() == 2);
  CHECK(back.read_back == s.read_back);
}

TEST_CASE("journal: whole lines are kept, a torn last line is dropped, anything else is refused", "[journal]") {
  const std::string a = line(d::sample_json(config(), sample(0))), b = line(d::sample_json(config(), sample(1)));
  auto j = d::parse_journal(a + b, config(), 4, "J");
  CHECK(j.samples.size() == 2);
  CHECK(!j.torn);
  CHECK(j.valid_bytes == a.size() + b.size());
  j = d::parse_journal(a + b.substr(0, 20), config(), 4, "J");
  CHECK(j.samples.size() == 1);
  REQUIRE(j.torn);
  CHECK_THAT(*j.torn, Contains("J line 2"));
  CHECK(j.valid_bytes == a.size());
  CHECK_THROWS_WITH(d::parse_journal(a + a, config(), 4, "J"), Contains("J line 2: index: 0 journaled twice"));
  // A second measurement (attempt 2) follows its first; journals without the field are first attempts.
  d::ScanSample again = sample(0);
  again.attempt = 2;
  const std::string a2 = line(d::sample_json(config(), again));
  j = d::parse_journal(a + b + a2, config(), 4, "J");
  REQUIRE(j.samples.size() == 3);
  CHECK(j.samples[0].attempt == 1);
  CHECK(j.samples[2].attempt == 2);
  CHECK_THROWS_WITH(d::parse_journal(a2 + a, config(), 4, "J"), Contains("J line 1: attempt: 2 for index 0, which was not measured a first time"));
  CHECK_THROWS_WITH(d::parse_journal(a + a2 + a2, config(), 4, "J"), Contains("J line 3: index: 0 journaled twice as measured once more"));
  auto old_line = d::sample_json(config(), sample(1));
  old_line.erase("attempt");
  CHECK(d::parse_journal(line(old_line), config(), 4, "J").samples[0].attempt == 1);
  old_line["attempt"] = 3;
  CHECK_THROWS_WITH(d::parse_journal(line(old_line), config(), 4, "J"), Contains("attempt: 3 outside [1, 2]"));
  CHECK_THROWS_WITH(d::parse_journal(b.substr(0, 20) + "\n" + a, config(), 4, "J"), Contains("J line 1"));
  CHECK_THROWS_WITH(d::parse_journal(line(d::sample_json(config(), sample(7))), config(), 4, "J"), Contains("index: 7 outside [0, 3]"));
  auto bad = d::sample_json(config(), sample(0));
  bad["rgb"][1] = "x";
  CHECK_THROWS_WITH(d::parse_journal(line(bad), config(), 4, "J"), Contains("rgb/1: \"x\" is not a number"));
  bad = d::sample_json(config(), sample(0));
  bad["axes"].erase("cam_el");
  CHECK_THROWS_WITH(d::parse_journal(line(bad), config(), 4, "J"), Contains("axes: is not an object with one value per configured axis"));
  bad = d::sample_json(config(), sample(0));
  bad["sigma"][0] = -1;
  CHECK_THROWS_WITH(d::parse_journal(line(bad), config(), 4, "J"), Contains("sigma/0: -1 outside"));
  CHECK_THROWS_AS(d::parse_journal(std::string(200, '[') + "\n", config(), 4, "J"), brdf::InputError);
  // As strict as a fresh measurement, which clamps f at 0 (a resume used to accept rgb -5 and fail
  // only after measuring the rest).
  bad = d::sample_json(config(), sample(0));
  bad["rgb"] = {-5, -5, -5};
  CHECK_THROWS_WITH(d::parse_journal(line(bad), config(), 4, "J"), Contains("rgb/0: -5 outside [0"));
  bad["rgb"] = {0.1, 2e7, 0.1};
  CHECK_THROWS_WITH(d::parse_journal(line(bad), config(), 4, "J"), Contains("rgb/1"));
  // JSON after a NUL byte used to be ignored (nlohmann's lexer ends the text there).
  CHECK_THROWS_WITH(d::parse_journal(a.substr(0, a.size() - 1) + std::string(1, '\0') + "x\n", config(), 4, "J"), Contains("NUL byte"));
}

TEST_CASE("scan request: fields are checked by name, value and bound", "[request]") {
  const auto ok = d::scan_request_from_json({{"name", "panel 7"}, {"samples", 12}, {"operator", "kim"}});
  CHECK(ok.samples == 12);
  CHECK(ok.operator_name == "kim");
  CHECK(d::scan_request_from_json(d::to_json(ok)).name == "panel 7");
  auto bad = [](const nlohmann::json& j) {
    try {
      d::scan_request_from_json(j);
    } catch (const d::RequestError& e) {
      return e.field() + " | " + e.what();
    }
    return std::string("accepted");
  };
  CHECK_THAT(bad({{"samples", 5}}), Contains("name | name: missing"));
  CHECK_THAT(bad({{"name", "x"}, {"samples", 0}}), Contains("samples: 0 outside [1, 200]"));
  CHECK_THAT(bad({{"name", "x"}, {"samples", 2.5}}), Contains("samples: 2.5 is not a whole number"));
  CHECK_THAT(bad({{"name", "x"}, {"samples", "5"}}), Contains("samples: \"5\" is not a number"));
  CHECK_THAT(bad({{"name", "x"}, {"samples", 1e300}}), Contains("samples"));
  CHECK_THAT(bad({{"name", "x"}, {"sample", 5}}), Contains("sample | sample: unknown field"));
  CHECK_THAT(bad({{"name", ""}}), Contains("name: must not be empty"));
  CHECK_THAT(bad({{"name", "a\nb"}}), Contains("control character"));
  CHECK_THAT(bad({{"name", "x"}, {"reconstruction", "fast"}}), Contains("reconstruction: \"fast\" is not paper or best"));
  CHECK_THAT(bad({{"name", "x"}, {"render", 1}}), Contains("render: 1 is not true or false"));
  CHECK_THAT(bad(nlohmann::json::array()), Contains("is not a JSON object"));
  CHECK(d::scan_request_from_json({{"name", "x"}, {"samples", 4.0}}).samples == 4);
  // 128 characters, not bytes: 128 two-byte characters are within the limit, 129 are not.
  std::string e128;
  for (int i = 0; i < 128; ++i) e128 += "\xc3\xa9";
  CHECK(d::scan_request_from_json({{"name", e128}}).name == e128);
  CHECK_THAT(bad({{"name", e128 + "\xc3\xa9"}}), Contains("name: longer than 128 characters"));
}
