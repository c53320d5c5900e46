// The plan cache (gantryd/engine/plan_cache.h, gantryd/formats/plan_cache_file.h): an entry gives back
// the plan that was stored, a changed input is another entry, a damaged or foreign one is refused with
// what is wrong and replaced by the plan computed again.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/error.h"
#include "gantryd/engine/scan_job.h"
#include "scratch.h"
#include "sim_config.h"

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
namespace d = gantry::daemon;

namespace {

struct Planned {
  std::unique_ptr<d::ScanSession> session =
      std::make_unique<d::ScanSession>(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
  d::ScanRequest request = [] {
    d::ScanRequest r;
    r.samples = 6;
    r.restarts = 2;
    r.seed = 5;
    return r;
  }();
  d::PlanCacheKey key = [this] {
    return d::PlanCacheKey{d::program_identity(), session->model().checksum_hex(), session->gantry().config.hash,
                           request.directions, request.samples, request.seed, request.restarts};
  }();
  const d::ScanPlan& plan = session->plan(request);
};

const Planned& planned() {
  static const Planned p;
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void same_plan(const d::ScanPlan& a, const d::ScanPlan& b) {
  REQUIRE(a.cells.size() == b.cells.size());
  for (std::size_t i = 0; i < a.cells.size(); ++i) CHECK(a.cells[i] == b.cells[i]);
  CHECK(a.condition_number == b.condition_number);
  CHECK(a.reachable_cells == b.reachable_cells);
  CHECK(a.json == b.json);
  REQUIRE(a.plan.poses.size() == b.plan.poses.size());
  for (std::size_t i = 0; i < a.plan.poses.size(); ++i) {
    const auto &p = a.plan.poses[i], &q = b.plan.poses[i];
    CHECK(p.index == q.index);
    CHECK(p.pose.axes == q.pose.axes);
    CHECK(p.pose.arms.light == q.pose.arms.light);
    CHECK(p.pose.arms.camera == q.pose.arms.camera);
    CHECK(p.pose.swapped == q.pose.swapped);
    CHECK(p.pose.rotation_rad == q.pose.rotation_rad);
    CHECK(p.move_time_s == q.move_time_s);
    CHECK(p.direction.theta_h_rad == q.direction.theta_h_rad);
  }
  CHECK(a.plan.planned_time_s == b.plan.planned_time_s);
  CHECK(a.plan.table_order_time_s == b.plan.table_order_time_s);
  CHECK(a.plan.unreachable.size() == b.plan.unreachable.size());
}

}  // namespace

TEST_CASE("plan cache: an entry gives back the stored plan, number for number", "[plan-cache]") {
  const auto& p = planned();
  REQUIRE(!d::program_identity().empty());
  REQUIRE(p.plan.reachable_cells);
  const std::string text = d::plan_cache_entry(p.key, p.plan);
  const d::ScanPlan back = d::parse_plan_cache_entry(text, p.key, p.session->gantry().config, "entry.json");
  same_plan(p.plan, back);
  // Written again, the entry is the same bytes.
  CHECK(d::plan_cache_entry(p.key, back) == text);
}

TEST_CASE("plan cache: every input that decides a plan is in its key", "[plan-cache]") {
  const auto& p = planned();
  const std::string base = p.key.file_name();
  auto changed = [&](auto edit) {
    d::PlanCacheKey k = p.key;
    edit(k);
    return k.file_name();
  };
  CHECK(changed([](auto& k) { k.program += "x"; }) != base);
  CHECK(changed([](auto& k) { k.model_checksum = "0000000000000000"; }) != base);
  CHECK(changed([](auto& k) { k.config_hash = "0000000000000000"; }) != base);
  CHECK(changed([](auto& k) { k.set = "table1"; }) != base);
  CHECK(changed([](auto& k) { k.n += 1; }) != base);
  CHECK(changed([](auto& k) { k.seed += 1; }) != base);
  CHECK(changed([](auto& k) { k.restarts += 1; }) != base);
  // An entry read under another key is refused, whatever its file is called.
  d::PlanCacheKey other = p.key;
  other.seed += 1;
  CHECK_THROWS_WITH(d::parse_plan_cache_entry(d::plan_cache_entry(p.key, p.plan), other, p.session->gantry().config, "e.json"),
                    Contains("e.json: /key = ") && Contains("is not this plan's key"));
}

TEST_CASE("plan cache: a damaged or foreign entry is refused, naming the file and what is wrong", "[plan-cache]") {
  const auto& p = planned();
  const auto& g = p.session->gantry().config;
  const std::string text = d::plan_cache_entry(p.key, p.plan);
  auto refused = [&](const std::string& t) {
    try {
      d::parse_plan_cache_entry(t, p.key, g, "cache/e.json");
    } catch (const brdf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // One digit of a pose's axis changed: the checksum no longer matches.
  std::string edited = text;
  const auto at = edited.find("\"move_time_s\":") + 15;
  edited[at] = edited[at] == '1' ? '2' : '1';
  CHECK_THAT(refused(edited), Contains("cache/e.json: /checksum") && Contains("the entry is damaged"));
  // Cut short, as a full disk or a kill could leave it were it not written all or nothing.
  CHECK_THAT(refused(text.substr(0, text.size() / 2)), Contains("cache/e.json"));
  CHECK_THAT(refused(""), Contains("cache/e.json"));
  CHECK_THAT(refused("[]"), Contains("cache/e.json: / = []: must be an object"));
  auto j = nlohmann::json::parse(text);
  j["format"] = "gantryd-plan-cache 0";
  CHECK_THAT(refused(j.dump()), Contains("/format = \"gantryd-plan-cache 0\": must be \"gantryd-plan-cache 1\""));
  // A body whose checksum is right but which was planned for a gantry with other axes.
  auto body = nlohmann::json::parse(text)["plan"];
  body["poses"][0]["axes"].push_back(0.0);
  CHECK_THROWS_WITH(d::parse_plan_cache_body(body, g, "e.json"),
                    Contains("e.json: /plan/poses/0/axes") && Contains("must be an array of " + std::to_string(g.axes.size())));
  body = nlohmann::json::parse(text)["plan"];
  body["poses"][0]["index"] = 99;
  CHECK_THROWS_WITH(d::parse_plan_cache_body(body, g, "e.json"), Contains("/plan/poses/0/index = 99"));
  body = nlohmann::json::parse(text)["plan"];
  body["cells"][0] = 1458000;
  CHECK_THROWS_WITH(d::parse_plan_cache_body(body, g, "e.json"), Contains("/plan/cells/0: 1458000 is not a MERL cell index"));
  body = nlohmann::json::parse(text)["plan"];
  body["poses"][0]["direction"][0] = 0.5;
  CHECK_THROWS_WITH(d::parse_plan_cache_body(body, g, "e.json"), Contains("/plan/poses/0/direction") && Contains("is not the bin start"));
}

TEST_CASE("plan cache: a second session plans nothing, a damaged entry is planned again and replaced", "[plan-cache]") {
  const fs::path dir = test::scratch_folder("gantry-plan-cache", "shared");
  const auto& p = planned();
  d::ScanSession first(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
  first.set_plan_cache(d::PlanCache(dir));
  d::ScanSession::PlanSource source{};
  d::StageTimer timer;
  const d::ScanPlan& computed = first.plan(p.request, {}, &timer, &source);
  CHECK(source == d::ScanSession::PlanSource::computed);
  same_plan(computed, p.plan);
  const fs::path entry = dir / p.key.file_name();
  REQUIRE(fs::is_regular_file(entry));

  // Another process (a session with another simulation seed: not part of the key) reads it.
  d::ScanSession second(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 7);
  second.set_plan_cache(d::PlanCache(dir));
  d::StageTimer t2;
  same_plan(second.plan(p.request, {}, &t2, &source), p.plan);
  CHECK(source == d::ScanSession::PlanSource::disk);
  for (const auto& [stage, s] : t2.stages()) CHECK(stage == "plan.cache");
  second.plan(p.request, {}, nullptr, &source);
  CHECK(source == d::ScanSession::PlanSource::memory);

  // Damaged on disk: the third session plans again and writes a whole entry in its place.
  std::string text = slurp(entry);
  text[text.size() / 2] ^= 0x01;
  std::ofstream(entry, std::ios::binary | std::ios::trunc) << text;
  d::ScanSession third(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
  third.set_plan_cache(d::PlanCache(dir));
  same_plan(third.plan(p.request, {}, nullptr, &source), p.plan);
  CHECK(source == d::ScanSession::PlanSource::computed);
  CHECK(slurp(entry) == d::plan_cache_entry(p.key, p.plan));

  // A folder that cannot hold the cache costs the time, never the plan.
  const fs::path file_not_folder = dir / "not-a-folder";
  std::ofstream(file_not_folder) << "x";
  d::ScanSession fourth(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
  fourth.set_plan_cache(d::PlanCache(file_not_folder / "plans"));
  same_plan(fourth.plan(p.request, {}, nullptr, &source), p.plan);
  CHECK(source == d::ScanSession::PlanSource::computed);
  fs::remove_all(dir);
}

TEST_CASE("plan cache: a DIRS.json file's plan is never kept on disk", "[plan-cache]") {
  const fs::path dir = test::scratch_folder("gantry-plan-cache", "files");
  const fs::path dirs = dir / "dirs.json";
  std::ofstream(dirs) << R"({"mode": "point", "n": 2, "directions": [{"theta_h_deg": 10, "theta_d_deg": 20, "phi_d_deg": 90},
                                            {"theta_h_deg": 30, "theta_d_deg": 40, "phi_d_deg": 90}]})";
  d::ScanSession s(test::sim_config_path(), GANTRY_DEFAULT_MODEL, d::BackendOptions{}, 1);
  s.set_plan_cache(d::PlanCache(dir / "plans"));
  d::ScanRequest r;
  r.directions = dirs.string();
  r.samples = 2;
  d::ScanSession::PlanSource source{};
  s.plan(r, {}, nullptr, &source);
  CHECK(source == d::ScanSession::PlanSource::computed);
  s.plan(r, {}, nullptr, &source);
  CHECK(source == d::ScanSession::PlanSource::computed);
  CHECK(!fs::exists(dir / "plans"));
  fs::remove_all(dir);
}
