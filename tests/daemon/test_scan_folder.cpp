// The files of an earlier scan that gantryd reads back (gantryd/formats/scan_folder.h).
#include <catch2/catch.hpp>

#include "base/error.h"
#include "gantryd/formats/scan_folder.h"

using Catch::Matchers::Contains;
namespace d = gantry::daemon;
using nlohmann::json;

TEST_CASE("scan folder: a simulated reference scan's report names its material, a real one's does not", "[scan_folder]") {
  CHECK(d::simulated_material_spec(json::parse(R"({"seeds": {"simulation": 3}, "material": {"spec": "sample:grey-felt"}})"), "r") ==
        std::optional<std::string>("sample:grey-felt"));
  CHECK_FALSE(d::simulated_material_spec(json::parse(R"({"seeds": {}, "material": {"name": "part"}})"), "r").has_value());
  CHECK_FALSE(d::simulated_material_spec(json::parse(R"({"material": {"spec": "x"}})"), "r").has_value());
}

TEST_CASE("scan folder: a malformed report is refused naming the file and the field", "[scan_folder]") {
  const auto refused = [](const char* text, const char* field) {
    CAPTURE(text);
    CHECK_THROWS_WITH(d::simulated_material_spec(json::parse(text), "ref/report.json"),
                      Contains("ref/report.json") && Contains(field));
  };
  refused("[1, 2]", "/ = [1,2]: must be an object");
  refused(R"({"seeds": 7})", "/seeds");
  refused(R"({"seeds": {"simulation": 1}})", "/material");
  refused(R"({"seeds": {"simulation": 1}, "material": "sample:grey-felt"})", "/material");
  refused(R"({"seeds": {"simulation": 1}, "material": {"name": "felt"}})", "/material/spec");
  refused(R"({"seeds": {"simulation": 1}, "material": {"spec": 5}})", "/material/spec");
  refused(R"({"seeds": {"simulation": 1}, "material": {"spec": ""}})", "/material/spec");
}

TEST_CASE("scan folder: a scan resumes only on the poses it planned", "[scan_folder]") {
  const json poses = json::parse(R"([{"index": 0, "axes": {"light": 10.0}}, {"index": 1, "axes": {"light": 20.0}}])");
  CHECK_NOTHROW(d::require_same_poses(json{{"poses", poses}, {"unreachable", json::array()}}, poses, "s/plan.json"));
  json other = poses;
  other[1]["axes"]["light"] = 21.0;
  CHECK_THROWS_WITH(d::require_same_poses(json{{"poses", other}}, poses, "s/plan.json"), Contains("s/plan.json") && Contains("not resumable"));
  CHECK_THROWS_WITH(d::require_same_poses(json::array(), poses, "s/plan.json"), Contains("must be an object"));
  CHECK_THROWS_WITH(d::require_same_poses(json{{"poses", 3}}, poses, "s/plan.json"), Contains("/poses"));
  CHECK_THROWS_WITH(d::require_same_poses(json::object(), poses, "s/plan.json"), Contains("/poses"));
}

TEST_CASE("scan folder: an earlier dry run's file list holds plain file names only", "[scan_folder]") {
  CHECK(d::earlier_run_files(json::parse(R"({"run": "r", "files": ["report.json", "truth.png"]})"), "o/run.json") ==
        std::vector<std::string>{"report.json", "truth.png"});
  CHECK(d::earlier_run_files(json::parse(R"({"run": "r"})"), "o/run.json").empty());
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse(R"({"files": ["report.json", "../etc"]})"), "o/run.json"),
                    Contains("o/run.json") && Contains("/files/1") && Contains("../etc"));
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse(R"({"files": ["a/b"]})"), "o/run.json"), Contains("/files/0"));
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse(R"({"files": [""]})"), "o/run.json"), Contains("/files/0"));
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse(R"({"files": [3]})"), "o/run.json"), Contains("/files/0"));
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse(R"({"files": "report.json"})"), "o/run.json"), Contains("/files"));
  CHECK_THROWS_WITH(d::earlier_run_files(json::parse("null"), "o/run.json"), Contains("must be an object"));
}
