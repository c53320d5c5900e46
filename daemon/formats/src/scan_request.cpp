#include "gantryd/formats/scan_request.h"

#include <array>

#include "base/input_file.h"
#include "brdf/instrument_geometry.h"

namespace gantry::daemon {
namespace {

using brdf::check_range;
using brdf::check_text;
using brdf::field_flag;
using brdf::field_integer;
using brdf::field_real;
using brdf::field_seed;
using brdf::field_text;
using brdf::only_fields;

std::string angle_key(double deg) { return std::to_string(static_cast<int>(deg)); }

// One figure's tolerances: a number or null for every angle, or an object by angle.
template <std::size_t N>
void angle_tolerances(const nlohmann::json& v, const std::string& field, const std::array<double, N>& angles_deg,
                      double lo, double hi, std::array<std::optional<double>, N>& out) {
  auto one = [&](const nlohmann::json& x, const std::string& f) -> std::optional<double> {
    if (x.is_null()) return std::nullopt;
    return field_real(x, f, lo, hi);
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
  only_fields(j, "qc", {"reference", "tolerances", "early_stop", "min_samples", "confirm", "seed", "members", "model_residual"});
  QcRequest q;
  if (!j.contains("reference")) throw RequestError("qc/reference", "missing (a scan id or a material)");
  q.reference = field_text(j["reference"], "qc/reference");
  if (j.contains("tolerances")) q.tolerances = tolerances_from_json(j["tolerances"], "qc/tolerances");
  if (j.contains("early_stop")) q.early_stop = field_flag(j["early_stop"], "qc/early_stop");
  if (j.contains("min_samples")) q.min_samples = static_cast<int>(field_integer(j["min_samples"], "qc/min_samples", 1, kMaxScanSamples));
  if (j.contains("confirm")) q.confirm = static_cast<int>(field_integer(j["confirm"], "qc/confirm", 1, 10));
  if (j.contains("seed")) q.seed = field_seed(j["seed"], "qc/seed");
  if (j.contains("members")) q.members = static_cast<int>(field_integer(j["members"], "qc/members", 20, 2000));
  if (j.contains("model_residual") && !j["model_residual"].is_null())
    q.model_residual = field_real(j["model_residual"], "qc/model_residual", 0.0, 2.0);
  return q;
}

}  // namespace

brdf::qc::Tolerances tolerances_from_json(const nlohmann::json& j, const std::string& field) {
  only_fields(j, field, {"delta_e00", "gloss_gu", "coverage"}, " (delta_e00, gloss_gu, coverage)");
  brdf::qc::Tolerances t = brdf::qc::default_tolerances();
  if (j.contains("delta_e00"))
    angle_tolerances(j["delta_e00"], field + "/delta_e00", brdf::qc::kAspecularDeg, 0.01, 100.0, t.delta_e00);
  if (j.contains("gloss_gu")) angle_tolerances(j["gloss_gu"], field + "/gloss_gu", gloss_angles(), 0.1, 2000.0, t.gloss_gu);
  if (j.contains("coverage")) t.coverage = field_real(j["coverage"], field + "/coverage", 0.5, 0.999);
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
  only_fields(j, "", {"name", "operator", "samples", "material", "directions", "seed", "restarts", "sim_seed",
                      "reconstruction", "render", "render_size_px", "raw_frames", "qc"});
  ScanRequest r;
  if (!j.contains("name")) throw RequestError("name", "missing (the sample's name)");
  r.name = field_text(j["name"], "name");
  if (j.contains("operator")) r.operator_name = field_text(j["operator"], "operator");
  if (j.contains("samples")) r.samples = static_cast<int>(field_integer(j["samples"], "samples", 1, kMaxScanSamples));
  if (j.contains("material")) r.material = field_text(j["material"], "material");
  if (j.contains("directions")) r.directions = field_text(j["directions"], "directions");
  if (j.contains("seed")) r.seed = field_seed(j["seed"], "seed");
  if (j.contains("restarts")) r.restarts = static_cast<int>(field_integer(j["restarts"], "restarts", 1, 100000));
  if (j.contains("sim_seed")) r.sim_seed = field_seed(j["sim_seed"], "sim_seed");
  if (j.contains("reconstruction")) {
    const std::string p = field_text(j["reconstruction"], "reconstruction");
    if (p != "paper" && p != "best") throw RequestError("reconstruction", "\"" + p + "\" is not paper or best");
    r.reconstruction = p == "paper" ? brdf::Pipeline::paper : brdf::Pipeline::best;
  }
  if (j.contains("render")) r.render = field_flag(j["render"], "render");
  if (j.contains("render_size_px")) r.render_size_px = static_cast<int>(field_integer(j["render_size_px"], "render_size_px", 16, 2048));
  if (j.contains("raw_frames")) r.raw_frames = field_flag(j["raw_frames"], "raw_frames");
  if (j.contains("qc")) r.qc = qc_from_json(j["qc"]);
  validate(r);
  return r;
}

}  // namespace gantry::daemon
