#include "gantryd/dry_run.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <spdlog/spdlog.h>

#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/output_file.h"
#include "brdf/evaluation.h"
#include "brdf/merl_binary.h"
#include "brdf/render.h"
#include "brdf/direction_source.h"
#include "brdf/dirs_file.h"
#include "gantryd/backends.h"
#include "gantryd/gantry_model.h"
#include "gantryd/plan_json.h"
#include "gantryd/scanner.h"
#include "gantryd/truth_material.h"
#include "sim/world.h"
#include "brdf/units.h"

namespace gantry::daemon {
namespace {


nlohmann::json samples_json(const std::vector<ScanSample>& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& x : s)
    a.push_back({{"theta_h_deg", x.measured.theta_h_rad * brdf::kDegPerRad},
                 {"theta_d_deg", x.measured.theta_d_rad * brdf::kDegPerRad},
                 {"phi_d_deg", x.measured.phi_d_rad * brdf::kDegPerRad},
                 {"rgb", x.value.f},
                 {"sigma", x.value.sigma}});
  return {{"samples", a}};
}

// The files a dry run writes into its folder.
const std::vector<std::string> kRunFiles = {"run.json", "plan.json", "samples.json", "reconstruction.binary", "report.json",
                                           "truth.png", "reconstruction.png", "comparison.png"};

// The folder holds one run: the files a previous dry run listed in its run.json are removed first
// (only names a dry run writes, and never an input of this run), then run.json names this run.
// Returns the run id.
std::string begin_run(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  if (fs::exists(out) && !fs::is_directory(out)) throw brdf::InputError("--out " + out.string() + ": exists and is not a folder");
  fs::create_directories(out);
  const fs::path marker = out / "run.json";
  if (fs::exists(marker)) {
    const nlohmann::json prev = brdf::read_json_input(marker, "run.json of an earlier run");
    std::vector<fs::path> stale;
    if (prev.is_object() && prev.contains("files") && prev["files"].is_array())
      for (const auto& f : prev["files"]) {
        if (!f.is_string()) continue;
        const std::string name = f.get<std::string>();
        if (name == "run.json" || std::find(kRunFiles.begin(), kRunFiles.end(), name) == kRunFiles.end()) continue;
        if (!fs::is_regular_file(fs::symlink_status(out / name))) continue;
        brdf::check_output_target(out / name, "file of an earlier run");  // never an input of this run
        stale.push_back(out / name);
      }
    for (const fs::path& p : stale) fs::remove(p);
    fs::remove(marker);  // read just now, so an input of this run: replaced, not overwritten
  }
  const auto now = std::chrono::system_clock::now();
  char id[64];
  std::snprintf(id, sizeof id, "dry-run-%lld-%d",
                static_cast<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count()),
                static_cast<int>(::getpid()));
  brdf::write_json(marker, {{"run", id}, {"command", "gantryd dry-run"}, {"files", kRunFiles}});
  return id;
}

std::vector<brdf::Sample> to_samples(const std::vector<ScanSample>& s, bool with_sigma) {
  std::vector<brdf::Sample> out;
  for (const auto& x : s) out.push_back({x.measured, x.value.f, with_sigma ? std::optional<brdf::Rgb>(x.value.sigma) : std::nullopt});
  return out;
}

}  // namespace

std::filesystem::path default_model_path() {
  if (const char* e = std::getenv("GANTRY_MODEL"); e && *e) return e;
  return GANTRY_DEFAULT_MODEL;
}

DryRunResult dry_run(const DryRunOptions& o) {
  if (o.samples < 1 || o.samples > 200) throw brdf::InputError("--samples " + std::to_string(o.samples) + " outside [1, 200]");
  GantryConfig loaded = load_gantry_config(o.config.string());
  if (o.sim_seed) loaded.raw["simulation"]["seed"] = *o.sim_seed;
  const GantryModel g(std::move(loaded));
  const GantryConfig& cfg = g.config;
  const PosePlanner& planner = *g.planner;
  if (!std::filesystem::exists(o.model))
    throw brdf::InputError("--model " + o.model.string() + ": no such file (the build trains build/default.model)");
  const brdf::Model model = brdf::Model::open(o.model);
  const std::string spec = o.material.empty() ? "analytic:" + std::to_string(kDefaultAnalyticIndex) : o.material;
  const auto truth = open_truth_material(spec);

  BackendOptions bo;
  bo.sim_material = truth;
  if (o.sim_physics) bo.sim_physics = o.sim_physics();
  Devices dev = make_devices(cfg, std::move(bo));
  if (!dev.sim_world)
    throw brdf::InputError(o.config.string() + ": dry-run needs a simulated gantry (every backend \"sim\")");
  if (o.wrap_axis)
    for (auto& a : dev.axes) a = o.wrap_axis(std::move(a));

  const std::string run = begin_run(o.out);
  // Directions: the optimiser sees only the cells this gantry reaches.
  spdlog::info("directions: {} n = {} on {}", o.directions, o.samples, cfg.name);
  brdf::DirectionRequest req;
  req.set = o.directions;
  req.seed = o.seed;
  req.restarts = o.restarts;
  const ScanPlan sp = plan_scan(g, model, req, o.samples);
  const Plan& plan = sp.plan;
  const auto& draw = sp.draw;
  brdf::write_json(o.out / "plan.json", sp.json);

  spdlog::info("scanning {} poses", plan.poses.size());
  Scanner scanner(planner, dev);
  std::vector<ScanSample> journal;
  const ScanResult scan = scanner.run(plan, [&](const ScanSample& s) {
    journal.push_back(s);
    brdf::write_json(o.out / "samples.json", samples_json(journal));
  });

  DryRunResult res;
  nlohmann::json& rep = res.report;
  rep["run"] = run;
  rep["config"] = {{"file", cfg.file}, {"name", cfg.name}, {"hash", cfg.hash}};
  rep["model"] = {{"file", o.model.string()}, {"checksum", model.checksum_hex()}, {"components", model.components()}};
  rep["material"] = {{"spec", spec}, {"name", truth->name()}};
  rep["seeds"] = {{"directions", o.seed}, {"simulation", dev.sim_world->settings().seed}};
  rep["directions"] = {{"set", o.directions}, {"n", o.samples}, {"condition_number", draw.condition_number}};
  if (!sp.mask.empty()) rep["directions"]["reachable_cells"] = std::count(sp.mask.begin(), sp.mask.end(), 1);
  rep["plan"] = {{"planned_time_s", plan.planned_time_s}, {"table_order_time_s", plan.table_order_time_s},
                 {"unreachable", plan.unreachable.size()}};
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& s : scan.samples)
    samples.push_back({{"index", s.index},
                       {"planned_direction", direction_json(s.planned)},
                       {"measured_direction", direction_json(s.measured)},
                       {"axes", axes_json(cfg, s.planned_axes)},
                       {"axes_read_back", axes_json(cfg, s.read_back)},
                       {"swapped", s.swapped},
                       {"rgb", s.value.f},
                       {"sigma", s.value.sigma},
                       {"truth_rgb", truth->eval(s.measured)},
                       {"roi_pixels", s.signal.pixels},
                       {"exposures_us", s.signal.exposures_us},
                       {"exposure_time_s", s.signal.exposure_time_s},
                       {"underexposed", s.signal.underexposed},
                       {"saturated_pixels_excluded", s.signal.saturated_excluded},
                       {"move_time_s", s.move_time_s}});
  rep["samples"] = samples;
  if (scan.calibration)
    rep["calibration"] = {{"k", scan.calibration->k}, {"k_sigma", scan.calibration->k_sigma},
                          {"light_zenith_deg", scan.calibration->light_zenith_deg},
                          {"camera_zenith_deg", scan.calibration->camera_zenith_deg}};
  rep["times"] = {{"homing_s", scan.homing_s}, {"warmup_s", scan.warmup_s}, {"dark_frames_s", scan.dark_s},
                  {"calibration_s", scan.calibration_s}, {"move_s", scan.move_s}, {"exposure_s", scan.exposure_s},
                  {"total_s", scan.total_s}};
  rep["skipped"] = {{"homing_runs", scan.homing_runs}, {"calibrations", scan.calibrations_done},
                    {"axes_moved", scan.motion.axes_moved}};
  rep["faults"] = {{"injected", dev.sim_world->faults().injected()}, {"recovered", scan.motion.recovered},
                   {"frames_retried", scan.frames_retried}};
  if (scan.error || scan.samples.empty()) {
    rep["status"] = "failed";
    rep["error"] = scan.error.value_or("no sample measured");
    brdf::write_json(o.out / "report.json", rep);
    return res;
  }

  const auto measured = to_samples(scan.samples, true);
  const brdf::Reconstruction rec = brdf::reconstruct(model, measured, o.reconstruction);
  brdf::write_merl_binary(o.out / "reconstruction.binary", rec.to_merl_table());
  rep["reconstruction"] = {{"file", "reconstruction.binary"}, {"components", rec.settings().components},
                           {"eta", rec.settings().eta}};

  // Against the ground truth: this scan, and noise-free samples of the truth at the same directions.
  const brdf::Material* tm = truth.get();
  const auto test = brdf::prepare_test_materials(model, std::span<const brdf::Material* const>(&tm, 1)).front();
  std::vector<brdf::Sample> ideal;
  for (const auto& s : scan.samples) ideal.push_back({s.measured, truth->eval(s.measured), std::nullopt});
  const brdf::Reconstruction rec_ideal = brdf::reconstruct(model, ideal, o.reconstruction);
  const Eigen::Vector3d e = brdf::mapped_rmse(model, test, rec.coefficients());
  const Eigen::Vector3d e0 = brdf::mapped_rmse(model, test, rec_ideal.coefficients());
  res.mapped_rmse = e.mean();
  res.mapped_rmse_noise_free = e0.mean();
  rep["truth"] = {{"mapped_rmse", res.mapped_rmse},
                  {"mapped_rmse_noise_free", res.mapped_rmse_noise_free},
                  {"mapped_rmse_rgb", {e[0], e[1], e[2]}},
                  {"mapped_rmse_noise_free_rgb", {e0[0], e0[1], e0[2]}}};
  if (o.render) {
    const brdf::RenderOptions ro{o.render_size_px, 2.0};
    const brdf::ReconstructedMaterial rm("reconstruction", rec);
    const auto a = brdf::render_sphere(*truth, ro);
    const auto b = brdf::render_sphere(rm, ro);
    brdf::write_png(o.out / "truth.png", a);
    brdf::write_png(o.out / "reconstruction.png", b);
    brdf::write_png(o.out / "comparison.png", brdf::side_by_side({a, b}));
    rep["renderings"] = {"truth.png", "reconstruction.png", "comparison.png"};
  }
  rep["status"] = "complete";
  brdf::write_json(o.out / "report.json", rep);
  res.complete = true;
  return res;
}

}  // namespace gantry::daemon
