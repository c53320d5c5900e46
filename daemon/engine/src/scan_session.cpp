#include "gantryd/engine/scan_job.h"

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "brdf/named_sets.h"
#include "gantryd/engine/truth_material.h"

namespace gantry::daemon {
namespace {

std::string plan_key(const ScanRequest& r) {
  return r.directions + "|" + std::to_string(r.samples) + "|" + std::to_string(r.seed) + "|" + std::to_string(r.restarts);
}

std::unique_ptr<GantryModel> load_gantry(const std::filesystem::path& file, std::optional<std::uint64_t> sim_seed) {
  GantryConfig loaded = load_gantry_config(file.string());
  if (sim_seed) loaded.raw["simulation"]["seed"] = *sim_seed;
  return std::make_unique<GantryModel>(std::move(loaded));
}

brdf::Model open_model(const std::filesystem::path& file, const std::optional<PlanCache>& plan_cache) {
  if (!std::filesystem::exists(file))
    throw brdf::InputError("model " + file.string() + ": no such file (the build trains build/default.model)");
  if (!plan_cache) return brdf::Model::open(file);
  const brdf::VerifiedFiles trusted = plan_cache->verified_models();
  return brdf::Model::open(file, &trusted);
}

}  // namespace

ScanSession::ScanSession(const std::filesystem::path& config_file, const std::filesystem::path& model_file,
                         BackendOptions options, std::optional<std::uint64_t> sim_seed, std::optional<PlanCache> plan_cache)
    : gantry_(load_gantry(config_file, sim_seed)), model_file_(model_file), model_(open_model(model_file, plan_cache)) {
  disk_plans_ = std::move(plan_cache);
  if (!options.sim_material) options.sim_material = open_truth_material(std::string(kDefaultMaterial));
  devices_ = make_devices(gantry_->config, std::move(options));
  scanner_ = std::make_unique<Scanner>(*gantry_->planner, devices_);
}

ScanSession::~ScanSession() = default;

const ScanPlan& ScanSession::plan(const ScanRequest& r, std::function<bool()> cancelled, StageTimer* timer,
                                  PlanSource* source, std::function<void(int, int)> on_restart) {
  std::lock_guard lock(plans_mutex_);
  const bool keep = plan_keepable(r.directions);
  const std::string key = keep ? plan_key(r) : "file|" + plan_key(r);
  if (auto it = plans_.find(key); keep && it != plans_.end()) {
    if (source) *source = PlanSource::memory;
    return *it->second;
  }
  brdf::DirectionRequest req;
  req.set = r.directions;
  req.seed = r.seed;
  req.restarts = r.restarts;
  req.cancelled = std::move(cancelled);
  req.on_restart = std::move(on_restart);
  bool from_disk = false;
  auto p = std::make_unique<ScanPlan>(
      plan_scan_cached(*gantry_, model_, disk_plans_ ? &*disk_plans_ : nullptr, std::move(req), r.samples, timer, &from_disk));
  if (source) *source = from_disk ? PlanSource::disk : PlanSource::computed;
  auto& slot = plans_[key];
  slot = std::move(p);
  return *slot;
}

std::string_view plan_source_name(ScanSession::PlanSource s) {
  switch (s) {
    case ScanSession::PlanSource::computed: return "computed";
    case ScanSession::PlanSource::memory: return "memory";
    case ScanSession::PlanSource::disk: return "disk";
  }
  std::abort();
}

hw::Status ScanSession::stop_all_axes() { return scanner_->stop_all(); }

QcReference ScanSession::resolve_reference(const std::string& spec) const {
  try {
    if (resolve_reference_) return resolve_reference_(spec);
    if (std::filesystem::is_directory(spec))
      return scan_reference(spec, spec, [this](const std::string& m) { return resolve_material(m); });
    return material_reference(spec, resolve_material(spec));
  } catch (const RequestError&) {
    throw;
  } catch (const brdf::InputError& e) {
    throw RequestError("qc/reference", e.what());
  }
}

const brdf::qc::Predictor& ScanSession::qc_predictor() {
  std::lock_guard lock(qc_mutex_);
  if (!qc_predictor_) {
    qc_design_ = std::make_unique<brdf::qc::Design>();
    qc_predictor_ = std::make_unique<brdf::qc::Predictor>(model_, *qc_design_);
  }
  return *qc_predictor_;
}

std::shared_ptr<const brdf::Material> ScanSession::resolve_material(const std::string& spec) const {
  const std::string s = spec.empty() ? std::string(kDefaultMaterial) : spec;
  return resolve_material_ ? resolve_material_(s) : open_truth_material(s);
}

void ScanSession::check_material_allowed(const ScanRequest& r) const {
  if (!r.material.empty() && !simulated())
    throw RequestError("material", "only a simulated gantry takes a material (this one measures the real sample)");
}

}  // namespace gantry::daemon
