#include "gantryd/scan_request.h"

#include <algorithm>

#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "brdf/input_file.h"
#include "brdf/qc/geometry.h"

namespace gantry::daemon {
namespace {

void check_text(const std::string& field, const std::string& v, std::size_t max_chars, bool allow_empty) {
  if (v.empty() && !allow_empty) throw RequestError(field, "must not be empty");
  // Characters, not bytes: the text is UTF-8 (JSON), each character one byte that is not 10xxxxxx.
  const auto chars = std::count_if(v.begin(), v.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; });
  if (static_cast<std::size_t>(chars) > max_chars) throw RequestError(field, "longer than " + std::to_string(max_chars) + " characters");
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

double real(const nlohmann::json& v, const std::string& field, double lo, double hi) {
  if (!v.is_number()) throw RequestError(field, brdf::json_excerpt(v) + " is not a number");
  const double d = v.get<double>();
  if (!(d >= lo && d <= hi))
    throw RequestError(field, brdf::json_excerpt(v) + " outside [" + brdf::json_excerpt(lo) + ", " + brdf::json_excerpt(hi) + "]");
  return d;
}

std::string angle_key(double deg) { return std::to_string(static_cast<int>(deg)); }

// One figure's tolerances: a number or null for every angle, or an object by angle.
template <std::size_t N>
void angle_tolerances(const nlohmann::json& v, const std::string& field, const std::array<double, N>& angles_deg,
                      double lo, double hi, std::array<std::optional<double>, N>& out) {
  auto one = [&](const nlohmann::json& x, const std::string& f) -> std::optional<double> {
    if (x.is_null()) return std::nullopt;
    return real(x, f, lo, hi);
  };
  if (!v.is_object()) {
    out.fill(one(v, field));
    return;
  }
  for (const auto& [k, x] : v.items()) {
    std::size_t i = 0;
    while (i < N && angle_key(angles_deg[i]) != k) ++i;
    if (i == N) {
      std::string known;
      for (double a : angles_deg) known += (known.empty() ? "" : ", ") + angle_key(a);
      throw RequestError(field + "/" + k.substr(0, 32), "unknown angle (the angles are " + known + ")");
    }
    out[i] = one(x, field + "/" + k);
  }
}

template <std::size_t N>
nlohmann::json angle_tolerances_json(const std::array<double, N>& angles_deg, const std::array<std::optional<double>, N>& t) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < N; ++i) j[angle_key(angles_deg[i])] = t[i] ? nlohmann::json(*t[i]) : nlohmann::json(nullptr);
  return j;
}

std::array<double, 3> gloss_angles() {
  std::array<double, 3> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = brdf::qc::kGlossGeometries[i].angle_deg;
  return a;
}

QcRequest qc_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw RequestError("qc", brdf::json_excerpt(j) + " is not a JSON object");
  static const std::set<std::string> known = {"reference", "tolerances", "early_stop", "min_samples", "confirm", "seed", "members", "model_residual"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw RequestError("qc/" + k.substr(0, 64), "unknown field");
  QcRequest q;
  if (!j.contains("reference")) throw RequestError("qc/reference", "missing (a scan id or a material)");
  q.reference = text(j["reference"], "qc/reference");
  if (j.contains("tolerances")) q.tolerances = tolerances_from_json(j["tolerances"], "qc/tolerances");
  if (j.contains("early_stop")) q.early_stop = flag(j["early_stop"], "qc/early_stop");
  if (j.contains("min_samples")) q.min_samples = static_cast<int>(integer(j["min_samples"], "qc/min_samples", 1, kMaxScanSamples));
  if (j.contains("confirm")) q.confirm = static_cast<int>(integer(j["confirm"], "qc/confirm", 1, 10));
  if (j.contains("seed")) q.seed = seed_value(j["seed"], "qc/seed");
  if (j.contains("members")) q.members = static_cast<int>(integer(j["members"], "qc/members", 20, 2000));
  if (j.contains("model_residual") && !j["model_residual"].is_null())
    q.model_residual = real(j["model_residual"], "qc/model_residual", 0.0, 2.0);
  return q;
}

}  // namespace

brdf::qc::Tolerances tolerances_from_json(const nlohmann::json& j, const std::string& field) {
  if (!j.is_object()) throw RequestError(field, brdf::json_excerpt(j) + " is not a JSON object");
  static const std::set<std::string> known = {"delta_e00", "gloss_gu", "coverage"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw RequestError(field + "/" + k.substr(0, 64), "unknown field (delta_e00, gloss_gu, coverage)");
  brdf::qc::Tolerances t = brdf::qc::default_tolerances();
  if (j.contains("delta_e00"))
    angle_tolerances(j["delta_e00"], field + "/delta_e00", brdf::qc::kAspecularDeg, 0.01, 100.0, t.delta_e00);
  if (j.contains("gloss_gu")) angle_tolerances(j["gloss_gu"], field + "/gloss_gu", gloss_angles(), 0.1, 2000.0, t.gloss_gu);
  if (j.contains("coverage")) t.coverage = real(j["coverage"], field + "/coverage", 0.5, 0.999);
  return t;
}

nlohmann::json to_json(const brdf::qc::Tolerances& t) {
  return {{"delta_e00", angle_tolerances_json(brdf::qc::kAspecularDeg, t.delta_e00)},
          {"gloss_gu", angle_tolerances_json(gloss_angles(), t.gloss_gu)},
          {"coverage", t.coverage}};
}

void validate(const ScanRequest& r) {
  check_text("name", r.name, 128, false);
  check_text("operator", r.operator_name, 128, true);
  check_range("samples", r.samples, 1, kMaxScanSamples);
  check_text("material", r.material, 4096, true);
  check_text("directions", r.directions, 4096, false);
  check_range("restarts", r.restarts, 1, 100000);
  check_range("render_size_px", r.render_size_px, 16, 2048);
  if (r.qc) {
    check_text("qc/reference", r.qc->reference, 4096, false);
    check_range("qc/min_samples", r.qc->min_samples, 1, r.samples);
    check_range("qc/confirm", r.qc->confirm, 1, 10);
    check_range("qc/members", r.qc->members, 20, 2000);
    if (r.qc->model_residual && !(*r.qc->model_residual >= 0 && *r.qc->model_residual <= 2))
      throw RequestError("qc/model_residual", "outside [0, 2]");
  }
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
  if (r.qc)
    j["qc"] = {{"reference", r.qc->reference}, {"tolerances", to_json(r.qc->tolerances)}, {"early_stop", r.qc->early_stop},
               {"min_samples", r.qc->min_samples}, {"confirm", r.qc->confirm}, {"seed", r.qc->seed}, {"members", r.qc->members}};
  if (r.qc && r.qc->model_residual) j["qc"]["model_residual"] = *r.qc->model_residual;
  return j;
}

ScanRequest scan_request_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw RequestError("(body)", brdf::json_excerpt(j) + " is not a JSON object");
  static const std::set<std::string> known = {"name", "operator", "samples", "material", "directions", "seed", "restarts",
                                              "sim_seed", "reconstruction", "render", "render_size_px", "raw_frames", "qc"};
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
  if (j.contains("qc")) r.qc = qc_from_json(j["qc"]);
  validate(r);
  return r;
}

}  // namespace gantry::daemon
