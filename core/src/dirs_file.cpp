#include "brdf/dirs_file.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/output_file.h"
#include "brdf/units.h"

namespace brdf {
namespace {

using Json = nlohmann::json;

Json parse_object(const std::string& text, const std::filesystem::path& path) {
  Json j = parse_json_input(text, path.string());
  if (!j.is_object()) throw InputError(path.string() + ": /: expected an object, got " + std::string(j.type_name()));
  return j;
}


// A value as it stands in the file, cut short.
std::string show(const Json& v) { return json_excerpt(v); }

double number(const std::filesystem::path& path, const Json& obj, const std::string& ptr, const char* key, double lo,
              double hi) {
  if (!obj.is_object() || !obj.contains(key)) throw InputError(path.string() + ": " + ptr + ": missing \"" + key + "\"");
  const Json& v = obj.at(key);
  if (!v.is_number()) throw InputError(path.string() + ": " + ptr + "/" + key + ": expected a number, got " + show(v));
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    throw InputError(path.string() + ": " + ptr + "/" + key + " = " + show(v) + " outside [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
  return d;
}

}  // namespace

DirsFile read_dirs(const std::filesystem::path& path) { return parse_dirs(read_input_file(path, kMaxJsonBytes, "DIRS.json"), path); }

DirsFile parse_dirs(const std::string& text, const std::filesystem::path& path) {
  const Json j = parse_object(text, path);
  DirsFile d;
  if (j.contains("mode") && !j.at("mode").is_string())
    throw InputError(path.string() + ": /mode = " + show(j.at("mode")) + ": expected \"point\" or \"sphere\"");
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
    throw InputError(path.string() + ": /n = " + show(j.at("n")) + " but /directions has " +
                     std::to_string(dirs.size()) + " entries");
  // A singular set's condition number is infinite, which JSON writes as null.
  if (j.contains("condition_number") && j.at("condition_number").is_null()) d.condition_number = std::numeric_limits<double>::infinity();
  else if (j.contains("condition_number")) d.condition_number = number(path, j, "", "condition_number", 1, std::numeric_limits<double>::max());
  if (j.contains("components_used")) {
    const Json& c = j.at("components_used");
    if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() > 100000)
      throw InputError(path.string() + ": /components_used = " + show(c) + ": expected a whole number in [0, 100000]");
    d.components_used = c.get<int>();
  }
  if (j.contains("model_checksum")) {
    if (!j.at("model_checksum").is_string())
      throw InputError(path.string() + ": /model_checksum = " + show(j.at("model_checksum")) + ": expected a string");
    d.model_checksum = j.at("model_checksum").get<std::string>();
  }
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
  if (!j.contains("samples") || !j.at("samples").is_array() || j.at("samples").empty())
    throw InputError(path.string() + ": /samples: expected a non-empty array");
  std::vector<Sample> out;
  const Json& s = j.at("samples");
  if (s.size() > kMaxReconstructionSamples)
    throw InputError(path.string() + ": /samples: " + std::to_string(s.size()) + " samples, at most " +
                     std::to_string(kMaxReconstructionSamples) + " (reconstruction time grows with the cube of the count)");
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::string ptr = "/samples/" + std::to_string(i);
    Sample smp;
    smp.direction = {number(path, s[i], ptr, "theta_h_deg", 0, 90) * brdf::kRadPerDeg, number(path, s[i], ptr, "theta_d_deg", 0, 90) * brdf::kRadPerDeg,
                     number(path, s[i], ptr, "phi_d_deg", -360, 360) * brdf::kRadPerDeg};
    for (const char* key : {"rgb", "sigma"}) {
      if (!s[i].contains(key)) continue;
      const Json& v = s[i].at(key);
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
        throw InputError(path.string() + ": " + ptr + "/" + key + ": expected 3 numbers, got " + show(v));
      const Rgb rgb{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(rgb[c]) || std::abs(rgb[c]) > kMaxBrdf)
          throw InputError(path.string() + ": " + ptr + "/" + key + "/" + std::to_string(c) + " = " + show(v[c]) +
                           " outside [-1e7, 1e7] 1/sr");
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
