#include "brdf/dirs_file.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "base/config_node.h"
#include "base/error.h"
#include "base/input_file.h"
#include "base/output_file.h"
#include "base/units.h"

namespace brdf {
namespace {

using Json = nlohmann::json;

Json parse_object(const std::string& text, const std::filesystem::path& path) {
  Json j = parse_json_input(text, path.string());
  if (!j.is_object()) throw InputError(path.string() + ": /: expected an object, got " + std::string(j.type_name()));
  return j;
}

}  // namespace

DirsFile read_dirs(const std::filesystem::path& path) { return parse_dirs(read_input_file(path, kMaxJsonBytes, "DIRS.json"), path); }

DirsFile parse_dirs(const std::string& text, const std::filesystem::path& path) {
  const Json j = parse_object(text, path);
  const gantry::ConfigNode root(j, path.string());
  DirsFile d;
  d.mode = root.one_of("mode", root.string("mode", "point"), {"point", "sphere"});
  const gantry::ConfigNode dirs = root.child("directions");
  if (dirs.size() == 0) root.fail("directions", "must be a non-empty array");
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const gantry::ConfigNode e = dirs.at(i);
    if (d.mode == "sphere") {
      d.slices.push_back(merl::lookup({0, e.range("theta_d_deg", 0, 89.999) * kRadPerDeg, 0}).theta_d);
    } else {
      d.directions.push_back({e.range("theta_h_deg", 0, 90) * kRadPerDeg, e.range("theta_d_deg", 0, 90) * kRadPerDeg,
                              e.range("phi_d_deg", -360, 360) * kRadPerDeg});
    }
  }
  if (root.has("n") && j.at("n") != Json(dirs.size()))
    root.fail("n", "but /directions has " + std::to_string(dirs.size()) + " entries");
  // A singular set's condition number is infinite, which JSON writes as null.
  if (root.has("condition_number") && j.at("condition_number").is_null()) d.condition_number = std::numeric_limits<double>::infinity();
  else if (root.has("condition_number")) d.condition_number = root.range("condition_number", 1, std::numeric_limits<double>::max());
  if (root.has("components_used")) d.components_used = static_cast<int>(root.integer("components_used", 0, 100000));
  if (root.has("model_checksum")) d.model_checksum = root.string("model_checksum");
  return d;
}

Json direction_json(const merl::Cell& c) {
  const HalfDiff hd = merl::cell_angles(c);
  return Json{{"theta_h_deg", hd.theta_h_rad * brdf::kDegPerRad},
              {"theta_d_deg", hd.theta_d_rad * brdf::kDegPerRad},
              {"phi_d_deg", hd.phi_d_rad * brdf::kDegPerRad},
              {"cell", {c.theta_h, c.theta_d, c.phi_d}}};
}

Json dirs_json(const Model& model, const DirectionSet& set, const Json& extra) {
  Json dirs = Json::array();
  for (std::int32_t r : set.rows) dirs.push_back(direction_json(merl::cell_of(model.cells()[static_cast<std::size_t>(r)])));
  Json j{{"mode", "point"},
         {"n", set.rows.size()},
         {"directions", dirs},
         {"condition_number", set.condition_number},
         {"components_used", set.components_used},
         {"model_checksum", model.checksum_hex()}};
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

std::vector<Sample> read_samples(const std::filesystem::path& path) {
  return parse_samples(read_input_file(path, kMaxJsonBytes, "SAMPLES.json"), path);
}

std::vector<Sample> parse_samples(const std::string& text, const std::filesystem::path& path) {
  const Json j = parse_object(text, path);
  const gantry::ConfigNode root(j, path.string());
  const gantry::ConfigNode list = root.child("samples");
  const std::size_t n = list.size();
  if (n == 0) root.fail("samples", "must be a non-empty array");
  if (n > kMaxReconstructionSamples)
    throw InputError(path.string() + ": /samples: " + std::to_string(n) + " samples, at most " +
                     std::to_string(kMaxReconstructionSamples));
  std::vector<Sample> out;
  for (std::size_t i = 0; i < n; ++i) {
    const gantry::ConfigNode e = list.at(i);
    Sample smp;
    smp.direction = {e.range("theta_h_deg", 0, 90) * kRadPerDeg, e.range("theta_d_deg", 0, 90) * kRadPerDeg,
                     e.range("phi_d_deg", -360, 360) * kRadPerDeg};
    for (const char* key : {"rgb", "sigma"}) {
      if (!e.has(key)) continue;
      const std::vector<double> v = e.numbers(key, 3);
      for (int c = 0; c < 3; ++c)
        if (std::abs(v[static_cast<std::size_t>(c)]) > kMaxBrdf)
          e.fail(key, "component " + std::to_string(c) + " outside [-1e7, 1e7] 1/sr");
      (std::string(key) == "rgb" ? smp.rgb : smp.sigma.emplace()) = {v[0], v[1], v[2]};
    }
    if (!e.has("rgb")) e.fail("rgb", "missing");
    out.push_back(smp);
  }
  return out;
}

void write_json(const std::filesystem::path& path, const Json& j) { write_output_file(path, j.dump(1) + "\n", "JSON output"); }

}  // namespace brdf

namespace brdf {
std::vector<std::uint8_t> read_mask(const std::filesystem::path& path) {
  return parse_mask(read_input_file(path, 2 * merl::kCells, "MASK.bin"), path);
}

std::vector<std::uint8_t> parse_mask(const std::string& bytes, const std::filesystem::path& path) {
  std::vector<std::uint8_t> m(bytes.begin(), bytes.end());
  if (m.size() != merl::kCells)
    throw InputError(path.string() + ": mask has " + std::to_string(m.size()) + " bytes, expected 1458000");
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i] > 1) throw InputError(path.string() + ": byte " + std::to_string(i) + " = " + std::to_string(m[i]) + ", expected 0 or 1");
  return m;
}
}  // namespace brdf
