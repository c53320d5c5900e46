#include "gantryd/formats/plan_cache_file.h"

#include <cmath>
#include <numbers>

#include "base/checksum.h"
#include "base/config_node.h"
#include "base/error.h"
#include "base/input_file.h"

namespace gantry::daemon {
namespace {

constexpr const char* kFormat = "gantryd-plan-cache 1";
constexpr double kMaxTime_s = 1e9;
constexpr double kMaxAngle_rad = 4 * std::numbers::pi;

std::string checksum_of(const nlohmann::json& body) {
  const std::string text = body.dump();
  return brdf::hex64(brdf::xxh3_64(text.data(), text.size()));
}

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json direction_json(const brdf::HalfDiff& d) { return {d.theta_h_rad, d.theta_d_rad, d.phi_d_rad}; }

nlohmann::json unplanned_json(const std::vector<UnreachableDirection>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& u : list) a.push_back({{"index", u.index}, {"direction", direction_json(u.direction)}, {"reason", u.reason}});
  return a;
}

nlohmann::json body_json(const ScanPlan& s) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : s.cells) cells.push_back(brdf::merl::linear_index(c));
  nlohmann::json poses = nlohmann::json::array();
  for (const PlannedPose& p : s.plan.poses)
    poses.push_back({{"index", p.index},
                     {"direction", direction_json(p.direction)},
                     {"axes", p.pose.axes},
                     {"light", vec_json(p.pose.arms.light)},
                     {"camera", vec_json(p.pose.arms.camera)},
                     {"swapped", p.pose.swapped},
                     {"rotation_rad", p.pose.rotation_rad},
                     {"move_time_s", p.move_time_s}});
  nlohmann::json b = {{"cells", cells},
                      {"condition_number", s.condition_number},
                      {"poses", poses},
                      {"unreachable", unplanned_json(s.plan.unreachable)},
                      {"unresolved", unplanned_json(s.plan.unresolved)},
                      {"planned_time_s", s.plan.planned_time_s},
                      {"table_order_time_s", s.plan.table_order_time_s},
                      {"plan_json", s.json}};
  if (s.reachable_cells) b["reachable_cells"] = *s.reachable_cells;
  return b;
}

Eigen::Vector3d read_vec(const ConfigNode& n, const std::string& key) {
  const auto v = n.numbers(key, 3);
  return {v[0], v[1], v[2]};
}

// An entry's direction must be the one its index names: the cell's bin-start angles.
brdf::HalfDiff read_direction(const ConfigNode& n, const std::vector<brdf::HalfDiff>& directions, int index) {
  const auto v = n.numbers("direction", 3);
  const brdf::HalfDiff& d = directions[static_cast<std::size_t>(index)];
  if (v[0] != d.theta_h_rad || v[1] != d.theta_d_rad || v[2] != d.phi_d_rad)
    n.fail("direction", "is not the bin start of cell " + std::to_string(index) + " of /plan/cells");
  return d;
}

int read_index(const ConfigNode& n, std::size_t count) {
  if (count == 0) n.fail("index", "refers to an empty /plan/cells");
  return static_cast<int>(n.integer("index", 0, static_cast<long>(count) - 1));
}

std::vector<UnreachableDirection> read_unplanned(const ConfigNode& list, const std::vector<brdf::HalfDiff>& directions) {
  std::vector<UnreachableDirection> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode u = list.at(i);
    u.only_keys({"index", "direction", "reason"});
    UnreachableDirection d;
    d.index = read_index(u, directions.size());
    d.direction = read_direction(u, directions, d.index);
    d.reason = u.string("reason");
    out.push_back(std::move(d));
  }
  return out;
}

PlannedPose read_pose(const ConfigNode& p, const GantryConfig& g, const std::vector<brdf::HalfDiff>& directions) {
  p.only_keys({"index", "direction", "axes", "light", "camera", "swapped", "rotation_rad", "move_time_s"});
  PlannedPose pose;
  pose.index = read_index(p, directions.size());
  pose.direction = read_direction(p, directions, pose.index);
  pose.pose.axes = p.numbers("axes", g.axes.size());
  pose.pose.arms.light = read_vec(p, "light");
  pose.pose.arms.camera = read_vec(p, "camera");
  if (!p.json().contains("swapped") || !p.json()["swapped"].is_boolean()) p.fail("swapped", "must be true or false");
  pose.pose.swapped = p.boolean("swapped", false);
  pose.pose.rotation_rad = p.range("rotation_rad", -kMaxAngle_rad, kMaxAngle_rad);
  pose.move_time_s = p.range("move_time_s", 0, kMaxTime_s);
  return pose;
}

std::vector<brdf::merl::Cell> read_cells(const ConfigNode& body) {
  const ConfigNode list = body.child("cells");
  const auto linear = body.numbers("cells", list.size());
  std::vector<brdf::merl::Cell> cells;
  for (std::size_t i = 0; i < linear.size(); ++i) {
    const double v = linear[i];
    if (!(v >= 0 && v < static_cast<double>(brdf::merl::kCells)) || v != std::floor(v))
      list.fail(std::to_string(i), brdf::json_excerpt(list.json()[i]) + " is not a MERL cell index in [0, " +
                                       std::to_string(brdf::merl::kCells - 1) + "]");
    cells.push_back(brdf::merl::cell_of(static_cast<std::size_t>(v)));
  }
  return cells;
}

}  // namespace

nlohmann::json PlanCacheKey::json() const {
  return {{"program", program}, {"model_checksum", model_checksum}, {"config_hash", config_hash},
          {"set", set},         {"n", n},                           {"seed", seed},
          {"restarts", restarts}};
}

std::string PlanCacheKey::file_name() const {
  const std::string text = json().dump();
  return brdf::hex64(brdf::xxh3_64(text.data(), text.size())) + ".json";
}

std::string plan_cache_entry(const PlanCacheKey& key, const ScanPlan& plan) {
  nlohmann::json body = body_json(plan);
  nlohmann::json e = {{"format", kFormat}, {"key", key.json()}, {"checksum", checksum_of(body)}, {"plan", std::move(body)}};
  return e.dump() + "\n";
}

ScanPlan parse_plan_cache_body(const nlohmann::json& body, const GantryConfig& g, const std::string& file) {
  const ConfigNode b(body, file, "/plan");
  b.only_keys({"cells", "condition_number", "poses", "unreachable", "unresolved", "planned_time_s", "table_order_time_s",
               "plan_json", "reachable_cells"});
  ScanPlan s;
  s.cells = read_cells(b);
  for (const auto& c : s.cells) s.directions.push_back(brdf::merl::cell_angles(c));
  s.condition_number = b.range("condition_number", 0, 1e300);
  const ConfigNode poses = b.child("poses");
  for (std::size_t i = 0; i < poses.size(); ++i) s.plan.poses.push_back(read_pose(poses.at(i), g, s.directions));
  s.plan.unreachable = read_unplanned(b.child("unreachable"), s.directions);
  s.plan.unresolved = read_unplanned(b.child("unresolved"), s.directions);
  s.plan.planned_time_s = b.range("planned_time_s", 0, kMaxTime_s);
  s.plan.table_order_time_s = b.range("table_order_time_s", 0, kMaxTime_s);
  if (b.has("reachable_cells"))
    s.reachable_cells = b.integer("reachable_cells", 0, static_cast<long>(brdf::merl::kCells));
  if (!b.has("plan_json") || !body["plan_json"].is_object()) b.fail("plan_json", "must be an object (the scan's PLAN.json)");
  s.json = body["plan_json"];
  return s;
}

ScanPlan parse_plan_cache_entry(std::string_view text, const PlanCacheKey& key, const GantryConfig& g, const std::string& file) {
  const nlohmann::json e = brdf::parse_json_input(std::string(text), file);
  const ConfigNode root(e, file);
  root.only_keys({"format", "key", "checksum", "plan"});
  if (root.string("format") != kFormat) root.fail("format", std::string("must be \"") + kFormat + "\"");
  if (e["key"] != key.json()) root.fail("key", "is not this plan's key " + key.json().dump());
  if (!e.contains("plan")) root.fail("plan", "is missing");
  if (root.string("checksum") != checksum_of(e["plan"]))
    root.fail("checksum", "does not match the plan (" + checksum_of(e["plan"]) + "): the entry is damaged");
  return parse_plan_cache_body(e["plan"], g, file);
}

}  // namespace gantry::daemon
