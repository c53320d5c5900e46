#include "dirs_file.h"

#include <cmath>
#include <fstream>
#include <numbers>

#include "brdf/error.h"
#include "brdf/units.h"

namespace brdf::cli {
namespace {

using Json = nlohmann::json;

Json parse_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  try {
    return Json::parse(in);
  } catch (const Json::parse_error& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

double number(const std::filesystem::path& path, const Json& obj, const std::string& ptr, const char* key, double lo,
              double hi) {
  if (!obj.is_object() || !obj.contains(key)) throw InputError(path.string() + ": " + ptr + ": missing \"" + key + "\"");
  const Json& v = obj.at(key);
  if (!v.is_number()) throw InputError(path.string() + ": " + ptr + "/" + key + ": expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    throw InputError(path.string() + ": " + ptr + "/" + key + " = " + v.dump() + " outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
  return d;
}

}  // namespace

DirsFile read_dirs(const std::filesystem::path& path) {
  const Json j = parse_file(path);
  DirsFile d;
  d.mode = j.value("mode", "point");
  if (d.mode != "point" && d.mode != "sphere")
    throw InputError(path.string() + ": /mode = \"" + d.mode + "\": expected \"point\" or \"sphere\"");
  if (!j.contains("directions") || !j.at("directions").is_array() || j.at("directions").empty())
    throw InputError(path.string() + ": /directions: expected a non-empty array");
  const Json& dirs = j.at("directions");
  for (std::size_t i = 0; d.mode == "sphere" && i < dirs.size(); ++i) {
    const double td = number(path, dirs[i], "/directions/" + std::to_string(i), "theta_d_deg", 0, 89.999);
    d.slices.push_back(merl::lookup({0, td * brdf::kRadPerDeg, 0}).theta_d);
  }
  for (std::size_t i = 0; d.mode == "point" && i < dirs.size(); ++i) {
    const std::string ptr = "/directions/" + std::to_string(i);
    d.directions.push_back({number(path, dirs[i], ptr, "theta_h_deg", 0, 90) * brdf::kRadPerDeg,
                            number(path, dirs[i], ptr, "theta_d_deg", 0, 90) * brdf::kRadPerDeg,
                            number(path, dirs[i], ptr, "phi_d_deg", -360, 360) * brdf::kRadPerDeg});
  }
  if (j.contains("n") && j.at("n") != Json(dirs.size()))
    throw InputError(path.string() + ": /n = " + j.at("n").dump() + " but /directions has " +
                     std::to_string(dirs.size()) + " entries");
  d.condition_number = j.value("condition_number", 0.0);
  d.components_used = j.value("components_used", 0);
  d.model_checksum = j.value("model_checksum", "");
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
  const Json j = parse_file(path);
  if (!j.contains("samples") || !j.at("samples").is_array() || j.at("samples").empty())
    throw InputError(path.string() + ": /samples: expected a non-empty array");
  std::vector<Sample> out;
  const Json& s = j.at("samples");
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::string ptr = "/samples/" + std::to_string(i);
    Sample smp;
    smp.direction = {number(path, s[i], ptr, "theta_h_deg", 0, 90) * brdf::kRadPerDeg, number(path, s[i], ptr, "theta_d_deg", 0, 90) * brdf::kRadPerDeg,
                     number(path, s[i], ptr, "phi_d_deg", -360, 360) * brdf::kRadPerDeg};
    for (const char* key : {"rgb", "sigma"}) {
      if (!s[i].contains(key)) continue;
      const Json& v = s[i].at(key);
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
        throw InputError(path.string() + ": " + ptr + "/" + key + ": expected 3 numbers, got " + v.dump());
      const Rgb rgb{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
      if (std::string(key) == "rgb")
        smp.rgb = rgb;
      else
        smp.sigma = rgb;
    }
    if (!s[i].contains("rgb")) throw InputError(path.string() + ": " + ptr + ": missing \"rgb\"");
    out.push_back(smp);
  }
  return out;
}

void write_json(const std::filesystem::path& path, const Json& j) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot create");
    out << j.dump(1) << "\n";
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace brdf::cli

namespace brdf::cli {
std::vector<std::uint8_t> read_mask(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open mask");
  std::vector<std::uint8_t> m((std::istreambuf_iterator<char>(in)), {});
  if (m.size() != merl::kCells)
    throw InputError(path.string() + ": mask has " + std::to_string(m.size()) + " bytes, expected 1458000");
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i] > 1) throw InputError(path.string() + ": byte " + std::to_string(i) + " = " + std::to_string(m[i]) + ", expected 0 or 1");
  return m;
}
}  // namespace brdf::cli
