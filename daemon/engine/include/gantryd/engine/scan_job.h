#pragma once
// The scan job that the dry run, the service and the tests all run: plan -> prepare and calibrate ->
// measure each sample (journaled) -> reconstruct -> outputs, with cancellation, pause and progress.
// daemon/engine/src/scan_job.cpp runs it as phases in that order (ScanJob: plan, prepare, measure, report,
// reconstruct, results); the session (devices, model, plans kept between jobs) is scan_session.cpp.
//
// A scan's folder (docs/operations.md):
//   request.json           the request (scan_request.h)
//   config.json            a snapshot of the gantry description the scan ran on
//   plan.json              PLAN.json of the scan (a resumed scan must plan the same poses)
//   journal.jsonl          one line per measured sample, fsynced before the next move (journal.h)
//   frames/                the merged raw frames, when asked (16-bit PGM, sample-INDEX-BRACKET.pgm; the
//                          white tile's as tile-INDEX-BRACKET.pgm, taken before sample INDEX)
//   samples.json           SAMPLES.json of every measured sample
//   reconstruction.binary  the full BRDF (MERL format)
//   report.json            everything about the scan (ScanReport::json)
//   reconstruction.png     the sphere under the paper's two lights; with a known truth (simulation) also
//   truth.png, comparison.png
//   inplane.png            the in-plane curve (reconstruction, and truth when known) as a plot
//   qc.png                 a QC job's figures against the reference (qc_job.h)
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "brdf/material.h"
#include "brdf/model_file.h"
#include "gantryd/engine/backends.h"
#include "gantryd/engine/gantry_model.h"
#include "gantryd/engine/job_control.h"
#include "gantryd/engine/qc_job.h"
#include "gantryd/engine/plan_cache.h"
#include "gantryd/engine/scan_plan.h"
#include "gantryd/engine/scan_reading.h"
#include "gantryd/engine/scanner.h"
#include "gantryd/engine/stage_timer.h"
#include "gantryd/formats/plan_json.h"
#include "gantryd/formats/scan_request.h"
#include "gantryd/formats/scan_state.h"

namespace gantry::daemon {

struct ScanProgress {
  std::string scan;
  std::string stage;       // planning | preparing | calibrating | measuring | paused | parking | reconstructing | writing | done
  int done = 0, total = 0; // samples measured (resumed ones included) of the plan's
  nlohmann::json pose;     // the next pose's axes by name while measuring, else null
  std::optional<double> last_exposure_s;  // the last sample's exposure time
  double elapsed_s = 0;    // gantry time since this run of the scan began
  double left_s = 0;       // time left as far as known: planning's, the preparation's (homing, dark frames,
                           // warm-up, calibration) and the poses' not yet measured (moves, settle, exposures)
  std::string step;        // what the stage is doing: planning: "plan cache", "reachable cells",
                           // "optimising directions", "tour"; preparing: "homing", "dark frames", "lamp warm-up"
  std::optional<double> step_left_s;  // that step's time left (planning: wall seconds, extrapolated)
  nlohmann::json sample;   // on the event right after a sample: its journal line (journal.h), else null
  nlohmann::json qc;       // a QC job's running verdict {"verdict", "samples"} once assessed, else null
};
nlohmann::json to_json(const ScanProgress& p);
// Removes what a killed write left in a scan folder (temporary files, plot scratch folders): at a
// service's start and before a scan writes into its folder.
void remove_leftovers(const std::filesystem::path& folder);
// The state a scan ends in when stopped: stopped (e-stop), interrupted (shutdown), aborted.
ScanState stopped_status(StopKind k);

// The gantry as jobs see it, kept between jobs: devices (homing, dark frames and the white-tile
// calibration stay valid from one scan to the next), the model, and plans cached by request.
class ScanSession {
 public:
  // Loads the description (InputError/ConfigError naming the file) and the model, builds the devices.
  // `sim_seed` overrides /simulation/seed. `plan_cache`: set_plan_cache()'s, given before the model
  // is opened so that its checksum is checked once per version of the file (PlanCache::verified_models).
  ScanSession(const std::filesystem::path& config_file, const std::filesystem::path& model_file,
              BackendOptions options = {}, std::optional<std::uint64_t> sim_seed = std::nullopt,
              std::optional<PlanCache> plan_cache = std::nullopt);
  ~ScanSession();

  const GantryModel& gantry() const { return *gantry_; }
  const brdf::Model& model() const { return model_; }
  const std::filesystem::path& model_file() const { return model_file_; }
  Devices& devices() { return devices_; }
  Scanner& scanner() { return *scanner_; }
  bool simulated() const { return devices_.sim_world != nullptr; }
  // RequestError("material") when a request names a material and this gantry measures the real sample.
  void check_material_allowed(const ScanRequest& r) const;

  // Where a plan came from: computed now, this session's memory, or the plan cache on disk.
  enum class PlanSource { computed, memory, disk };
  // The plan of a request: named sets are computed once per (set, n, seed, restarts) and kept, in
  // memory and, with set_plan_cache(), on disk for other processes (files are planned every time).
  // `cancelled` is asked while the mask and the directions are computed (brdf::Cancelled).
  // `timer` (may be null) gets the planning stages when the plan is computed, plan.cache when the disk
  // cache is looked at; `source` (may be null) where the plan came from; `on_restart` is told as the
  // optimiser's restarts end (brdf::OptimizerOptions::on_restart: from its threads).
  const ScanPlan& plan(const ScanRequest& r, std::function<bool()> cancelled = {}, StageTimer* timer = nullptr,
                       PlanSource* source = nullptr, std::function<void(int, int)> on_restart = {});
  // Plans of named sets are also looked up in and written to `cache` (none by default).
  void set_plan_cache(std::optional<PlanCache> cache) { disk_plans_ = std::move(cache); }
  const std::optional<PlanCache>& plan_cache() const { return disk_plans_; }
  // Stops every axis at once (the emergency stop; safe from any thread).
  hw::Status stop_all_axes();
  // Resolves a request's material spec to a file or analytic material (the service restricts names).
  using MaterialResolver = std::function<std::shared_ptr<const brdf::Material>(const std::string& spec)>;
  void set_material_resolver(MaterialResolver r) { resolve_material_ = std::move(r); }
  std::shared_ptr<const brdf::Material> resolve_material(const std::string& spec) const;
  // Resolves a QC job's reference; the default takes a scan folder (samples.json) or a material spec.
  using ReferenceResolver = std::function<QcReference(const std::string& spec)>;
  void set_reference_resolver(ReferenceResolver r) { resolve_reference_ = std::move(r); }
  QcReference resolve_reference(const std::string& spec) const;
  // The QC figures' predictor for the model, built on first use (the training materials' figures).
  const brdf::qc::Predictor& qc_predictor();

 private:
  std::unique_ptr<GantryModel> gantry_;
  std::filesystem::path model_file_;
  brdf::Model model_;
  Devices devices_;
  std::unique_ptr<Scanner> scanner_;
  mutable std::mutex plans_mutex_;
  std::map<std::string, std::unique_ptr<ScanPlan>> plans_;
  std::optional<PlanCache> disk_plans_;
  MaterialResolver resolve_material_;
  ReferenceResolver resolve_reference_;
  std::mutex qc_mutex_;
  std::unique_ptr<brdf::qc::Design> qc_design_;
  std::unique_ptr<brdf::qc::Predictor> qc_predictor_;
};

// "computed", "memory" or "disk" (report.json /skipped/plan_source).
std::string_view plan_source_name(ScanSession::PlanSource s);

// What a scan ended as: complete, failed, aborted, stopped (emergency stop) or interrupted (shutdown).
struct ScanReport {
  std::string scan;
  ScanState status = ScanState::failed;
  std::optional<std::string> error;
  int samples_done = 0, samples_total = 0, resumed_samples = 0;
  std::optional<double> mapped_rmse, mapped_rmse_noise_free;  // when the truth is known
  std::optional<int> image_max_levels;                        // largest pixel difference of the renderings, likewise
  double scan_time_s = 0;                                     // gantry time of this run
  std::string material_name;
  std::optional<std::string> qc_verdict;                      // a QC job: pass | fail | undecided
  nlohmann::json json;                                        // report.json as written
};

struct ScanJobOptions {
  std::string scan_id;
  std::filesystem::path folder;  // exists; the job writes only the files listed above into it
  bool resume = false;           // continue from folder/journal.jsonl with the same plan
  std::function<void(const ScanProgress&)> on_progress;
  // The budget's expected mapped RMSE for n samples when there is one (a service's cached budget): the
  // report's "reading" places the scan's error against it.
  std::function<std::optional<ExpectedError>(int n)> expected;
};

// Runs one scan. Bad requests throw RequestError/InputError before anything moves; device faults
// end the scan with status failed (the samples measured so far journaled); stops requested through
// `control` end it as aborted, stopped or interrupted.
ScanReport run_scan_job(ScanSession& session, const ScanRequest& request, JobControl& control, const ScanJobOptions& o);

}  // namespace gantry::daemon
