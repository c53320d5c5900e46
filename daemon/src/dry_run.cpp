#include "gantryd/dry_run.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <spdlog/spdlog.h>

#include "brdf/dirs_file.h"
#include "brdf/error.h"
#include "brdf/input_file.h"
#include "brdf/output_file.h"
#include "gantryd/scan_job.h"
#include "gantryd/scan_folder.h"
#include "gantryd/truth_material.h"

namespace gantry::daemon {
namespace {

// The files a dry run writes into its folder.
const std::vector<std::string> kRunFiles = {"run.json",     "request.json",          "config.json",  "plan.json",
                                           "journal.jsonl", "samples.json",          "report.json",  "reconstruction.binary",
                                           "truth.png",     "reconstruction.png",    "comparison.png", "inplane.png",
                                           "qc.png"};

// The folder holds one run: the files a previous dry run listed in its run.json are removed first
// (only names a dry run writes, and never an input of this run), then run.json names this run.
// Returns the run id.
std::string begin_run(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  if (fs::exists(out) && !fs::is_directory(out)) throw brdf::InputError("out " + out.string() + ": exists and is not a folder");
  fs::create_directories(out);
  const fs::path marker = out / "run.json";
  if (fs::exists(marker)) {
    std::vector<fs::path> stale;
    for (const std::string& name : earlier_run_files(brdf::read_json_input(marker, "run.json of an earlier run"), marker.string())) {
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

}  // namespace

std::filesystem::path default_model_path() {
  if (const char* e = std::getenv("GANTRY_MODEL"); e && *e) return e;
  return GANTRY_DEFAULT_MODEL;
}

DryRunResult dry_run(const DryRunOptions& o) {
  validate(o.request);
  BackendOptions bo;
  // Opened (and noted as an input) before the folder's earlier run is cleared.
  const std::string part_spec = o.request.material.empty() ? std::string(kDefaultMaterial) : o.request.material;
  const auto truth = open_truth_material(part_spec);
  bo.sim_material = truth;
  if (o.sim_physics) bo.sim_physics = o.sim_physics();
  bo.wrap_axis = o.wrap_axis;
  ScanSession session(o.config, o.model, std::move(bo), o.request.sim_seed);
  if (!session.simulated())
    throw brdf::InputError(o.config.string() + ": dry-run needs a simulated gantry (every backend \"sim\")");
  // The part's material is the one opened above; any other (a QC reference) is opened by its own spec.
  session.set_material_resolver([truth, part_spec](const std::string& spec) {
    return spec == part_spec ? truth : open_truth_material(spec);
  });
  const std::string run = begin_run(o.out);
  spdlog::info("dry run {}: {} n = {} on {}", run, o.request.directions, o.request.samples, session.gantry().config.name);
  JobControl control;
  ScanJobOptions jo;
  jo.scan_id = run;
  jo.folder = o.out;
  jo.on_progress = [](const ScanProgress& p) {
    spdlog::info("{}: {} {}/{}, {:.0f} s left", p.scan, p.stage, p.done, p.total, p.left_s);
  };
  const ScanReport r = run_scan_job(session, o.request, control, jo);
  DryRunResult res;
  res.report = r.json;
  res.complete = r.status == "complete";
  res.mapped_rmse = r.mapped_rmse.value_or(0);
  res.mapped_rmse_noise_free = r.mapped_rmse_noise_free.value_or(0);
  return res;
}

}  // namespace gantry::daemon
