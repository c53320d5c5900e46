#include "gantryd/scan_request.h"

#include <cmath>
#include <limits>
#include <set>

#include "brdf/input_file.h"

namespace gantry::daemon {
namespace {

void check_text(const std::string& field, const std::string& v, std::size_t max_chars, bool allow_empty) {
  if (v.empty() && !allow_empty) throw RequestError(field, "must not be empty");
  if (v.size() > max_chars) throw RequestError(field, "longer than " + std::to_string(max_chars) + " characters");
  for (const unsigned char c : v)
    if (c < 0x20 || c == 0x7f) throw RequestError(field, "contains a control character");
}

void check_range(const std::string& field, long long v, long long lo, long long hi) {
  if (v < lo || v > hi)
    throw RequestError(field, std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// An integer of JSON: an integer literal, or a float with an integral value (2.0) within the type.
long long integer(const nlohmann::json& v, const std::string& field, long long lo, long long hi) {
  long long x = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
      throw RequestError(field, brdf::json_excerpt(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    x = static_cast<long long>(u);
  } else if (v.is_number_integer()) {
    x = v.get<long long>();
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9e15)
      throw RequestError(field, brdf::json_excerpt(v) + " is not a whole number");
    x = static_cast<long long>(d);
  } else {
    throw RequestError(field, brdf::json_excerpt(v) + " is not a number");
  }
  check_range(field, x, lo, hi);
  return x;
}

std::uint64_t seed_value(const nlohmann::json& v, const std::string& field) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  return static_cast<std::uint64_t>(integer(v, field, 0, std::numeric_limits<long long>::max()));
}

std::string text(const nlohmann::json& v, const std::string& field) {
  if (!v.is_string()) throw RequestError(field, brdf::json_excerpt(v) + " is not a string");
  return v.get<std::string>();
}

bool flag(const nlohmann::json& v, const std::string& field) {
  if (!v.is_boolean()) throw RequestError(field, brdf::json_excerpt(v) + " is not true or false");
  return v.get<bool>();
}

}  // namespace

void validate(const ScanRequest& r) {
  check_text("name", r.name, 128, false);
  check_text("operator", r.operator_name, 128, true);
  check_range("samples", r.samples, 1, kMaxScanSamples);
  check_text("material", r.material, 4096, true);
  check_text("directions", r.directions, 4096, false);
  check_range("restarts", r.restarts, 1, 100000);
  check_range("render_size_px", r.render_size_px, 16, 2048);
}

nlohmann::json to_json(const ScanRequest& r) {
  nlohmann::json j = {{"name", r.name},
                      {"operator", r.operator_name},
                      {"samples", r.samples},
                      {"material", r.material},
                      {"directions", r.directions},
                      {"seed", r.seed},
                      {"restarts", r.restarts},
                      {"reconstruction", r.reconstruction == brdf::Pipeline::paper ? "paper" : "best"},
                      {"render", r.render},
                      {"render_size_px", r.render_size_px},
                      {"raw_frames", r.raw_frames}};
  if (r.sim_seed) j["sim_seed"] = *r.sim_seed;
  return j;
}

ScanRequest scan_request_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw RequestError("(body)", brdf::json_excerpt(j) + " is not a JSON object");
  static const std::set<std::string> known = {"name", "operator", "samples", "material", "directions", "seed", "restarts",
                                              "sim_seed", "reconstruction", "render", "render_size_px", "raw_frames"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw RequestError(k, "unknown field");
  ScanRequest r;
  if (!j.contains("name")) throw RequestError("name", "missing (the sample's name)");
  r.name = text(j["name"], "name");
  if (j.contains("operator")) r.operator_name = text(j["operator"], "operator");
  if (j.contains("samples")) r.samples = static_cast<int>(integer(j["samples"], "samples", 1, kMaxScanSamples));
  if (j.contains("material")) r.material = text(j["material"], "material");
  if (j.contains("directions")) r.directions = text(j["directions"], "directions");
  if (j.contains("seed")) r.seed = seed_value(j["seed"], "seed");
  if (j.contains("restarts")) r.restarts = static_cast<int>(integer(j["restarts"], "restarts", 1, 100000));
  if (j.contains("sim_seed")) r.sim_seed = seed_value(j["sim_seed"], "sim_seed");
  if (j.contains("reconstruction")) {
    const std::string p = text(j["reconstruction"], "reconstruction");
    if (p != "paper" && p != "best") throw RequestError("reconstruction", "\"" + p + "\" is not paper or best");
    r.reconstruction = p == "paper" ? brdf::Pipeline::paper : brdf::Pipeline::best;
  }
  if (j.contains("render")) r.render = flag(j["render"], "render");
  if (j.contains("render_size_px")) r.render_size_px = static_cast<int>(integer(j["render_size_px"], "render_size_px", 16, 2048));
  if (j.contains("raw_frames")) r.raw_frames = flag(j["raw_frames"], "raw_frames");
  validate(r);
  return r;
}

}  // namespace gantry::daemon
